"""The studies of the command line from Python: ``compare``, ``bound`` and ``sweep``, run by the
same Rust functions (the same seeds, the same numbers as ``ntnsim compare --json``, ``ntnsim
bound`` and ``ntnsim sweep``), returned as pandas DataFrames when pandas is installed, else as
lists of dicts with the same columns."""

from __future__ import annotations

import os
import tempfile
from typing import Any, Dict, List, Mapping, Optional, Sequence, Union

from . import _checks, _ntnsim
from ._sets import as_sets
from ._source import ScenarioLike, source

Table = Any  # a pandas.DataFrame, or a list of row dicts without pandas

# The columns in the order of the Rust records (their JSON objects arrive sorted by key).
COMPARE_COLUMNS = (
    "policy",
    "mean_slot_aoi",
    "std_error",
    "difference",
    "difference_std_error",
    "difference_percent",
    "above_bound_percent",
    "below_bound",
    "per_seed",
    "user_power_fraction",
    "backhaul_power_fraction",
)
SUMMARY_COLUMNS = (
    "policy",
    "mean_slot_aoi",
    "mean_continuous_aoi_s",
    "mean_peak_aoi_s",
    "tasks_generated",
    "tasks_completed",
    "terminated",
    "slots",
    "simulated_s",
    "outages",
    "fixed_failures",
    "mean_user_power_fraction",
    "mean_backhaul_power_fraction",
    "fingerprint",
    "scenario",
    "scenario_digest",
    "ntnsim_version",
)


def _table(rows: List[Dict[str, Any]], attrs: Mapping[str, Any]) -> Table:
    """``rows`` as a DataFrame carrying ``attrs`` (pandas' ``DataFrame.attrs``), or the rows."""
    try:
        import pandas
    except ImportError:
        return rows
    frame = pandas.DataFrame(rows)
    frame.attrs.update(attrs)
    return frame


def _names(policies: Union[str, Sequence[str], None]) -> List[str]:
    if policies is None:
        return []
    if isinstance(policies, str):
        return [policies]
    names = list(policies)
    for name in names:
        if not isinstance(name, str):
            raise ValueError(f"policies: expected policy names (strings), got {name!r}")
    return names


def compare(
    scenario: ScenarioLike,
    policies: Union[str, Sequence[str], None] = None,
    seeds: int = 30,
    first_seed: Optional[int] = None,
    threads: Optional[int] = None,
    seed: Optional[int] = None,
    overrides: Optional[Mapping[str, Any]] = None,
) -> Table:
    """Plays every policy (names: built-ins, ``full_power+NAME``, ``centroid+NAME``, shipped
    policies, checkpoint folders; the first is the reference; none: greedy, the classical
    schedulers, the optimiser and its Baseline-1 twin, random, full power, zero and noise) on the same ``seeds`` paired seeds, as ``ntnsim
    compare`` does. One row per policy: ``policy``, ``mean_slot_aoi``, ``std_error``,
    ``difference`` (paired, from the reference), ``difference_std_error``,
    ``difference_percent``, ``above_bound_percent``, ``below_bound``, ``per_seed``,
    ``user_power_fraction`` and ``backhaul_power_fraction`` (the mean powers over their
    maxima, or None); the DataFrame's ``attrs`` hold ``scenario``, ``scenario_digest``,
    ``first_seed``, ``seeds``, ``reference`` and the ``bound``."""
    seed = _checks.seed("seed", seed)
    first_seed = _checks.seed("first_seed", first_seed)
    seeds = _checks.whole("seeds", seeds, 2, 100_000)
    threads = _checks.threads(threads)
    text, kind = source(scenario)
    result = _ntnsim.compare(text, _names(policies), seeds, first_seed, threads, as_sets(overrides), seed, kind)
    attrs = {k: v for k, v in result.items() if k != "rows"}
    return _table([{k: row[k] for k in COMPARE_COLUMNS} for row in result["rows"]], attrs)


def bound(scenario: ScenarioLike, overrides: Optional[Mapping[str, Any]] = None) -> Dict[str, Any]:
    """The lower bound on any policy's mean slot AoI in the scenario's world, as ``ntnsim
    bound`` computes it: ``episode_mean_slot_aoi``, ``long_run_mean_slot_aoi`` and the
    quantities they rest on."""
    text, kind = source(scenario)
    result: Dict[str, Any] = _ntnsim.bound(text, as_sets(overrides), kind)
    return result


def _sweep_rows(axes: List[str], records: List[Dict[str, Any]]) -> List[Dict[str, Any]]:
    rows = []
    for record in records:
        point = record["point"]
        row: Dict[str, Any] = {"index": point["index"], "replication": point["replication"], "seed": point["seed"]}
        row.update(zip(axes, point["values"]))
        summary = record["summary"]
        row.update({k: summary[k] for k in SUMMARY_COLUMNS})
        row.update({f"clips.{k}": v for k, v in summary["constraint_clips"].items()})
        rows.append(row)
    return rows


def sweep(
    scenario: ScenarioLike,
    folder: Union[str, "os.PathLike[str]", None] = None,
    threads: Optional[int] = None,
    force: bool = False,
    seed: Optional[int] = None,
    overrides: Optional[Mapping[str, Any]] = None,
) -> Table:
    """Runs the scenario's sweep as ``ntnsim sweep`` does, into ``folder`` (its runs resume
    there; a folder of another sweep is refused unless ``force``), or into a temporary folder
    removed afterwards when none is given. One row per run: ``index``, ``replication``,
    ``seed``, one column per axis (named by its path), and the run's summary (its constraint
    counters as ``clips.NAME``); ``attrs["axes"]`` lists the axes."""
    seed = _checks.seed("seed", seed)
    threads = _checks.threads(threads)
    text, kind = source(scenario)
    sets = as_sets(overrides)
    if folder is None:
        with tempfile.TemporaryDirectory(prefix="ntnsim-sweep-") as tmp:
            result = _ntnsim.sweep(text, os.path.join(tmp, "sweep"), threads, False, sets, seed, kind)
    else:
        result = _ntnsim.sweep(text, os.fspath(folder), threads, bool(force), sets, seed, kind)
    return _table(_sweep_rows(result["axes"], result["records"]), {"axes": result["axes"]})
