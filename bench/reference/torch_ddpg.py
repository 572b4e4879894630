"""An independent PyTorch reference for ``ntnsim bench train``: one DDPG/MADDPG update written
the way PyTorch's own documentation and CleanRL's DDPG write it, with PyTorch's fast paths on,
beside ``torch_maddpg.py`` (the reference ``bench train --reference torch`` runs) to check it.

The work is the same as ntnsim's update (docs/performance.md, "Training"): per agent, a critic
step on the TD target of the target networks and an actor step through the updated critic,
Adam (lr 1e-4 critics, 1e-5 actors), the gradients' global norm clipped to 10, soft target
updates with τ = 5·10⁻⁴; actors ``obs → 1024 → 512 → act`` (ReLU, tanh out), critics
``joint → 512 → 256 → 1``. Written independently of torch_maddpg.py, it differs in what
PyTorch lets a careful user choose, each a flag so that the difference can be taken apart:

- ``--foreach``: Adam and the soft update over all tensors at once (``foreach=True``,
  ``torch._foreach_mul_``/``_add_``) instead of one tensor at a time;
- ``--none-grads``: ``zero_grad(set_to_none=True)`` (the default from PyTorch 2.0 on);
- ``--frozen-critic``: the critic's parameters excluded from the actor step's backward pass
  (ntnsim's actor step asks the critic only for its action columns).

``--all`` turns on every one. Timing as torch_maddpg.py's: one untimed update, then ``runs``
runs of ``updates`` updates, the median milliseconds per update, at each thread count of
``--threads``, the fastest reported, with how far the updates moved the actors' weights (the sum
of every weight's absolute change; the same networks, data and draws as torch_maddpg.py's, so
the two agree to rounding: the same work).
Prints one JSON line.

    /usr/bin/python3 bench/reference/torch_ddpg.py --obs 64 --act 16 --batch 8 --updates 200 --runs 5 --all
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import time
from typing import List

import torch
from torch import nn


class Actor(nn.Module):
    def __init__(self, obs: int, act: int) -> None:
        super().__init__()
        self.net = nn.Sequential(nn.Linear(obs, 1024), nn.ReLU(), nn.Linear(1024, 512), nn.ReLU(), nn.Linear(512, act), nn.Tanh())

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return self.net(x)


class Critic(nn.Module):
    def __init__(self, joint: int) -> None:
        super().__init__()
        self.net = nn.Sequential(nn.Linear(joint, 512), nn.ReLU(), nn.Linear(512, 256), nn.ReLU(), nn.Linear(256, 1))

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return self.net(x)


class Agents:
    """Every agent's networks, targets and optimisers."""

    def __init__(self, obs: List[int], act: List[int], foreach: bool) -> None:
        joint = sum(obs) + sum(act)
        self.actors = [Actor(o, k) for o, k in zip(obs, act)]
        self.critics = [Critic(joint) for _ in obs]
        self.target_actors = [Actor(o, k) for o, k in zip(obs, act)]
        self.target_critics = [Critic(joint) for _ in obs]
        for target, net in zip(self.target_actors + self.target_critics, self.actors + self.critics):
            target.load_state_dict(net.state_dict())
            target.requires_grad_(False)
        self.actor_opts = [torch.optim.Adam(a.parameters(), lr=1e-5, foreach=foreach) for a in self.actors]
        self.critic_opts = [torch.optim.Adam(c.parameters(), lr=1e-4, foreach=foreach) for c in self.critics]
        self.sources = [p for n in self.actors + self.critics for p in n.parameters()]
        self.targets = [p for n in self.target_actors + self.target_critics for p in n.parameters()]


def soft_update(agents: Agents, tau: float, foreach: bool) -> None:
    with torch.no_grad():
        if foreach:
            torch._foreach_mul_(agents.targets, 1 - tau)
            torch._foreach_add_(agents.targets, agents.sources, alpha=tau)
        else:
            for t, s in zip(agents.targets, agents.sources):
                t.mul_(1 - tau).add_(s, alpha=tau)


def descend(loss: torch.Tensor, net: nn.Module, opt: torch.optim.Optimizer, flags: argparse.Namespace) -> None:
    """One Adam step of ``net`` down ``loss``, the gradients' global norm clipped to 10."""
    opt.zero_grad(set_to_none=flags.none_grads)
    loss.backward()
    nn.utils.clip_grad_norm_(net.parameters(), 10.0)
    opt.step()


def step(agents: Agents, batch: List[torch.Tensor], flags: argparse.Namespace) -> None:
    """One update of every agent on one mini-batch ``obs…, act…, reward``."""
    n = len(agents.actors)
    obs, act, reward = batch[:n], batch[n : 2 * n], batch[-1]
    with torch.no_grad():
        next_joint = torch.cat(obs + [t(o) for t, o in zip(agents.target_actors, obs)], 1)
    joint = torch.cat(obs + act, 1)
    for i in range(n):
        critic, actor = agents.critics[i], agents.actors[i]
        with torch.no_grad():
            target = reward + 0.99 * agents.target_critics[i](next_joint)
        descend(nn.functional.mse_loss(critic(joint), target), critic, agents.critic_opts[i], flags)
        if flags.frozen_critic:
            critic.requires_grad_(False)
        mine = [actor(obs[i]) if j == i else act[j] for j in range(n)]
        descend(-critic(torch.cat(obs + mine, 1)).mean(), actor, agents.actor_opts[i], flags)
        if flags.frozen_critic:
            critic.requires_grad_(True)
    soft_update(agents, 5e-4, flags.foreach)


def timed(flags: argparse.Namespace) -> dict:
    torch.manual_seed(1)
    obs = [int(x) for x in flags.obs.split(",")]
    act = [int(x) for x in flags.act.split(",")]
    agents = Agents(obs, act, flags.foreach)
    size = 4 * max(flags.batch, 64)
    buffer = [torch.rand(size, k) * 2 - 1 for k in obs + act] + [torch.rand(size, 1) * 2 - 1]

    def update() -> None:
        idx = torch.randint(0, size, (flags.batch,))
        step(agents, [b[idx] for b in buffer], flags)

    initial = [p.detach().clone() for a in agents.actors for p in a.parameters()]
    update()
    times = []
    for _ in range(flags.runs):
        start = time.perf_counter()
        for _ in range(flags.updates):
            update()
        times.append((time.perf_counter() - start) * 1e3 / flags.updates)
    now = [p.detach() for a in agents.actors for p in a.parameters()]
    moved = sum(float((p - q).abs().double().sum()) for p, q in zip(now, initial))
    return {"ms_per_update": statistics.median(times), "run_ms": times, "actor_weight_change": moved}


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--obs", required=True)
    p.add_argument("--act", required=True)
    p.add_argument("--batch", type=int, required=True)
    p.add_argument("--updates", type=int, required=True)
    p.add_argument("--runs", type=int, required=True)
    p.add_argument("--threads", default=f"1,{os.cpu_count() or 1}")
    p.add_argument("--foreach", action="store_true")
    p.add_argument("--none-grads", action="store_true")
    p.add_argument("--frozen-critic", action="store_true")
    p.add_argument("--all", action="store_true")
    flags = p.parse_args()
    if flags.all:
        flags.foreach = flags.none_grads = flags.frozen_critic = True
    results = {}
    for threads in sorted({int(x) for x in flags.threads.split(",")}):
        torch.set_num_threads(threads)
        results[threads] = timed(flags)
    best = min(results, key=lambda t: results[t]["ms_per_update"])
    chosen = {k: getattr(flags, k) for k in ("foreach", "none_grads", "frozen_critic")}
    print(json.dumps({**results[best], "torch": torch.__version__, "threads": best, "flags": chosen,
                      "ms_by_threads": {str(t): r["ms_per_update"] for t, r in results.items()}}))


if __name__ == "__main__":
    main()
