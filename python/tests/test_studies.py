"""compare, bound and sweep from Python: the command line's numbers (its ``--json`` and its
sweep records, compared whole), the DataFrames' columns, the lists without pandas, resuming a
sweep folder, and located errors for bad arguments."""

from __future__ import annotations

import builtins
import json
import pathlib
import subprocess
from typing import Any, List

import pytest

import ntnsim

from conftest import ROOT, binary, scenario

pandas = pytest.importorskip("pandas")

# A small sweep: fig_uav_power's seven backhaul powers, 4 users, 6 slots, 2 replications.
SMALL = {"world.horizon_slots": 6, "world.users.count": 4, "sweep.replications": 2}
SMALL_SETS = [arg for k, v in SMALL.items() for arg in ("--set", f"{k}={v}")]


def cli(*args: str) -> str:
    return subprocess.run([str(binary()), *args], check=True, cwd=ROOT, capture_output=True, text=True).stdout


def test_compare_is_ntnsim_compare_json() -> None:
    frame = ntnsim.compare("smoke", ["greedy", "max_age", "random"], seeds=4)
    expected = json.loads(cli("compare", scenario("smoke.ron"), "--policy", "greedy", "--policy", "max_age", "--policy", "random", "--seeds", "4", "--json"))
    assert frame["policy"].tolist() == ["greedy", "max_age", "random"]
    assert frame.to_dict("records") == expected["rows"]
    assert frame.attrs["bound"] == expected["bound"]
    assert frame.attrs["first_seed"] == 2**42 and frame.attrs["reference"] == "greedy"
    assert frame.columns[:3].tolist() == ["policy", "mean_slot_aoi", "std_error"]


def test_the_optimiser_and_its_twin_from_python() -> None:
    policies = ["optimiser", "full_power+optimiser"]
    frame = ntnsim.compare("smoke", policies, seeds=3)
    expected = json.loads(cli("compare", scenario("smoke.ron"), "--policy", policies[0], "--policy", policies[1], "--seeds", "3", "--json"))
    assert frame["policy"].tolist() == policies
    assert frame.to_dict("records") == expected["rows"]
    # The twin plays every power at its maximum; the optimiser's fraction is its own.
    assert abs(frame["user_power_fraction"].tolist()[1] - 1.0) < 1e-9
    assert 0.0 < frame["user_power_fraction"].tolist()[0] <= 1.0


def test_the_full_action_learners_their_twins_and_the_trivial_baselines_from_python() -> None:
    # The shipped full-action policies, Baseline 1 and the centroid rule's flight over them,
    # and the trivial baselines: the rows `ntnsim compare --json` prints, from Python.
    policies = ["optimiser", "paper-full-maddpg", "full_power+paper-full-vfrl", "centroid+paper-full-maddpg", "zero", "noise"]
    frame = ntnsim.compare("paper_full", policies, seeds=2, overrides={"world.horizon_slots": 40})
    args = [a for p in policies for a in ("--policy", p)]
    expected = json.loads(cli("compare", scenario("paper_full.ron"), *args, "--seeds", "2", "--set", "world.horizon_slots=40", "--json"))
    assert frame.to_dict("records") == expected["rows"]
    assert frame["policy"].tolist()[1:4] == ["maddpg+optimiser-priority", "full_power+vfrl+optimiser-priority", "centroid+maddpg+optimiser-priority"]
    assert abs(frame["user_power_fraction"].tolist()[2] - 1.0) < 1e-9


def test_compare_defaults_and_first_seed_match_the_command() -> None:
    frame = ntnsim.compare(scenario("smoke.ron"), seeds=2, first_seed=0, threads=1)
    expected = json.loads(cli("compare", scenario("smoke.ron"), "--seeds", "2", "--first-seed", "0", "--json"))
    assert frame.to_dict("records") == expected["rows"]


def test_bound_is_ntnsim_bound_json() -> None:
    assert ntnsim.bound("smoke", overrides={"world.users.count": 5}) == json.loads(
        cli("bound", scenario("smoke.ron"), "--set", "world.users.count=5", "--json")
    )


def _cli_records(folder: pathlib.Path) -> List[Any]:
    return [json.loads(p.read_text()) for p in sorted((folder / "runs").glob("*.json"))]


def test_sweep_is_ntnsim_sweep_and_resumes(tmp_path: pathlib.Path) -> None:
    cli("sweep", scenario("fig_uav_power.ron"), *SMALL_SETS, "--out", str(tmp_path / "cli"), "--quiet")
    records = _cli_records(tmp_path / "cli")
    frame = ntnsim.sweep("fig_uav_power", tmp_path / "py", threads=2, overrides=SMALL)
    assert len(frame) == 14 == len(records)
    assert frame.attrs["axes"] == ["world.hap.backhaul.max_power_w"]
    for row, record in zip(frame.to_dict("records"), records):
        assert row["index"] == record["point"]["index"] and row["seed"] == record["point"]["seed"]
        assert [row["world.hap.backhaul.max_power_w"]] == record["point"]["values"]
        assert row["fingerprint"] == record["summary"]["fingerprint"]
        assert row["mean_slot_aoi"] == record["summary"]["mean_slot_aoi"]
        assert row["clips.c2_area"] == record["summary"]["constraint_clips"]["c2_area"]
    # The folder holds the CLI's layout, so a second call resumes it: nothing reruns.
    assert _cli_records(tmp_path / "py") == records
    stamp = {p: p.stat().st_mtime_ns for p in (tmp_path / "py" / "runs").glob("*.json")}
    again = ntnsim.sweep("fig_uav_power", tmp_path / "py", overrides=SMALL)
    assert again.equals(frame)
    assert {p: p.stat().st_mtime_ns for p in stamp} == stamp


def test_sweep_without_a_folder_leaves_nothing(tmp_path: pathlib.Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("TMPDIR", str(tmp_path))
    import tempfile

    monkeypatch.setattr(tempfile, "tempdir", None)
    frame = ntnsim.sweep("fig_uav_power", overrides=SMALL)
    assert len(frame) == 14
    assert list(tmp_path.iterdir()) == []


def test_without_pandas_the_tables_are_lists(monkeypatch: pytest.MonkeyPatch) -> None:
    real_import = builtins.__import__

    def no_pandas(name: str, *args: Any, **kwargs: Any) -> Any:
        if name == "pandas":
            raise ImportError("no pandas here")
        return real_import(name, *args, **kwargs)

    monkeypatch.setattr(builtins, "__import__", no_pandas)
    rows = ntnsim.compare("smoke", ["greedy", "random"], seeds=2)
    assert isinstance(rows, list) and [r["policy"] for r in rows] == ["greedy", "random"]
    assert list(rows[0]) == ["policy", "mean_slot_aoi", "std_error", "difference", "difference_std_error", "difference_percent", "above_bound_percent", "below_bound", "per_seed", "user_power_fraction", "backhaul_power_fraction"]


@pytest.mark.parametrize(
    "call, message",
    [
        (lambda: ntnsim.compare("smoke", seeds=1), "seeds: must be at least 2"),
        (lambda: ntnsim.compare("smoke", ["greedy", "nonesuch"], seeds=2), "nonesuch"),
        (lambda: ntnsim.compare("smoke", threads=0), "threads"),
        (lambda: ntnsim.compare("smoke", [3], seeds=2), "policies: expected policy names"),
        (lambda: ntnsim.sweep("fig_trajectory"), "has no sweep section"),
        (lambda: ntnsim.bound("smoke", overrides={"world.users.count": -1}), "world.users.count"),
    ],
)
def test_bad_arguments_are_named(call: Any, message: str) -> None:
    with pytest.raises(ValueError, match=message):
        call()


def test_a_folder_of_another_sweep_is_refused(tmp_path: pathlib.Path) -> None:
    ntnsim.sweep("fig_uav_power", tmp_path / "s", overrides=SMALL)
    with pytest.raises(ValueError, match="another sweep|--force|force"):
        ntnsim.sweep("fig_uav_power", tmp_path / "s", overrides={**SMALL, "world.users.count": 5})
    assert len(ntnsim.sweep("fig_uav_power", tmp_path / "s", overrides={**SMALL, "world.users.count": 5}, force=True)) == 14
