"""Arguments checked before anything changes: a refused call leaves the object as it was and
raises ``ValueError`` naming the parameter and what it takes."""

from __future__ import annotations

import numbers
from typing import Any

import numpy as np

SEED_MAX = 2**64 - 1


def whole(name: str, value: Any, low: int, high: int) -> int:
    """``value`` as an ``int`` in ``[low, high]``; booleans, floats and strings are refused."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Integral):
        raise ValueError(f"{name}: expected a whole number from {low} to {high}, got {value!r}")
    v = int(value)
    if not low <= v <= high:
        raise ValueError(f"{name}: must be at least {low} and at most {high}, got {v}")
    return v


def seed(name: str, value: Any) -> int | None:
    """A seed: ``None``, or a whole number from 0 to 2⁶⁴ − 1."""
    return None if value is None else whole(name, value, 0, SEED_MAX)


def threads(value: Any) -> int | None:
    """A thread count: ``None`` (every core) or 1 to 1024, as the command line's ``--threads``."""
    return None if value is None else whole("threads", value, 1, 1024)


def interface(value: Any) -> str:
    """An action interface's name (the extension says which names there are)."""
    if not isinstance(value, str):
        raise ValueError(f"actions: expected an action interface's name, got {value!r}")
    return value


def action(agent: str, value: Any, shape: tuple[int, ...]) -> np.ndarray:
    """An agent's action as ``float32`` of ``shape``: numbers only (no strings, no booleans)."""
    if type(value) is np.ndarray and value.dtype == np.float32 and value.shape == shape and value.flags.c_contiguous:
        # What a learner passes: the array ascontiguousarray would return, without its checks.
        return value
    a = np.asarray(value)
    if a.dtype.kind not in "fiu":
        raise ValueError(f"agent {agent}: actions are numbers, got an array of {a.dtype}")
    a = np.ascontiguousarray(a, dtype=np.float32)
    if a.shape != shape:
        what = "an action" if len(shape) == 1 else "actions"
        raise ValueError(f"agent {agent}: expected {what} of shape {shape}, got {a.shape}")
    return a


