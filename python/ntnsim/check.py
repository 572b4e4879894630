"""Checks that this installation of ntnsim works, from any folder: the shipped paper scenario
builds by name, passes PettingZoo's parallel and AEC API tests and Gymnasium's ``check_env``
and vector checks, a pickled env continues as the original, the action interfaces decode (a
zero ``ranked`` action plays greedy's episode), and the shipped learned policy runs. Prints one line per check; exits non-zero on the first that fails.

    python -m ntnsim.check            # the paper's scenario, a short horizon
"""

from __future__ import annotations

import argparse
import pickle
import sys
import time
from typing import Callable, List, Tuple

import gymnasium
import numpy as np
from gymnasium.utils.env_checker import check_env
from pettingzoo.test import api_test, parallel_api_test

import ntnsim

Check = Tuple[str, Callable[[], None]]


def _pickled_continuation(scenario: str, overrides: dict[str, int]) -> None:
    env = ntnsim.parallel_env(scenario, seed=7, overrides=overrides)
    env.reset(seed=7)
    rng = np.random.default_rng(0)

    def actions() -> dict[str, np.ndarray]:
        return {a: rng.uniform(-1, 1, env.action_space(a).shape).astype(np.float32) for a in env.agents}

    env.step(actions())
    copy = pickle.loads(pickle.dumps(env))
    step = actions()
    left, right = env.step(step), copy.step(step)
    for agent in env.possible_agents:
        if not np.array_equal(left[0][agent], right[0][agent]) or left[1][agent] != right[1][agent]:
            raise AssertionError(f"the unpickled env diverged from the original for {agent}")


def _ages(env: ntnsim.ParallelEnv, act: Callable[[], dict[str, np.ndarray]]) -> List[float]:
    env.reset(seed=3)
    ages = []
    while env.agents:
        ages.append(env.step(act())[4][env.possible_agents[-1]]["aoi"])
    return ages


def _interfaces(scenario: str, overrides: dict[str, int]) -> None:
    _require(list(ntnsim.action_interfaces())[:2] == ["paper", "ranked"])
    ranked = ntnsim.parallel_env(scenario, overrides=overrides, actions="ranked")
    zero = {a: np.zeros(ranked.action_space(a).shape, np.float32) for a in ranked.possible_agents}
    paper = ntnsim.parallel_env(scenario, overrides=overrides)
    greedy = ntnsim.policy("greedy", paper)
    _require(_ages(ranked, lambda: zero) == _ages(paper, lambda: greedy(None)))


def checks(scenario: str, slots: int) -> List[Check]:
    short = {"world.horizon_slots": slots}
    return [
        ("shipped", lambda: _require("paper" in ntnsim.scenarios() and "paper-shared" in ntnsim.policies())),
        ("pettingzoo parallel_api_test", lambda: parallel_api_test(ntnsim.parallel_env(scenario, overrides=short), num_cycles=slots)),
        ("pettingzoo api_test (AEC)", lambda: api_test(ntnsim.env(scenario=scenario, overrides=short), num_cycles=slots)),
        ("gymnasium check_env", lambda: check_env(ntnsim.gym.NtnEnv(scenario, overrides=short), skip_render_check=True)),
        ("gymnasium make_vec", lambda: _vector(scenario, short)),
        ("pickle mid-episode", lambda: _pickled_continuation(scenario, short)),
        ("action interfaces", lambda: _interfaces(scenario, short)),
        ("shipped policy paper-shared", lambda: _require(ntnsim.run(scenario, policy="paper-shared", overrides=short)["slots"] > 0)),
    ]


def _vector(scenario: str, overrides: dict[str, int]) -> None:
    envs = gymnasium.make_vec("ntnsim/Ntn-v0", num_envs=2, vectorization_mode="vector_entry_point", scenario=scenario, overrides=overrides)
    observations, _ = envs.reset(seed=1)
    _require(observations.shape[0] == 2)
    envs.step(envs.action_space.sample())
    envs.close()


def _require(ok: bool) -> None:
    if not ok:
        raise AssertionError("not as expected")


def main() -> int:
    p = argparse.ArgumentParser(prog="python -m ntnsim.check", description=__doc__.split("\n\n")[0])
    p.add_argument("--scenario", default="paper", help="a shipped name, a file or RON text")
    p.add_argument("--slots", type=int, default=8, help="the horizon the checks play")
    a = p.parse_args()
    print(f"ntnsim {ntnsim.__version__} from {ntnsim.__file__}")
    for name, check in checks(a.scenario, a.slots):
        start = time.perf_counter()
        try:
            check()
        except Exception as e:  # noqa: BLE001  (every failure is reported, then the exit code says so)
            print(f"FAILED {name}: {type(e).__name__}: {e}")
            return 1
        print(f"ok     {name} ({time.perf_counter() - start:.2f} s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
