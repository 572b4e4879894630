"""The PPO example (examples/train_ppo.py) computes its gradients by hand, so they are checked
against central finite differences of the losses they differentiate, and the script is run
for one iteration end to end (training on its default action interface, held-out scoring
beside the trivial baselines and the schedulers, the paired differences)."""

from __future__ import annotations

import importlib.util
import pathlib
import subprocess
import sys
from types import ModuleType
from typing import Callable, List

import numpy as np

EXAMPLE = pathlib.Path(__file__).resolve().parents[1] / "examples" / "train_ppo.py"


def _example() -> ModuleType:
    spec = importlib.util.spec_from_file_location("train_ppo", EXAMPLE)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module  # dataclasses look their module up
    spec.loader.exec_module(module)
    return module


def _numeric(loss: Callable[[], float], params: List[np.ndarray], h: float = 1e-6) -> List[np.ndarray]:
    grads = []
    for p in params:
        g = np.zeros_like(p)
        for i in np.ndindex(p.shape):
            keep = p[i]
            p[i] = keep + h
            up = loss()
            p[i] = keep - h
            down = loss()
            p[i] = keep
            g[i] = (up - down) / (2 * h)
        grads.append(g)
    return grads


def test_mlp_backward_is_the_gradient_of_a_linear_readout() -> None:
    ppo = _example()
    rng = np.random.default_rng(3)
    net = ppo.Mlp(rng, (5, 3), 1.0)
    x, weights = rng.standard_normal((4, 5)), rng.standard_normal((4, 3))
    loss = lambda: float((net.forward(x)[0] * weights).sum())  # noqa: E731
    _, activations = net.forward(x)
    for analytic, numeric in zip(net.backward(activations, weights), _numeric(loss, net.params)):
        np.testing.assert_allclose(analytic, numeric, rtol=1e-5, atol=1e-7)


def test_ppo_update_descends_the_clipped_surrogate_and_value_loss() -> None:
    ppo = _example()
    rng = np.random.default_rng(4)
    learner = ppo.Learner(ppo.Mlp(rng, (3, 2), 1.0), ppo.Mlp(rng, (3, 1), 1.0), np.full(2, -0.5), ppo.Normaliser(np.zeros(3), np.ones(3)))
    obs = rng.standard_normal((6, 3))
    mean, _ = learner.actor.forward(obs)
    act = mean + 0.3 * rng.standard_normal(mean.shape)
    # Old log-probabilities away from the current ones, so that some ratios leave [0.8, 1.2]
    # and the clipped branch is exercised too.
    logp = ppo._log_prob(act, mean, learner.log_std) + rng.uniform(-0.4, 0.4, 6)
    batch = {"obs": obs, "act": act, "logp": logp, "adv": rng.standard_normal(6), "ret": rng.standard_normal(6)}

    def loss() -> float:
        mean, _ = learner.actor.forward(obs)
        value, _ = learner.critic.forward(obs)
        ratio = np.exp(ppo._log_prob(act, mean, learner.log_std) - logp)
        adv = (batch["adv"] - batch["adv"].mean()) / (batch["adv"].std() + 1e-8)
        surrogate = -np.minimum(ratio * adv, np.clip(ratio, 0.8, 1.2) * adv).mean()
        return float(surrogate + 0.5 * ((value[:, 0] - batch["ret"]) ** 2).mean())

    params = learner.actor.params + learner.critic.params + [learner.log_std]
    numeric = _numeric(loss, params)
    captured: List[List[np.ndarray]] = []
    learner.optimiser.step = lambda grads, max_norm=0.5: captured.append(grads)
    learner.update(batch)
    for analytic, expected in zip(captured[0], numeric):
        np.testing.assert_allclose(analytic, expected, rtol=1e-4, atol=1e-6)


def test_gae_by_hand() -> None:
    ppo = _example()
    # Two steps, one world, the episode ending after the second: δ1 = 1 + 0.99·0 − 0.5 = 0.5,
    # A1 = 0.5; δ0 = 0 + 0.99·0.5 − 0.2 = 0.295, A0 = 0.295 + 0.99·0.95·0.5 = 0.76525.
    adv, ret = ppo.gae(np.array([[0.0], [1.0]]), np.array([[0.2], [0.5]]), np.array([[0.5], [0.0]]), np.array([[0.0], [1.0]]))
    np.testing.assert_allclose(adv[:, 0], [0.76525, 0.5])
    np.testing.assert_allclose(ret[:, 0], [0.96525, 1.0])


def test_the_script_trains_and_scores_on_held_out_seeds() -> None:
    out = subprocess.run(
        [sys.executable, str(EXAMPLE), "--scenario", "smoke", "--worlds", "2", "--iterations", "1", "--eval-seeds", "2"],
        capture_output=True, text=True, timeout=600,
    )
    assert out.returncode == 0, out.stderr
    assert "iteration   1" in out.stdout
    for name in ("ppo", "random", "zero", "noise", "greedy", "max_age"):
        assert f"{name:8s} mean slot AoI" in out.stdout, out.stdout
        assert name == "ppo" or f"ppo − {name}:" in out.stdout, out.stdout
