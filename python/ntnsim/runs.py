"""Whole runs and checkpoints."""

from __future__ import annotations

from typing import Any, Mapping

import numpy as np

from . import _checks, _ntnsim
from ._sets import as_sets
from ._source import ScenarioLike, source


def run(
    scenario: ScenarioLike,
    policy: str | None = None,
    seed: int | None = None,
    overrides: Mapping[str, Any] | None = None,
    per_slot: bool = False,
) -> dict[str, Any]:
    """Runs ``scenario`` (a file, a shipped name, RON text or a dict) as ``ntnsim run`` does
    (``policy`` instead of the scenario's: a built-in name, a shipped policy or a checkpoint
    folder) and returns its summary — the
    ``summary.json`` of ``ntnsim run``, the same fingerprint. With ``per_slot`` the summary's
    ``"per_slot"`` holds the per-slot table (the columns of ``slots.csv``): a pandas DataFrame when
    pandas is installed, else a list of dicts."""
    seed = _checks.seed("seed", seed)
    text, kind = source(scenario)
    summary, rows = _ntnsim.run(text, policy, seed, as_sets(overrides), bool(per_slot), kind)
    if per_slot:
        try:
            import pandas

            summary["per_slot"] = pandas.DataFrame(rows)
        except ImportError:
            summary["per_slot"] = rows
    return summary


def load_actors(path: str) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
    """A checkpoint or policy folder of ``ntnsim train`` / ``ntnsim export``: its tensors
    (``weights.safetensors``) as float32 arrays by name, and its ``checkpoint.json``."""
    return _ntnsim.load_actors(str(path))
