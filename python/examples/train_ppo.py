"""Independent PPO (CleanRL's continuous-action recipe) over ntnsim's VectorEnv, in NumPy only.

Each agent (uav_0, uav_1, hap) has its own Gaussian actor and critic (two tanh layers of 64),
learns from its own observation and the shared reward (minus the slot's mean AoI), with GAE,
the clipped surrogate, Adam, running observation normalisation and reward scaling. Episodes that end by the
horizon are bootstrapped from Gymnasium's final observation (same-step autoreset).

    python python/examples/train_ppo.py --scenario train_small --seconds 120 --actions optimiser_priority

``--actions`` is the action interface the agents learn on (``ntnsim.action_interfaces()``):
``optimiser_priority`` (the default: one worth offset per user over the resource optimiser),
``ranked`` (one score per user over the shared plan), ``optimiser`` or ``paper`` (the raw action).
Then it scores the learned policy (its mean action) against the trivial baselines of the same
interface (uniform random actions, the zero action — the plan the interface is relative to —
and small N(0, 0.1²) noise around zero) and the greedy and MaxAge schedulers on held-out seeds,
the same seeds for all (paired), and prints the mean slot AoI of each, the paired differences
and their standard errors. Training plays the episodes of
`VectorEnv(seed=--seed)`; the held-out seeds are 2**40 + 100, 101, … (a range no world of that
plan draws, apart from the seeds the settings were chosen on). The README's "From Python" gives the result on a 2-core machine.
"""

from __future__ import annotations

import argparse
import math
import statistics
import time
from dataclasses import dataclass, field
from typing import Dict, List, Tuple

import numpy as np
import numpy.typing as npt

import ntnsim
from ntnsim import evaluation

Array = npt.NDArray[np.float64]
# The evaluation seeds: 2**40 + 100 + k. The settings (lr 1e-3, γ 0.99, the reward scaling) were
# chosen on 2**40 + k, k < 20, so the seeds a result is reported on took no part in choosing them.
HELD_OUT = 2**40 + 100


class Adam:
    """Adam over a list of arrays, updated in place."""

    def __init__(self, params: List[Array], lr: float) -> None:
        self.params, self.lr, self.t = params, lr, 0
        self.m = [np.zeros_like(p) for p in params]
        self.v = [np.zeros_like(p) for p in params]

    def step(self, grads: List[Array], max_norm: float = 0.5) -> None:
        norm = math.sqrt(sum(float((g * g).sum()) for g in grads))
        scale = min(1.0, max_norm / (norm + 1e-8))
        self.t += 1
        for p, g, m, v in zip(self.params, grads, self.m, self.v):
            g = g * scale
            m += 0.1 * (g - m)
            v += 0.001 * (g * g - v)
            m_hat, v_hat = m / (1 - 0.9**self.t), v / (1 - 0.999**self.t)
            p -= self.lr * m_hat / (np.sqrt(v_hat) + 1e-5)


class Mlp:
    """`in → 64 → 64 → out`, tanh hidden layers; `backward` returns the parameters' gradients."""

    def __init__(self, rng: np.random.Generator, sizes: Tuple[int, int], out_gain: float) -> None:
        n_in, n_out = sizes
        dims = [(n_in, 64), (64, 64), (64, n_out)]
        gains = [math.sqrt(2), math.sqrt(2), out_gain]
        # Orthogonal initialisation, as CleanRL's layer_init.
        self.weights = [_orthogonal(rng, d, g) for d, g in zip(dims, gains)]
        self.biases = [np.zeros(d[1]) for d in dims]

    @property
    def params(self) -> List[Array]:
        return self.weights + self.biases

    def forward(self, x: Array) -> Tuple[Array, List[Array]]:
        activations = [x]
        for k, (w, b) in enumerate(zip(self.weights, self.biases)):
            x = x @ w + b
            if k < 2:
                x = np.tanh(x)
            activations.append(x)
        return x, activations

    def backward(self, activations: List[Array], grad_out: Array) -> List[Array]:
        grad_w: List[Array] = [np.empty(0)] * 3
        grad_b: List[Array] = [np.empty(0)] * 3
        g = grad_out
        for k in (2, 1, 0):
            if k < 2:
                g = g * (1 - activations[k + 1] ** 2)
            grad_w[k], grad_b[k] = activations[k].T @ g, g.sum(axis=0)
            g = g @ self.weights[k].T
        return grad_w + grad_b


def _orthogonal(rng: np.random.Generator, dims: Tuple[int, int], gain: float) -> Array:
    q, r = np.linalg.qr(rng.standard_normal((max(dims), min(dims))))
    q = q * np.sign(np.diag(r))
    return gain * (q if dims[0] >= dims[1] else q.T)


@dataclass
class Normaliser:
    """Running mean and variance of the observations (Welford, batched)."""

    mean: Array
    var: Array
    count: float = 1e-4

    def update(self, x: Array) -> None:
        batch_mean, batch_var, n = x.mean(axis=0), x.var(axis=0), x.shape[0]
        delta, total = batch_mean - self.mean, self.count + n
        self.mean = self.mean + delta * n / total
        self.var = (self.var * self.count + batch_var * n + delta**2 * self.count * n / total) / total
        self.count = total

    def __call__(self, x: Array) -> Array:
        return np.clip((x - self.mean) / np.sqrt(self.var + 1e-8), -10, 10)


class RewardScaler:
    """Divides rewards by the running standard deviation of the discounted return (Gymnasium's
    NormalizeReward, which CleanRL's PPO uses): the critic then fits values of order one."""

    def __init__(self, worlds: int, gamma: float) -> None:
        self.returns, self.gamma = np.zeros(worlds), gamma
        self.stats = Normaliser(np.zeros(1), np.ones(1))

    def __call__(self, reward: Array, ended: Array) -> Array:
        self.returns = self.returns * self.gamma + reward
        self.stats.update(self.returns[:, None])
        self.returns = np.where(ended, 0.0, self.returns)
        return np.asarray(reward / np.sqrt(self.stats.var[0] + 1e-8))


@dataclass
class Learner:
    """One agent's actor, critic, log standard deviations and optimiser."""

    actor: Mlp
    critic: Mlp
    log_std: Array
    norm: Normaliser
    lr: float = 3e-4
    optimiser: Adam = field(init=False)

    def __post_init__(self) -> None:
        self.optimiser = Adam(self.actor.params + self.critic.params + [self.log_std], lr=self.lr)

    def act(self, rng: np.random.Generator, obs: Array) -> Tuple[Array, Array, Array]:
        """Sampled actions, their log-probabilities and the values of `obs` (normalised)."""
        mean, _ = self.actor.forward(obs)
        std = np.exp(self.log_std)
        action = mean + std * rng.standard_normal(mean.shape)
        value, _ = self.critic.forward(obs)
        return action, _log_prob(action, mean, self.log_std), value[:, 0]

    def update(self, batch: Dict[str, Array], clip: float = 0.2) -> None:
        """One minibatch step on the clipped surrogate plus half the squared value error."""
        mean, actor_acts = self.actor.forward(batch["obs"])
        value, critic_acts = self.critic.forward(batch["obs"])
        std = np.exp(self.log_std)
        ratio = np.exp(_log_prob(batch["act"], mean, self.log_std) - batch["logp"])
        adv = batch["adv"]
        adv = (adv - adv.mean()) / (adv.std() + 1e-8)
        # d(-min(r·A, clip(r)·A))/d log p: -r·A where the unclipped term is the smaller one.
        live = np.where(adv >= 0, ratio <= 1 + clip, ratio >= 1 - clip)
        d_logp = -(ratio * adv * live) / len(adv)
        z = (batch["act"] - mean) / std
        grads_actor = self.actor.backward(actor_acts, d_logp[:, None] * z / std)
        grad_log_std = (d_logp[:, None] * (z**2 - 1)).sum(axis=0)
        d_value = (value[:, 0] - batch["ret"]) / len(adv)
        grads_critic = self.critic.backward(critic_acts, d_value[:, None])
        self.optimiser.step(grads_actor + grads_critic + [grad_log_std])


def _log_prob(action: Array, mean: Array, log_std: Array) -> Array:
    z = (action - mean) / np.exp(log_std)
    return np.asarray(-(0.5 * z**2 + log_std + 0.5 * math.log(2 * math.pi)).sum(axis=1))


def gae(rewards: Array, values: Array, next_values: Array, ends: Array, gamma: float = 0.99) -> Tuple[Array, Array]:
    """Advantages and returns (discount γ, λ = 0.95) of a `(T, n)` rollout; `next_values` holds
    each step's bootstrap (0 where the episode terminated), `ends` where an episode ended."""
    lam = 0.95
    adv = np.zeros_like(rewards)
    last = np.zeros(rewards.shape[1])
    for t in reversed(range(len(rewards))):
        delta = rewards[t] + gamma * next_values[t] - values[t]
        last = delta + gamma * lam * (1 - ends[t]) * last
        adv[t] = last
    return adv, adv + values


@dataclass
class Settings:
    """What a training run is given."""

    scenario: str = "train_small"
    worlds: int = 16
    seconds: float = 120.0
    seed: int = 0
    iterations: int = 10**9
    lr: float = 1e-3
    gamma: float = 0.99
    actions: str = "optimiser_priority"


def train(settings: Settings) -> Dict[str, Learner]:
    scenario, worlds, seconds, seed, iterations = settings.scenario, settings.worlds, settings.seconds, settings.seed, settings.iterations
    rng = np.random.default_rng(seed)
    venv = ntnsim.VectorEnv(worlds, scenario, seed=seed, actions=settings.actions)
    learners = {
        a: Learner(
            Mlp(rng, (venv.observation_space(a).shape[0], venv.action_space(a).shape[0]), 0.01),
            Mlp(rng, (venv.observation_space(a).shape[0], 1), 1.0),
            np.full(venv.action_space(a).shape[0], -0.5),
            Normaliser(np.zeros(venv.observation_space(a).shape[0]), np.ones(venv.observation_space(a).shape[0])),
            lr=settings.lr,
        )
        for a in venv.possible_agents
    }
    obs = {a: o.astype(np.float64) for a, o in venv.reset().items()}
    scale = RewardScaler(worlds, settings.gamma)
    start, iteration, steps = time.perf_counter(), 0, 64
    while time.perf_counter() - start < seconds and iteration < iterations:
        rollout: Dict[str, Dict[str, List[Array]]] = {a: {k: [] for k in ("obs", "act", "logp", "val", "next")} for a in learners}
        rewards, ends, aoi = [], [], []
        for _ in range(steps):
            actions = {}
            for a, learner in learners.items():
                learner.norm.update(obs[a])
                x = learner.norm(obs[a])
                act, logp, val = learner.act(rng, x)
                for k, v in zip(("obs", "act", "logp", "val"), (x, act, logp, val)):
                    rollout[a][k].append(v)
                actions[a] = np.clip(act, -1, 1).astype(np.float32)
            new_obs, reward, terminated, truncated, info = venv.step(actions)
            finals = info.get("final_observation", {})
            for a, learner in learners.items():
                last = np.where(truncated[:, None], finals.get(a, new_obs[a]), new_obs[a]).astype(np.float64)
                _, _, bootstrap = learner.act(rng, learner.norm(last))
                rollout[a]["next"].append(np.where(terminated, 0.0, bootstrap))
            ended = terminated | truncated
            rewards.append(scale(reward.astype(np.float64), ended))
            ends.append(ended.astype(np.float64))
            aoi.append(float(np.mean(info["mean_slot_aoi"])))
            obs = {a: o.astype(np.float64) for a, o in new_obs.items()}
        for a, learner in learners.items():
            r = {k: np.stack(v) for k, v in rollout[a].items()}
            adv, ret = gae(np.stack(rewards), r["val"], r["next"], np.stack(ends), settings.gamma)
            flat = {"obs": r["obs"], "act": r["act"], "logp": r["logp"], "adv": adv, "ret": ret}
            flat = {k: v.reshape((steps * worlds,) + v.shape[2:]) for k, v in flat.items()}
            for _ in range(4):
                order = rng.permutation(steps * worlds)
                for part in np.array_split(order, 4):
                    learner.update({k: v[part] for k, v in flat.items()})
        iteration += 1
        print(f"iteration {iteration:3d}  {time.perf_counter() - start:6.1f} s  batch mean slot AoI {statistics.fmean(aoi):.3f}")
    return learners


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--scenario", default="train_small")
    p.add_argument("--worlds", type=int, default=16)
    p.add_argument("--seconds", type=float, default=120.0, help="training time")
    p.add_argument("--iterations", type=int, default=10**9, help="at most this many iterations")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--lr", type=float, default=1e-3)
    p.add_argument("--gamma", type=float, default=0.99)
    p.add_argument("--eval-seeds", type=int, default=30)
    p.add_argument("--actions", default="optimiser_priority", choices=sorted(ntnsim.action_interfaces()))
    a = p.parse_args()
    learners = train(Settings(a.scenario, a.worlds, a.seconds, a.seed, a.iterations, a.lr, a.gamma, a.actions))
    seeds = [HELD_OUT + k for k in range(a.eval_seeds)]

    def learned(env: ntnsim.ParallelEnv, observations: Dict[str, np.ndarray]) -> Dict[str, np.ndarray]:
        out = {}
        for agent, obs in observations.items():
            mean, _ = learners[agent].actor.forward(learners[agent].norm(obs.astype(np.float64)[None]))
            out[agent] = np.clip(mean[0], -1, 1).astype(np.float32)
        return out

    # The trivial baselines play the learner's interface; the schedulers the paper's actions.
    policies = {"ppo": (learned, a.actions), **evaluation.baseline_policies(a.actions, seed=a.seed + 1)}
    scores = {name: evaluation.evaluate(act, a.scenario, seeds, actions) for name, (act, actions) in policies.items()}
    print("\n".join(evaluation.paired_table(scores, "ppo")))

if __name__ == "__main__":
    main()
