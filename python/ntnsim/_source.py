"""What a scenario argument is: a file or a shipped scenario's name, RON text, or a dict."""

from __future__ import annotations

import json
import os
from typing import Any, Mapping, Tuple, Union

ScenarioLike = Union[str, "os.PathLike[str]", Mapping[str, Any]]


def _looks_like_ron(text: str) -> bool:
    """RON text, not a path: it opens with ``(`` once comments and blank lines are skipped."""
    for line in text.splitlines():
        stripped = line.strip()
        if not stripped or stripped.startswith("//"):
            continue
        return stripped.startswith("(")
    return False


def source(scenario: ScenarioLike) -> Tuple[str, str]:
    """``(text, kind)`` for the Rust side: ``kind`` is ``"path"`` (a file, or where none is at
    that path a shipped scenario's name such as ``"paper"``), ``"ron"`` (RON text) or
    ``"json"`` (a dict of the scenario's structure, like the RON file's)."""
    if isinstance(scenario, Mapping):
        try:
            return json.dumps(scenario), "json"
        except (TypeError, ValueError) as e:
            raise ValueError(f"scenario: a dict of plain values (numbers, strings, lists, dicts), {e}") from None
    if isinstance(scenario, os.PathLike):
        return os.fspath(scenario), "path"
    if not isinstance(scenario, str):
        raise ValueError(
            "scenario: expected a file, a shipped scenario's name (ntnsim.scenarios()), RON text "
            f"or a dict, got {type(scenario).__name__}"
        )
    return (scenario, "ron") if _looks_like_ron(scenario) else (scenario, "path")
