"""Many worlds of one scenario stepped in one call, in Rust, on all cores with the GIL released."""

from __future__ import annotations

from typing import Any, Mapping

import numpy as np
from gymnasium.spaces import Box

from . import _checks, _ntnsim
from ._sets import as_sets


class VectorEnv:
    """``n`` worlds of the scenario file ``scenario``, stepped together with autoreset.

    World ``i``'s first episode plays ``world_seed(seed, i)`` (the seed a sweep gives its run
    ``i``; ``seed`` is the scenario's unless given), its ``k``-th later one
    ``world_seed(world_seed(seed, i), k)``: a world's trajectory depends neither on ``n`` nor on
    ``threads``. A world whose episode ends is reset in the same call: its row of the returned
    observations is its next episode's first, and ``terminated | truncated`` marks it.

    ``reset()`` → ``{agent: (n, obs) array}``; ``step({agent: (n, act) array})`` →
    ``(observations, rewards (n,), terminated (n,), truncated (n,), infos)`` with
    ``infos["mean_slot_aoi"]`` an ``(n,)`` array.
    """

    def __init__(
        self,
        n: int,
        scenario: str,
        seed: int | None = None,
        overrides: Mapping[str, Any] | None = None,
        threads: int | None = None,
    ) -> None:
        n = _checks.whole("n", n, 1, 4096)
        seed = _checks.seed("seed", seed)
        threads = _checks.threads(threads)
        self._env = _ntnsim.VectorEnv(n, str(scenario), as_sets(overrides), seed, threads)
        self.num_envs = n
        self.possible_agents: list[str] = list(self._env.agents)
        self.agents = list(self.possible_agents)
        self._observation_spaces = {
            a: Box(-np.inf, np.inf, shape=(k,), dtype=np.float32)
            for a, k in zip(self.possible_agents, self._env.observation_sizes)
        }
        self._action_spaces = {
            a: Box(-1.0, 1.0, shape=(k,), dtype=np.float32)
            for a, k in zip(self.possible_agents, self._env.action_sizes)
        }

    def observation_space(self, agent: str) -> Box:
        """One world's observation space of ``agent``."""
        return self._observation_spaces[agent]

    def action_space(self, agent: str) -> Box:
        """One world's action space of ``agent``."""
        return self._action_spaces[agent]

    def reset(self) -> dict[str, np.ndarray]:
        return dict(zip(self.possible_agents, self._env.reset()))

    def step(self, actions: Mapping[str, Any]):
        if not isinstance(actions, Mapping):
            raise ValueError(f"actions: expected a dict of agent → (n, act) array, got {type(actions).__name__}")
        unknown = [a for a in actions if a not in self._action_spaces]
        if unknown:
            raise ValueError(f"no agent {unknown[0]!r}: the agents are {', '.join(self.possible_agents)}")
        missing = [a for a in self.possible_agents if a not in actions]
        if missing:
            raise ValueError(f"agent {missing[0]}: no actions given")
        shapes = [(self.num_envs, k) for k in self._env.action_sizes]
        arrays = [_checks.action(a, actions[a], shape) for a, shape in zip(self.possible_agents, shapes)]
        observations, rewards, terminated, truncated, aoi = self._env.step(arrays)
        return (
            dict(zip(self.possible_agents, observations)),
            rewards,
            terminated,
            truncated,
            {"mean_slot_aoi": aoi},
        )

    def __len__(self) -> int:
        return self.num_envs
