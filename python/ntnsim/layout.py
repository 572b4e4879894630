"""What every index of an agent's observation and action means, and its bounds.

>>> env = ntnsim.parallel_env("paper")
>>> aoi = env.layout("uav_0").observation["aoi"]        # a slice
>>> observations["uav_0"][aoi]                           # every user's age, over 10 slots
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Dict, Iterator, List, Mapping

import numpy as np


@dataclass(frozen=True)
class Segment:
    """A run of values of one meaning: ``vector[segment.slice]``."""

    name: str
    start: int
    len: int
    low: float
    high: float
    meaning: str

    @property
    def slice(self) -> slice:
        return slice(self.start, self.start + self.len)


class Segments(Mapping[str, slice]):
    """An observation's or action's segments in order; ``segments["aoi"]`` is its slice and
    ``segments.segment("aoi")`` the whole description."""

    def __init__(self, segments: List[Segment]) -> None:
        self._segments = segments
        self._by_name: Dict[str, Segment] = {s.name: s for s in segments}

    def __getitem__(self, name: str) -> slice:
        return self.segment(name).slice

    def segment(self, name: str) -> Segment:
        try:
            return self._by_name[name]
        except KeyError:
            raise KeyError(f"no segment {name!r}; the segments are {', '.join(self._by_name)}") from None

    def __iter__(self) -> Iterator[str]:
        return iter(self._by_name)

    def __len__(self) -> int:
        return len(self._segments)

    @property
    def size(self) -> int:
        return sum(s.len for s in self._segments)

    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """``(low, high)``, one value per index, ``float32``."""
        low = np.concatenate([np.full(s.len, s.low, dtype=np.float32) for s in self._segments] or [np.zeros(0, np.float32)])
        high = np.concatenate([np.full(s.len, s.high, dtype=np.float32) for s in self._segments] or [np.zeros(0, np.float32)])
        return low, high

    def __repr__(self) -> str:
        return "Segments(" + ", ".join(f"{s.name}[{s.start}:{s.start + s.len}]" for s in self._segments) + ")"


@dataclass(frozen=True)
class Layout:
    """One agent's observation and action, segment by segment."""

    observation: Segments
    action: Segments

    @staticmethod
    def of(raw: Mapping[str, Any]) -> "Layout":
        def segments(key: str) -> Segments:
            return Segments([Segment(**s) for s in raw[key]])

        return Layout(observation=segments("observation"), action=segments("action"))
