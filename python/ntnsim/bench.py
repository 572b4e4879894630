"""``python -m ntnsim.bench``: steps per second from Python on the paper scenario with random
actions, against the same loop in Rust alone, and ``VectorEnv`` against one env.

Build the extension optimised first (``pip install ./python``, or ``maturin develop --release
-m python/Cargo.toml``): a debug build measures the debug build. Reports the median of
``--runs`` runs, and the machine.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import time

from typing import Callable, Dict, List, Mapping, Optional, Tuple

import numpy as np
from gymnasium.spaces import Box

from . import _ntnsim
from ._source import source
from .env import ParallelEnv
from .vector import VectorEnv


def _actions(
    spaces: Mapping[str, Box], sets: int, rng: np.random.Generator, batch: Optional[int] = None
) -> List[Dict[str, np.ndarray]]:
    def shape(space: Box) -> Tuple[int, ...]:
        return space.shape if batch is None else (batch,) + space.shape

    return [{a: rng.uniform(-1, 1, shape(sp)).astype(np.float32) for a, sp in spaces.items()} for _ in range(sets)]


def one_env(scenario: str, steps: int) -> float:
    """Seconds for `steps` ParallelEnv steps with pre-drawn random actions (resets included)."""
    env = ParallelEnv(scenario)
    spaces = {a: env.action_space(a) for a in env.possible_agents}
    actions = _actions(spaces, 64, np.random.default_rng(0))
    env.reset()
    start = time.perf_counter()
    for t in range(steps):
        env.step(actions[t % 64])
        if not env.agents:
            env.reset()
    return time.perf_counter() - start


def vector_env(scenario: str, n: int, steps: int, threads: int | None) -> float:
    """Seconds for `steps` VectorEnv steps of `n` worlds."""
    venv = VectorEnv(n, scenario, threads=threads)
    spaces = {a: venv.action_space(a) for a in venv.possible_agents}
    actions = _actions(spaces, 8, np.random.default_rng(0), batch=n)
    venv.reset()
    start = time.perf_counter()
    for t in range(steps):
        venv.step(actions[t % 8])
    return time.perf_counter() - start


def vector_rust(scenario: str, n: int, steps: int, threads: int | None) -> float:
    """Seconds for `steps` steps of the extension's VectorEnv itself: no Python wrapper (its
    action checks, its step history for pickling, its dicts), so what is left is Rust's."""
    text, kind = source(scenario)
    venv = _ntnsim.VectorEnv(n, text, [], 1, threads, kind)
    rng = np.random.default_rng(0)
    actions = [[rng.uniform(-1, 1, (n, k)).astype(np.float32) for k in venv.action_sizes] for _ in range(8)]
    venv.reset(1)
    start = time.perf_counter()
    for t in range(steps):
        venv.step(actions[t % 8])
    return time.perf_counter() - start


def main() -> None:
    p = argparse.ArgumentParser(prog="python -m ntnsim.bench", description=__doc__.split("\n\n")[0])
    p.add_argument("--scenario", default="paper", help="a file or a shipped scenario's name")
    p.add_argument("--steps", type=int, default=2000)
    p.add_argument("--vector", type=int, default=16, help="worlds of the VectorEnv")
    p.add_argument("--threads", type=int, default=None, help="VectorEnv threads (default: all cores)")
    p.add_argument("--runs", type=int, default=5)
    p.add_argument("--json", action="store_true")
    a = p.parse_args()
    def med(f: Callable[[], float]) -> float:
        return statistics.median(f() for _ in range(a.runs))

    rust_s = med(lambda: _ntnsim.bench_rust_steps(a.scenario, a.steps))
    py_s = med(lambda: one_env(a.scenario, a.steps))
    vec_steps = max(1, a.steps // a.vector)
    vec_s = med(lambda: vector_env(a.scenario, a.vector, vec_steps, a.threads))
    vec_rust_s = med(lambda: vector_rust(a.scenario, a.vector, vec_steps, a.threads))
    cores = os.cpu_count() or 1
    result = {
        "machine": f"{platform.processor() or platform.machine()}, {cores} cores, Python {platform.python_version()}",
        "scenario": a.scenario,
        "rust_steps_per_s": a.steps / rust_s,
        "python_steps_per_s": a.steps / py_s,
        "python_over_rust": rust_s / py_s,
        "ffi_overhead_us_per_step": 1e6 * (py_s - rust_s) / a.steps,
        "vector_world_steps_per_s": a.vector * vec_steps / vec_s,
        "vector_over_one_env_per_core": (a.vector * vec_steps / vec_s) / (a.steps / py_s) / min(cores, a.threads or cores),
        "vector_rust_world_steps_per_s": a.vector * vec_steps / vec_rust_s,
        "vector_wrapper_share": 1 - vec_rust_s / vec_s,
        "runs": a.runs,
    }
    if a.json:
        print(json.dumps(result, indent=2))
        return
    print(f"{result['machine']}; {a.scenario}; median of {a.runs} runs")
    print(f"  Rust env alone        {result['rust_steps_per_s']:10.0f} steps/s")
    print(f"  ParallelEnv (Python)  {result['python_steps_per_s']:10.0f} steps/s  "
          f"({100 * result['python_over_rust']:.0f} % of Rust; {result['ffi_overhead_us_per_step']:.1f} µs a step over it)")
    print(f"  VectorEnv({a.vector})         {result['vector_world_steps_per_s']:10.0f} world-steps/s  "
          f"({result['vector_over_one_env_per_core']:.2f}× one env per core)")
    print(f"  its Rust part alone   {result['vector_rust_world_steps_per_s']:10.0f} world-steps/s  "
          f"(the Python wrapper takes {100 * result['vector_wrapper_share']:.0f} % of a VectorEnv step)")


if __name__ == "__main__":
    main()
