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
