"""Scoring a policy written in Python on held-out seeds, paired, beside the trivial baselines
and the classical schedulers: what an RL example prints (``python/examples``).

>>> seeds = [2**40 + 100 + k for k in range(30)]
>>> scores = {name: evaluate(act, "train_small", seeds, actions) for name, (act, actions) in
...           baseline_policies("optimiser_priority", seed=1).items()}
>>> print("\\n".join(paired_table(scores, "zero")))  # "zero" minus each other policy

A policy is a callable ``(env, observations) → actions`` on a :class:`ntnsim.ParallelEnv` of
its action interface; every policy plays the same seeds (one episode each), so differences are
paired.
"""

from __future__ import annotations

import math
import statistics
from typing import Callable, Dict, List, Mapping, Optional, Sequence, Tuple

import numpy as np

from .env import ParallelEnv, parallel_env, policy
from ._source import ScenarioLike

#: ``(env, observations) → actions``: a policy for :func:`evaluate`.
Act = Callable[[ParallelEnv, Dict[str, np.ndarray]], Dict[str, np.ndarray]]


def evaluate(
    act: Act,
    scenario: ScenarioLike,
    seeds: Sequence[int],
    actions: str = "paper",
    overrides: Optional[Mapping[str, object]] = None,
) -> List[float]:
    """The mean slot AoI of one episode per seed of ``seeds``, ``act`` choosing every slot's
    actions of the interface ``actions``."""
    out = []
    for seed in seeds:
        env = parallel_env(scenario, seed=seed, overrides=overrides, actions=actions)
        observations, _ = env.reset(seed=seed)
        ages = []
        while env.agents:
            observations, _, _, _, infos = env.step(act(env, observations))
            ages.append(infos[env.possible_agents[-1]]["aoi"])
        out.append(statistics.fmean(ages))
    return out


def baseline_policies(actions: str, seed: int) -> Dict[str, Tuple[Act, str]]:
    """The trivial baselines on the interface ``actions`` — ``random`` (uniform in
    ``[-1, 1]``), ``zero`` (the plan the interface is relative to) and ``noise`` (N(0, 0.1²),
    what an untrained actor with small outputs plays), drawn from ``seed`` — and the ``greedy``
    and ``max_age`` schedulers on the paper's actions: ``{name: (policy, its interface)}``."""
    rng = np.random.default_rng(seed)

    def random(env: ParallelEnv, _: Dict[str, np.ndarray]) -> Dict[str, np.ndarray]:
        return {a: rng.uniform(-1, 1, env.action_space(a).shape).astype(np.float32) for a in env.agents}

    def zero(env: ParallelEnv, _: Dict[str, np.ndarray]) -> Dict[str, np.ndarray]:
        return {a: np.zeros(env.action_space(a).shape, np.float32) for a in env.agents}

    def noise(env: ParallelEnv, _: Dict[str, np.ndarray]) -> Dict[str, np.ndarray]:
        return {a: np.clip(rng.normal(0.0, 0.1, env.action_space(a).shape), -1, 1).astype(np.float32) for a in env.agents}

    def scheduler(name: str) -> Act:
        return lambda env, _: policy(name, env)(None)

    return {
        "random": (random, actions),
        "zero": (zero, actions),
        "noise": (noise, actions),
        "greedy": (scheduler("greedy"), "paper"),
        "max_age": (scheduler("max_age"), "paper"),
    }


def paired_difference(a: Sequence[float], b: Sequence[float]) -> Tuple[float, float]:
    """The mean of ``a − b`` seed by seed and its standard error."""
    diff = [x - y for x, y in zip(a, b)]
    se = statistics.stdev(diff) / math.sqrt(len(diff)) if len(diff) > 1 else float("nan")
    return statistics.fmean(diff), se


def paired_table(scores: Mapping[str, Sequence[float]], learned: str) -> List[str]:
    """Lines: each policy's mean slot AoI, then ``learned`` minus each other one, paired."""
    lines = [f"{name:8s} mean slot AoI {statistics.fmean(v):.3f} on {len(v)} held-out seeds" for name, v in scores.items()]
    for other, values in scores.items():
        if other != learned:
            mean, se = paired_difference(scores[learned], values)
            lines.append(f"{learned} − {other}: {mean:+.3f} ± {se:.3f} (paired, standard error)")
    return lines
