"""The PettingZoo ``ParallelEnv`` of a scenario, on the Rust environment."""

from __future__ import annotations

from typing import Any, Callable, Mapping

import gymnasium
import numpy as np
from gymnasium.spaces import Box
from pettingzoo import ParallelEnv as _PettingZooParallelEnv

from . import _checks, _ntnsim
from ._sets import as_sets


class ParallelEnv(_PettingZooParallelEnv):
    """The agents ``uav_0``, ``uav_1``, …, ``hap`` of one scenario, stepped together.

    Observations are ``float32`` vectors (``observation_space(agent)``, unbounded); actions are
    ``float32`` vectors in ``[-1, 1]`` (``action_space(agent)``), decoded and projected onto the
    paper's constraints by the simulator, which counts every projection (``infos[agent]["clips"]``).
    The reward is the paper's, shared: ``-(1/M) Σ_m A_m(t)``.

    Seeds: ``reset(seed=s)`` plays seed ``s``; a later ``reset()`` without one plays
    ``episode_seed(s, k)`` (``derive_seed(s, k)``) for its ``k``-th episode since. The first ``reset()`` of a fresh env
    plays the scenario's own seed, so ``parallel_env(f).reset()`` stepped with greedy's actions
    is ``ntnsim run f`` (the same fingerprint).

    ``policy`` (a built-in name such as ``"greedy"`` or ``"max_age"``, or a checkpoint folder)
    supplies the action of every agent that ``step`` is not given one for.
    """

    metadata = {"render_modes": ["rgb_array", "human"], "name": "ntnsim_v0", "is_parallelizable": True}

    def __init__(
        self,
        scenario: str,
        seed: int | None = None,
        overrides: Mapping[str, Any] | None = None,
        policy: str | None = None,
        render_mode: str | None = None,
        render_path: str = "ntnsim_render",
    ) -> None:
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode: expected one of {self.metadata['render_modes']} or None, got {render_mode!r}")
        self._thread = _checks.OwnerThread()
        seed = _checks.seed("seed", seed)
        self._env = _ntnsim.Env(str(scenario), as_sets(overrides), seed, render_mode is not None)
        self._policy = policy
        if policy is not None:
            # Checked now, so that a bad name fails here and not at the first step.
            self._env.check_policy(policy)
        self.possible_agents: list[str] = list(self._env.agents)
        self.agents: list[str] = []
        self._observation_spaces = {
            a: Box(-np.inf, np.inf, shape=(n,), dtype=np.float32)
            for a, n in zip(self.possible_agents, self._env.observation_sizes)
        }
        self._action_spaces = {
            a: Box(-1.0, 1.0, shape=(n,), dtype=np.float32)
            for a, n in zip(self.possible_agents, self._env.action_sizes)
        }
        self.state_space = Box(-np.inf, np.inf, shape=(sum(self._env.observation_sizes),), dtype=np.float32)
        self.render_mode = render_mode
        self.render_path = render_path
        self._base_seed = self._env.seed
        self._episodes_since_seed = -1

    # -- spaces -------------------------------------------------------------------------------

    def _known(self, agent: str) -> str:
        if agent not in self._observation_spaces:
            raise ValueError(f"no agent {agent!r}: the agents are {', '.join(self.possible_agents)}")
        return agent

    def observation_space(self, agent: str) -> Box:
        return self._observation_spaces[self._known(agent)]

    def action_space(self, agent: str) -> Box:
        return self._action_spaces[self._known(agent)]

    # -- the episode --------------------------------------------------------------------------

    def reset(self, seed: int | None = None, options: dict | None = None):
        self._thread.check("reset")
        # Checked before anything changes: a refused reset leaves the seeds as they were.
        seed = _checks.seed("seed", seed)
        base, k = (seed, 0) if seed is not None else (self._base_seed, self._episodes_since_seed + 1)
        episode_seed = _ntnsim.episode_seed(base, k)
        observations = self._env.reset(episode_seed)
        self._base_seed, self._episodes_since_seed = base, k
        self.agents = list(self.possible_agents)
        infos = {a: {"seed": episode_seed} for a in self.agents}
        return dict(zip(self.agents, observations)), infos

    def _actions(self, actions: Mapping[str, Any]) -> list[np.ndarray]:
        if not isinstance(actions, Mapping):
            raise ValueError(f"actions: expected a dict of agent → action, got {type(actions).__name__}")
        for agent in actions:
            if agent not in self._action_spaces:
                raise ValueError(f"no agent {agent!r}: the agents are {', '.join(self.possible_agents)}")
        missing = [a for a in self.possible_agents if a not in actions]
        filled = dict(zip(self.possible_agents, self._env.policy_actions(self._policy))) if missing and self._policy else {}
        out = []
        for agent, n in zip(self.possible_agents, self._env.action_sizes):
            if agent in actions:
                a = _checks.action(agent, actions[agent], (n,))
            elif agent in filled:
                a = filled[agent]
            else:
                raise ValueError(f"agent {agent}: no action given (and no policy= to supply it)")
            out.append(a)
        return out

    def step(self, actions: Mapping[str, Any]):
        self._thread.check("step")
        if not self.agents:
            raise ValueError("step called with no live agents: call reset")
        observations, rewards, terminated, truncated, info = self._env.step(self._actions(actions))
        agents = self.agents
        info["aoi"] = info["mean_slot_aoi"]
        obs = dict(zip(agents, observations))
        rew = {a: float(r) for a, r in zip(agents, rewards)}
        terms = dict.fromkeys(agents, bool(terminated))
        truncs = dict.fromkeys(agents, bool(truncated))
        infos = {a: dict(info) for a in agents}
        if terminated or truncated:
            self.agents = []
        return obs, rew, terms, truncs, infos

    def state(self) -> np.ndarray:
        """Every agent's observation, concatenated (``state_space``): for centralised critics."""
        self._thread.check("state")
        if self._episodes_since_seed < 0:
            raise ValueError("state called before reset")
        return self._env.state()

    def fingerprint(self) -> str | None:
        """The fingerprint of the events so far: at the episode's end, the summary's."""
        return self._env.fingerprint()

    def render(self):
        if self.render_mode is None:
            gymnasium.logger.warn("render() called with no render_mode: pass render_mode='rgb_array' or 'human'")
            return None
        if self.render_mode == "rgb_array":
            return self._env.render_rgb()
        self._env.render_png(self.render_path)
        return None

    def close(self) -> None:
        pass


def parallel_env(
    scenario: str,
    seed: int | None = None,
    overrides: Mapping[str, Any] | None = None,
    policy: str | None = None,
    render_mode: str | None = None,
) -> ParallelEnv:
    """The PettingZoo ``ParallelEnv`` of the scenario file ``scenario``; ``overrides`` takes the
    paths of ``--set`` (``{"world.users.count": 20}``), ``seed`` replaces the scenario's master
    seed, ``policy`` drives the agents ``step`` gets no action for."""
    return ParallelEnv(scenario, seed=seed, overrides=overrides, policy=policy, render_mode=render_mode)


def policy(name: str, env: ParallelEnv) -> Callable[[Mapping[str, np.ndarray]], dict[str, np.ndarray]]:
    """The built-in policy ``name`` (``"greedy"``, ``"max_age"``, ``"random"``,
    ``"full_power+NAME"``, or a checkpoint folder) as a callable ``observations → actions`` for
    ``env``. The built-in schedulers read the world ``env`` holds (ages, queues, channels), not
    only the observations it returns, so the callable is bound to that env."""

    def act(observations: Mapping[str, np.ndarray] | None = None) -> dict[str, np.ndarray]:
        return dict(zip(env.possible_agents, env._env.policy_actions(name)))

    return act
