"""Independent learners in PyTorch on ntnsim's VectorEnv: one Gaussian policy per agent
(uav_0, uav_1, hap), trained by REINFORCE with a per-slot baseline on the shared reward. A sketch
of how an RL loop drives ntnsim from Python, not a tuned agent; needs `pip install torch`.

    python python/examples/train_torch.py --scenario scenarios/train_small.ron --iterations 50

Prints the mean slot AoI of each iteration's batch of episodes; for scale, on
train_small.ron's evaluation seeds random actions score 6.76 and greedy 4.50. How long it takes
and what it reaches has not been measured: the machines this was written on reach PyPI but
not PyTorch's CPU wheel index, and PyPI's torch brings gigabytes of CUDA libraries.
"""

import argparse

import numpy as np
import torch

import ntnsim


def main() -> None:
    p = argparse.ArgumentParser()
    p.add_argument("--scenario", default="scenarios/train_small.ron")
    p.add_argument("--worlds", type=int, default=16)
    p.add_argument("--iterations", type=int, default=50)
    p.add_argument("--lr", type=float, default=3e-3)
    a = p.parse_args()
    torch.manual_seed(0)
    venv = ntnsim.VectorEnv(a.worlds, a.scenario, seed=0)
    agents = venv.possible_agents
    nets = {
        ag: torch.nn.Sequential(
            torch.nn.Linear(venv.observation_space(ag).shape[0], 128),
            torch.nn.Tanh(),
            torch.nn.Linear(128, venv.action_space(ag).shape[0]),
        )
        for ag in agents
    }
    log_std = {ag: torch.nn.Parameter(torch.full(venv.action_space(ag).shape, -0.5)) for ag in agents}
    params = [q for n in nets.values() for q in n.parameters()] + list(log_std.values())
    opt = torch.optim.Adam(params, lr=a.lr)
    obs = venv.reset()
    for it in range(a.iterations):
        log_probs, rewards, aoi = [], [], []
        done = np.zeros(a.worlds, dtype=bool)
        while not done.all():
            acts, lp = {}, 0.0
            for ag in agents:
                mean = nets[ag](torch.from_numpy(obs[ag]))
                dist = torch.distributions.Normal(mean, log_std[ag].exp())
                sample = dist.sample()
                lp = lp + dist.log_prob(sample).sum(-1)
                acts[ag] = sample.clamp(-1, 1).numpy()
            obs, r, term, trunc, info = venv.step(acts)
            live = torch.from_numpy(~done)
            log_probs.append(lp * live)
            rewards.append(torch.from_numpy(r) * live)
            aoi.append(info["mean_slot_aoi"][~done].mean())
            done |= term | trunc
        returns = torch.stack(rewards).flip(0).cumsum(0).flip(0)
        advantage = returns - returns.mean(dim=1, keepdim=True)
        loss = -(torch.stack(log_probs) * advantage / (advantage.std() + 1e-8)).mean()
        opt.zero_grad()
        loss.backward()
        opt.step()
        print(f"iteration {it + 1:3d}: mean slot AoI {np.mean(aoi):.3f}")


if __name__ == "__main__":
    main()
