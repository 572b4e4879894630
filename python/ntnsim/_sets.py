"""`overrides` as the command line's ``--set PATH=VALUE`` strings."""

from __future__ import annotations

import json
from typing import Any, Mapping


def as_sets(overrides: Mapping[str, Any] | None) -> list[str]:
    """``{"world.users.count": 20}`` → ``["world.users.count=20"]`` (strings stay bare words,
    as on the command line; anything else is written as JSON)."""
    if overrides is None:
        return []
    if not isinstance(overrides, Mapping):
        raise ValueError(f"overrides: expected a dict of path → value, got {type(overrides).__name__}")
    sets = []
    for path, value in overrides.items():
        if not isinstance(path, str):
            raise ValueError(f"overrides: a path is a string like 'world.users.count', got {path!r}")
        text = value if isinstance(value, str) else json.dumps(value)
        sets.append(f"{path}={text}")
    return sets
