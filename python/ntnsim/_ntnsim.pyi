"""Types of the Rust extension `ntnsim._ntnsim` (python/src): checked against it by stubtest."""

from typing import Any, List, Optional, Tuple

from typing_extensions import Self, TypeAlias, final

import numpy as np
import numpy.typing as npt

__version__: str

_F32: TypeAlias = npt.NDArray[np.float32]

__all__ = [
    "Env",
    "VectorEnv",
    "world_seed",
    "episode_seed",
    "_panic_for_test",
    "run",
    "load_actors",
    "bench_rust_steps",
    "compare",
    "bound",
    "sweep",
    "shipped_scenarios",
    "shipped_policies",
    "shipped_scenario_text",
    "__version__",
]

@final
class Env:
    def __new__(
        cls,
        scenario: str,
        sets: List[str] = ...,
        seed: Optional[int] = None,
        trail: bool = False,
        kind: str = "path",
    ) -> Self: ...
    @property
    def agents(self) -> List[str]: ...
    @property
    def observation_sizes(self) -> List[int]: ...
    @property
    def action_sizes(self) -> List[int]: ...
    @property
    def seed(self) -> int: ...
    @property
    def name(self) -> str: ...
    def scenario_ron(self) -> str: ...
    def reset(self, seed: int) -> List[_F32]: ...
    def step(self, actions: List[_F32]) -> Tuple[List[_F32], List[float], bool, bool, dict[str, Any]]: ...
    def layouts(self) -> List[dict[str, Any]]: ...
    def state(self) -> _F32: ...
    def check_policy(self, name: str) -> None: ...
    def policy_actions(self, name: str) -> List[_F32]: ...
    def fingerprint(self) -> Optional[str]: ...
    def is_done(self) -> bool: ...
    def render_rgb(self) -> npt.NDArray[np.uint8]: ...
    def render_png(self, stem: str) -> None: ...

@final
class VectorEnv:
    def __new__(
        cls,
        n: int,
        scenario: str,
        sets: List[str] = ...,
        seed: Optional[int] = None,
        threads: Optional[int] = None,
        kind: str = "path",
        autoreset: str = "same_step",
    ) -> Self: ...
    def __len__(self) -> int: ...
    @property
    def agents(self) -> List[str]: ...
    @property
    def observation_sizes(self) -> List[int]: ...
    @property
    def action_sizes(self) -> List[int]: ...
    @property
    def seed(self) -> int: ...
    @property
    def episodes(self) -> List[int]: ...
    @property
    def pending(self) -> List[bool]: ...
    def episode_seeds(self) -> List[int]: ...
    def reset(self, seed: Optional[int] = None) -> List[_F32]: ...
    def restore(self, world: int, episode: int, steps: List[List[_F32]], pending: bool) -> None: ...
    def observations(self) -> List[_F32]: ...
    def step(
        self, actions: List[_F32]
    ) -> Tuple[
        List[_F32],
        _F32,
        npt.NDArray[np.bool_],
        npt.NDArray[np.bool_],
        npt.NDArray[np.float64],
        npt.NDArray[np.bool_],
        Optional[List[_F32]],
    ]: ...

def world_seed(seed: int, index: int) -> int: ...
def episode_seed(seed: int, k: int) -> int: ...
def _panic_for_test() -> None: ...
def run(
    scenario: str,
    policy: Optional[str] = None,
    seed: Optional[int] = None,
    sets: List[str] = ...,
    per_slot: bool = False,
    kind: str = "path",
) -> Tuple[dict[str, Any], Optional[List[dict[str, Any]]]]: ...
def load_actors(path: str) -> Tuple[dict[str, npt.NDArray[np.float32]], dict[str, Any]]: ...
def bench_rust_steps(scenario: str, steps: int, sets: List[str] = ...) -> float: ...
def compare(
    scenario: str,
    policies: List[str] = ...,
    seeds: int = 30,
    first_seed: Optional[int] = None,
    threads: Optional[int] = None,
    sets: List[str] = ...,
    seed: Optional[int] = None,
    kind: str = "path",
) -> dict[str, Any]: ...
def bound(scenario: str, sets: List[str] = ..., kind: str = "path") -> dict[str, Any]: ...
def sweep(
    scenario: str,
    folder: str,
    threads: Optional[int] = None,
    force: bool = False,
    sets: List[str] = ...,
    seed: Optional[int] = None,
    kind: str = "path",
) -> dict[str, Any]: ...
def shipped_scenarios() -> List[str]: ...
def shipped_policies() -> List[str]: ...
def shipped_scenario_text(name: str) -> str: ...
