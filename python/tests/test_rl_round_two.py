"""#44's bugs 1-3, one regression test each: what a new RL user hit first."""

import pathlib
import subprocess
import sys

import pytest

import ntnsim
from ntnsim.gym import NtnVectorEnv


def test_bug_1_the_benchmark_runs_outside_the_repository(tmp_path: pathlib.Path) -> None:
    # Its default scenario was the repository path scenarios/paper.ron.
    out = subprocess.run(
        [sys.executable, "-m", "ntnsim.bench", "--steps", "40", "--vector", "2", "--runs", "1", "--json"],
        cwd=tmp_path,
        capture_output=True,
        text=True,
    )
    assert out.returncode == 0, out.stderr


def test_bug_2_the_aec_env_takes_the_scenario_positionally() -> None:
    aec = ntnsim.env("smoke", seed=3)
    aec.reset(seed=3)
    assert aec.agents[0] == "uav_0" and aec.agents[-1] == "hap"
    assert aec.agent_selection in aec.agents


@pytest.mark.parametrize("mode", ["same_step", "SAME_STEP", "SameStep", "next_step", "NEXT_STEP"])
def test_bug_3_every_spelling_of_an_autoreset_mode_is_taken(mode: str) -> None:
    venv = NtnVectorEnv(2, "train_small", autoreset_mode=mode)
    expected = "SameStep" if "same" in mode.lower() else "NextStep"
    assert str(venv.metadata["autoreset_mode"].value) == expected
    venv.close()


def test_bug_3_an_unknown_autoreset_mode_lists_the_known_ones() -> None:
    with pytest.raises(ValueError, match="autoreset_mode: one of .*SAME_STEP"):
        NtnVectorEnv(2, "train_small", autoreset_mode="sometimes")


def test_inconsistency_7_an_unknown_scenario_name_lists_the_shipped_ones() -> None:
    with pytest.raises(ValueError, match="no shipped scenario of this name .*paper.*smoke"):
        ntnsim.parallel_env("papr")


def test_inconsistency_4_bound_is_one_record_as_the_docs_say() -> None:
    b = ntnsim.bound("smoke")
    assert isinstance(b, dict) and b["episode_mean_slot_aoi"] > 0


def _keys(infos: dict) -> set:
    return {k for k in infos if not k.startswith("_")}


def test_inconsistency_5_every_vector_mode_carries_one_info_dict() -> None:
    # The Rust vector's infos hold what Gymnasium's sync vector of NtnEnv holds (and each
    # world's seed): the same keys, the clips as a dict of per-constraint arrays with masks,
    # and the values a single env gives for the same world and actions.
    import gymnasium
    import numpy as np

    short = {"world.horizon_slots": 5}
    vec = gymnasium.make_vec("ntnsim/Ntn-v0", num_envs=2, vectorization_mode="vector_entry_point", scenario="smoke", overrides=short)
    sync = gymnasium.make_vec("ntnsim/Ntn-v0", num_envs=2, vectorization_mode="sync", scenario="smoke", overrides=short)
    vec.reset(seed=4)
    sync.reset(seed=4)
    actions = np.zeros(vec.action_space.shape, np.float32)
    _, _, _, _, vi = vec.step(actions)
    _, _, _, _, si = sync.step(actions)
    assert _keys(si) <= _keys(vi) and _keys(vi) - _keys(si) == {"seed"}, (_keys(vi), _keys(si))
    assert _keys(vi["clips"]) == _keys(si["clips"]) and vi["_clips"].all()
    assert vi["slot"].tolist() == si["slot"].tolist() == [1, 1]
    assert (vi["aoi"] == vi["mean_slot_aoi"]).all()
    # World 0 of the vector is a single env reset at its episode seed, stepped alike.
    one = ntnsim.gym.NtnEnv("smoke", overrides=short)
    one.reset(seed=int(vi["seed"][0]))
    _, _, _, _, info = one.step(actions[0])
    for key in ("mean_slot_aoi", "completions", "outages", "slot"):
        assert vi[key][0] == info[key], key
    assert {k: int(v[0]) for k, v in vi["clips"].items() if not k.startswith("_")} == info["clips"]


def test_inconsistency_8_an_rgb_frame_is_the_current_state() -> None:
    # `rgb_array` drew the whole trajectory so far, so RecordVideo's frames piled up; now each
    # frame is the state: the last few slots' tails. After more slots than a tail holds, the
    # frame differs from the cumulative drawing, consecutive frames differ, and every frame
    # has the first one's size.
    import numpy as np

    env = ntnsim.parallel_env("paper", render_mode="rgb_array")
    env.reset(seed=2)
    frames = []
    from ntnsim.env import RENDER_RECENT_SLOTS

    for _ in range(3 * RENDER_RECENT_SLOTS):
        env.step({a: np.zeros(env.action_space(a).shape, np.float32) for a in env.agents})
        frames.append(env.render())
    assert all(f.shape == frames[0].shape for f in frames)
    assert not np.array_equal(frames[-1], frames[-2])
    cumulative = env.unwrapped._env.render_rgb(None)
    assert not np.array_equal(frames[-1], cumulative)
