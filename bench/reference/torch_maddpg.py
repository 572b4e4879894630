"""The reference of ``ntnsim bench train --reference torch``: the same MADDPG update in PyTorch.

The same networks (actor ``obs → 1024 → 512 → act`` with ReLU and a tanh output, critic
``joint → 512 → 256 → 1``, one pair and its targets per agent), the same update (critic on
the TD target of the target networks, then the actor through the updated critic, Adam with the
gradient's global norm clipped to 10, soft target updates with τ = 5·10⁻⁴), the same batch and
the same buffer of random transitions, timed the same way: one untimed update, then ``runs``
runs of ``updates`` updates, the median milliseconds per update; and how far the updates moved
the actors' weights (the sum of every weight's absolute change: what they computed). Prints
one JSON line.

It runs under a Python that has ``torch`` (Debian's ``python3-torch``: ``apt-get install
python3-torch libopenblas0-pthread``, then ``/usr/bin/python3`` or a venv made with
``--system-site-packages``). Debian's build links the system BLAS (without OpenBLAS, the
reference BLAS: several times slower) and starts with one OpenMP thread. The script times
every thread count of ``--threads`` (one, and one per core, by default: at these shapes
two threads were 2.3–4.7× slower than one here) and reports the fastest, PyTorch at
its best on the machine, with each count's figure beside it.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import time

import torch
from torch import nn


def mlp(sizes: list[int], tanh: bool) -> nn.Sequential:
    layers: list[nn.Module] = []
    for i, (a, b) in enumerate(zip(sizes, sizes[1:])):
        layers.append(nn.Linear(a, b))
        if i < len(sizes) - 2:
            layers.append(nn.ReLU())
    if tanh:
        layers.append(nn.Tanh())
    return nn.Sequential(*layers)


def main() -> None:
    p = argparse.ArgumentParser()
    p.add_argument("--obs", required=True, help="every agent's observation size, comma-separated")
    p.add_argument("--act", required=True, help="every agent's action size, comma-separated")
    p.add_argument("--batch", type=int, required=True)
    p.add_argument("--updates", type=int, required=True)
    p.add_argument("--runs", type=int, required=True)
    p.add_argument("--threads", default=f"1,{os.cpu_count() or 1}", help="comma-separated")
    a = p.parse_args()
    counts = sorted({int(x) for x in a.threads.split(",")})
    results = {}
    for threads in counts:
        torch.set_num_threads(threads)
        results[threads] = timed(a)
    best = min(results, key=lambda t: results[t]["ms_per_update"])
    print(json.dumps({
        **results[best],
        "torch": torch.__version__,
        "threads": best,
        "ms_by_threads": {str(t): r["ms_per_update"] for t, r in results.items()},
    }))


def timed(a: argparse.Namespace) -> dict:
    """One untimed update, then `a.runs` timed runs of `a.updates` on fresh networks."""
    torch.manual_seed(1)
    obs = [int(x) for x in a.obs.split(",")]
    act = [int(x) for x in a.act.split(",")]
    if len(obs) != len(act):
        raise SystemExit("--obs and --act must name the same number of agents")
    n, batch = len(obs), a.batch
    joint = sum(obs) + sum(act)
    actors = [mlp([o, 1024, 512, k], True) for o, k in zip(obs, act)]
    critics = [mlp([joint, 512, 256, 1], False) for _ in range(n)]
    target_actors = [mlp([o, 1024, 512, k], True) for o, k in zip(obs, act)]
    target_critics = [mlp([joint, 512, 256, 1], False) for _ in range(n)]
    for t, s in zip(target_actors + target_critics, actors + critics):
        t.load_state_dict(s.state_dict())
        t.requires_grad_(False)
    actor_opts = [torch.optim.Adam(m.parameters(), lr=1e-5) for m in actors]
    critic_opts = [torch.optim.Adam(m.parameters(), lr=1e-4) for m in critics]
    size = 4 * max(batch, 64)
    buf_obs = [torch.rand(size, o) * 2 - 1 for o in obs]
    buf_act = [torch.rand(size, k) * 2 - 1 for k in act]
    buf_rew = torch.rand(size, 1) * 2 - 1
    gamma, tau = 0.99, 5e-4

    def update() -> None:
        idx = torch.randint(0, size, (batch,))
        o = [b[idx] for b in buf_obs]
        ac = [b[idx] for b in buf_act]
        r = buf_rew[idx]
        with torch.no_grad():
            next_acts = [t(x) for t, x in zip(target_actors, o)]
            next_joint = torch.cat(o + next_acts, 1)
        joint_x = torch.cat(o + ac, 1)
        for i in range(n):
            mine = actors[i](o[i])
            with torch.no_grad():
                y = r + gamma * target_critics[i](next_joint)
            loss = (critics[i](joint_x) - y).pow(2).mean()
            critic_opts[i].zero_grad()
            loss.backward()
            nn.utils.clip_grad_norm_(critics[i].parameters(), 10.0)
            critic_opts[i].step()
            x = torch.cat(o + [mine if j == i else ac[j] for j in range(n)], 1)
            actor_loss = -critics[i](x).mean()
            actor_opts[i].zero_grad()
            actor_loss.backward()
            nn.utils.clip_grad_norm_(actors[i].parameters(), 10.0)
            actor_opts[i].step()
        with torch.no_grad():
            for t, s in zip(target_actors + target_critics, actors + critics):
                for tp, sp in zip(t.parameters(), s.parameters()):
                    tp.lerp_(sp, tau)

    initial = [p.detach().clone() for m in actors for p in m.parameters()]
    update()
    times = []
    for _ in range(a.runs):
        start = time.perf_counter()
        for _ in range(a.updates):
            update()
        times.append((time.perf_counter() - start) * 1e3 / a.updates)
    # What the updates computed, so that another reference can be checked to do the same work.
    now = [p.detach() for m in actors for p in m.parameters()]
    moved = sum(float((p - q).abs().double().sum()) for p, q in zip(now, initial))
    return {"ms_per_update": statistics.median(times), "run_ms": times, "actor_weight_change": moved}


if __name__ == "__main__":
    main()
