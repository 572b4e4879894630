"""Stable-Baselines3 PPO on ntnsim's Rust vector (``ntnsim.sb3.SB3VecEnv``), one file.

One learner acts for every agent (their observations and actions joined), on the action
interface ``--actions``; ``VecNormalize`` normalises observations and rewards. Then it scores
the learned policy (deterministic) beside the trivial baselines of the same interface and the
greedy and MaxAge schedulers on held-out seeds 2**40 + 100, 101, …, paired.

    python python/examples/sb3_ppo.py --scenario train_small --timesteps 100000 --actions optimiser_priority

It needs SB3 and PyTorch beside ntnsim (docs/python.md, "Stable-Baselines3").
"""

from __future__ import annotations

import argparse
import time
from typing import Dict

import numpy as np
from stable_baselines3 import PPO
from stable_baselines3.common.vec_env import VecNormalize

import ntnsim
from ntnsim import evaluation
from ntnsim.sb3 import SB3VecEnv

HELD_OUT = 2**40 + 100


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--scenario", default="train_small")
    p.add_argument("--worlds", type=int, default=8)
    p.add_argument("--timesteps", type=int, default=100_000)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--eval-seeds", type=int, default=30)
    p.add_argument("--actions", default="optimiser_priority", choices=sorted(ntnsim.action_interfaces()))
    a = p.parse_args()

    venv = VecNormalize(SB3VecEnv(a.worlds, a.scenario, seed=a.seed, actions=a.actions), gamma=0.99)
    model = PPO("MlpPolicy", venv, n_steps=128, batch_size=256, seed=a.seed, device="cpu", verbose=0)
    start = time.perf_counter()
    model.learn(a.timesteps)
    print(f"trained {model.num_timesteps} steps in {time.perf_counter() - start:.1f} s")
    venv.training = False

    def learned(env: ntnsim.ParallelEnv, observations: Dict[str, np.ndarray]) -> Dict[str, np.ndarray]:
        joined = np.concatenate([observations[agent] for agent in env.possible_agents])[None]
        action, _ = model.predict(venv.normalize_obs(joined), deterministic=True)
        cuts = np.cumsum([env.action_space(agent).shape[0] for agent in env.possible_agents])[:-1]
        parts = np.split(np.clip(action[0], -1, 1).astype(np.float32), cuts)
        return dict(zip(env.possible_agents, parts))

    seeds = [HELD_OUT + k for k in range(a.eval_seeds)]
    policies = {"sb3_ppo": (learned, a.actions), **evaluation.baseline_policies(a.actions, seed=a.seed + 1)}
    scores = {name: evaluation.evaluate(act, a.scenario, seeds, actions) for name, (act, actions) in policies.items()}
    print("\n".join(evaluation.paired_table(scores, "sb3_ppo")))


if __name__ == "__main__":
    main()
