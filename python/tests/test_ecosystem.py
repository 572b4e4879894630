"""ntnsim in the RL ecosystem: built by name, text or dict away from the repository; pickled
mid-episode and continued exactly; Gymnasium's checker, vectors (its own, Sync, Async) and
wrappers; PettingZoo's API, AEC and max-cycles tests; SuperSuit's multiprocessing vectors."""

from __future__ import annotations

import copy
import os
import pickle

import gymnasium
import numpy as np
import pytest
import supersuit as ss
from gymnasium.utils.env_checker import check_env
from gymnasium.vector import AutoresetMode
from gymnasium.wrappers.vector import RecordEpisodeStatistics
from pettingzoo.test import api_test, max_cycles_test, parallel_api_test, render_test

import ntnsim

SMALL = "train_small"


def test_shipped_scenarios_build_by_name_text_or_dict_in_any_folder(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # no scenarios/ here
    assert "paper" in ntnsim.scenarios() and "ntn_3gpp_urban" in ntnsim.scenarios()
    assert ntnsim.policies() == ["generalist", "paper-full-maddpg", "paper-full-vfrl", "paper-maddpg", "paper-shared"]
    by_name = ntnsim.parallel_env("paper")
    text = ntnsim.scenario_text("paper")
    by_text = ntnsim.parallel_env(text)
    by_dict = ntnsim.parallel_env({"name": "paper", "world": {"horizon_slots": 200, "users": {"count": 40}, "uavs": {"count": 2}}})
    assert by_name.scenario_ron() == by_text.scenario_ron()
    assert by_dict.possible_agents == by_name.possible_agents == ["uav_0", "uav_1", "hap"]
    # The shipped policy runs by name, and the run is the CLI's main job.
    summary = ntnsim.run("paper", policy="paper-shared")
    assert summary["mean_slot_aoi"] < ntnsim.run("paper")["mean_slot_aoi"]
    # The generalist (a learned index) too: on the paper's seed 25.17 against 26.19.
    assert ntnsim.run("paper", policy="generalist")["mean_slot_aoi"] < summary["mean_slot_aoi"]
    with pytest.raises(ValueError, match="papr"):
        ntnsim.parallel_env("papr")
    with pytest.raises(ValueError, match=r"(?s)<scenario dict>.*world.users.count"):
        ntnsim.parallel_env({"world": {"users": {"count": 0}}})


@pytest.mark.parametrize("policy", [None, "greedy", "random"])
def test_a_pickled_env_continues_exactly(policy):
    rng = np.random.default_rng(3)

    def act(e):
        # With a policy, it fills in every action (its own state pickled with the env).
        return {} if policy else {a: rng.uniform(-1, 1, e.action_space(a).shape).astype(np.float32) for a in e.agents}

    env = ntnsim.parallel_env(SMALL, policy=policy)
    env.reset(seed=11)
    for _ in range(7):
        env.step(act(env))
    clones = [pickle.loads(pickle.dumps(env)), copy.deepcopy(env)]
    clones.append(pickle.loads(pickle.dumps(clones[0])))  # a copy of a copy
    for _ in range(25):
        if not env.agents:
            break
        actions = act(env)
        observations, rewards, terms, truncs, _ = env.step(actions)
        for clone in clones:
            o, r, te, tr, _ = clone.step(actions)
            assert (r, te, tr) == (rewards, terms, truncs)
            for k in observations:
                np.testing.assert_array_equal(observations[k], o[k])
    assert env.fingerprint() == clones[0].fingerprint()
    # A fresh env pickles too.
    assert pickle.loads(pickle.dumps(ntnsim.parallel_env(SMALL))).agents == []


@pytest.mark.parametrize("autoreset", ["same_step", "next_step"])
def test_a_pickled_vector_continues_exactly_across_autoresets(autoreset):
    vec = ntnsim.VectorEnv(3, SMALL, overrides={"world.horizon_slots": 12}, threads=1, autoreset=autoreset)
    vec.reset(seed=4)
    rng = np.random.default_rng(0)

    def actions():
        return {a: rng.uniform(-1, 1, (3, vec.action_space(a).shape[0])).astype(np.float32) for a in vec.possible_agents}

    for _ in range(17):  # past the first episode's end (12 slots)
        vec.step(actions())
    clone = pickle.loads(pickle.dumps(vec))
    for _ in range(15):
        acts = actions()
        a, b = vec.step(acts), clone.step(acts)
        for k in a[0]:
            np.testing.assert_array_equal(a[0][k], b[0][k])
        for x, y in zip(a[1:4], b[1:4]):
            np.testing.assert_array_equal(x, y)
        np.testing.assert_array_equal(a[4]["seed"], b[4]["seed"])


def test_gymnasiums_checker_and_single_agent_api():
    env = gymnasium.make("ntnsim/Ntn-v0", scenario=SMALL)
    check_env(env.unwrapped, skip_render_check=True)
    obs, info = env.reset(seed=2)
    assert env.observation_space.contains(obs)
    assert info["seed"].dtype == np.uint64


def test_the_vector_is_gymnasiums_with_next_step_autoreset_and_final_observations():
    short = {"world.horizon_slots": 6}
    vec = gymnasium.make_vec("ntnsim/Ntn-v0", num_envs=4, vectorization_mode="vector_entry_point", scenario=SMALL, overrides=short, threads=2)
    assert vec.metadata["autoreset_mode"] == AutoresetMode.NEXT_STEP
    obs, infos = vec.reset(seed=8)
    assert obs.shape == (4,) + vec.single_observation_space.shape
    assert vec.observation_space.contains(obs)
    # Without a seed, a reset's seeds are u64 and Gymnasium's info arrays take them.
    vec.reset()
    done_at = None
    for t in range(12):
        obs, rewards, terminated, truncated, infos = vec.step(vec.action_space.sample())
        ended = terminated | truncated
        if done_at is not None and t == done_at + 1:
            # Next step: the ended worlds start again, rewards 0, not done.
            assert (rewards[last] == 0).all() and not ended[last].any()
            break
        if ended.any() and done_at is None:
            done_at, last = t, ended
    assert done_at is not None
    # Same step: the last observation beside the first of the next episode.
    same_step = ntnsim.gym.NtnVectorEnv(2, SMALL, overrides=short, autoreset_mode=AutoresetMode.SAME_STEP)
    same_step.reset(seed=1)
    for _ in range(6):
        obs, _, terminated, truncated, infos = same_step.step(same_step.action_space.sample())
    assert (terminated | truncated).all() and infos["_final_obs"].all()
    assert not np.array_equal(infos["final_obs"], obs)
    # Its wrappers accept it: episode returns are recorded at each end.
    stats = RecordEpisodeStatistics(ntnsim.gym.NtnVectorEnv(2, SMALL, overrides=short))
    stats.reset(seed=0)
    for _ in range(7):
        _, _, _, _, infos = stats.step(stats.action_space.sample())
        if "episode" in infos:
            assert infos["_episode"].all() and (infos["episode"]["l"] == 6).all()
            break
    else:
        pytest.fail("no episode statistics")


def test_sync_and_async_vectors_over_the_single_env():
    fns = [lambda: ntnsim.gym.NtnEnv(SMALL, overrides={"world.horizon_slots": 5}) for _ in range(2)]
    results = []
    for cls in (gymnasium.vector.SyncVectorEnv, gymnasium.vector.AsyncVectorEnv):
        vec = cls(fns)
        vec.action_space.seed(5)
        obs, _ = vec.reset(seed=3)
        rewards = []
        for _ in range(8):  # past an autoreset
            obs, r, *_ = vec.step(vec.action_space.sample())
            rewards.append(r)
        vec.close()
        results.append(np.array(rewards))
    np.testing.assert_array_equal(results[0], results[1])


def test_pettingzoos_parallel_aec_and_max_cycles_tests():
    parallel_api_test(ntnsim.parallel_env(SMALL), num_cycles=60)
    api_test(ntnsim.env(scenario=SMALL), num_cycles=30)
    max_cycles_test(ntnsim)


def test_pettingzoos_render_test(tmp_path, monkeypatch):
    # Both modes on the AEC form: an RGB frame, and "human" returning None (its PNG drawn
    # into a temporary folder, never the working one).
    monkeypatch.chdir(tmp_path)
    render_test(lambda render_mode=None: ntnsim.env(scenario=SMALL, overrides={"world.horizon_slots": 4}, render_mode=render_mode))
    assert list(tmp_path.iterdir()) == []


def test_supersuits_vectors_on_two_processes():
    env = ss.pad_action_space_v0(ss.pad_observations_v0(ntnsim.parallel_env(SMALL)))
    vec = ss.concat_vec_envs_v1(ss.pettingzoo_env_to_vec_env_v1(env), 2, num_cpus=2, base_class="gymnasium")
    vec.reset(seed=1)
    for _ in range(12):
        vec.step(np.stack([vec.action_space.sample() for _ in range(vec.num_envs)]))
    vec.close()


def test_human_render_writes_nowhere_unasked(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    env = ntnsim.parallel_env(SMALL, render_mode="human")
    env.reset(seed=1)
    env.step({a: np.zeros(env.action_space(a).shape, np.float32) for a in env.agents})
    env.render()
    assert os.listdir(tmp_path) == []
    assert os.path.exists(env.render_path + ".png")


def test_the_layout_names_every_index():
    env = ntnsim.parallel_env(SMALL)
    observations, _ = env.reset(seed=1)
    layout = env.layout("uav_0")
    assert layout.observation.size == env.observation_space("uav_0").shape[0]
    assert layout.action.size == env.action_space("uav_0").shape[0]
    ages = observations["uav_0"][layout.observation["aoi"]]
    assert ages.shape == (env.layout("hap").observation.segment("aoi").len,)
    np.testing.assert_array_equal(ages, observations["hap"][env.layout("hap").observation["aoi"]])
    with pytest.raises(KeyError, match="the segments are"):
        layout.observation["age"]
