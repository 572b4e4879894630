"""Many worlds of one scenario stepped in one call, in Rust, on all cores with the GIL released."""

from __future__ import annotations

from typing import Any, Dict, List, Mapping, Optional, Tuple

import numpy as np
from gymnasium.spaces import Box

from . import _checks, _ntnsim
from ._sets import as_sets
from ._source import ScenarioLike, source
from .layout import Layout


class VectorEnv:
    """``n`` worlds of ``scenario`` (a file, a shipped name, RON text or a dict), every agent's
    view, stepped together with autoreset.

    World ``i``'s first episode plays ``world_seed(seed, i)`` (the seed a sweep gives its run
    ``i``; ``seed`` is the scenario's unless given), its ``k``-th later one
    ``world_seed(world_seed(seed, i), k)``: a world's trajectory depends neither on ``n`` nor on
    ``threads``.

    ``autoreset="same_step"`` (the default): a world whose episode ends is reset in the same call,
    its row of the observations is its next episode's first, ``terminated | truncated`` marks
    it, and ``infos["final_observation"]`` holds the ended episode's last observation
    (``infos["_final_observation"]`` the worlds that have one). ``"next_step"``: the ended
    world's row is its last observation, and the next call resets it (its actions ignored,
    reward 0), as Gymnasium 1.x's next-step autoreset does.

    ``reset(seed=None)`` → ``{agent: (n, obs) array}``; ``step({agent: (n, act) array})`` →
    ``(observations, rewards (n,), terminated (n,), truncated (n,), infos)``; ``infos`` holds
    what a single env's step info holds — ``aoi`` and ``mean_slot_aoi``, ``slot``,
    ``completions``, ``outages``, ``clamped``, ``clips`` (one array per constraint) — and ``seed`` (each
    world's episode seed, ``uint64``), each as ``(n,)`` arrays (0 for a world reset by the call,
    next-step autoreset).
    ``actions`` names the action interface, as :class:`ntnsim.ParallelEnv`'s (``infos["clamped"]``
    counts each world's values clamped into ``[-1, 1]``).
    It pickles by its scenario and each world's episode so far (its actions, kept in Rust),
    replayed on load.
    """

    def __init__(
        self,
        n: int,
        scenario: ScenarioLike = "paper",
        seed: Optional[int] = None,
        overrides: Optional[Mapping[str, Any]] = None,
        threads: Optional[int] = None,
        autoreset: str = "same_step",
        actions: str = "paper",
    ) -> None:
        n = _checks.whole("n", n, 1, 4096)
        seed = _checks.seed("seed", seed)
        threads = _checks.threads(threads)
        text, kind = source(scenario)
        actions = _checks.interface(actions)
        self._env = _ntnsim.VectorEnv(n, text, as_sets(overrides), seed, threads, kind, autoreset, actions)
        # The scenario as resolved (for pickling) and the agents' layouts, read from one world.
        one = _ntnsim.Env(text, as_sets(overrides), seed, False, kind, actions)
        self._scenario = one.scenario_ron()
        self._threads, self.autoreset = threads, autoreset
        self.num_envs = n
        self.possible_agents: List[str] = list(self._env.agents)
        self.agents = list(self.possible_agents)
        self._layouts = {a: Layout.of(raw) for a, raw in zip(self.possible_agents, one.layouts())}
        self._observation_spaces = {a: Box(*self._layouts[a].observation.bounds(), dtype=np.float32) for a in self.possible_agents}
        self._action_spaces = {
            a: Box(-1.0, 1.0, shape=(k,), dtype=np.float32) for a, k in zip(self.possible_agents, self._env.action_sizes)
        }
        self._started = False

    def observation_space(self, agent: str) -> Box:
        """One world's observation space of ``agent``."""
        return self._observation_spaces[agent]

    def action_space(self, agent: str) -> Box:
        """One world's action space of ``agent``."""
        return self._action_spaces[agent]

    def layout(self, agent: str) -> Layout:
        """What every index of ``agent``'s observation and action means."""
        return self._layouts[agent]

    def reset(self, seed: Optional[int] = None) -> Dict[str, np.ndarray]:
        seed = _checks.seed("seed", seed)
        observations = self._env.reset(seed)
        self._started = True
        return dict(zip(self.possible_agents, observations))

    def episode_seeds(self) -> np.ndarray:
        """The seed each world's current episode plays, ``(n,)`` ``uint64``."""
        return self._env.episode_seeds()

    def _checked(self, actions: Mapping[str, Any]) -> List[np.ndarray]:
        if not isinstance(actions, Mapping):
            raise ValueError(f"actions: expected a dict of agent → (n, act) array, got {type(actions).__name__}")
        unknown = [a for a in actions if a not in self._action_spaces]
        if unknown:
            raise ValueError(f"no agent {unknown[0]!r}: the agents are {', '.join(self.possible_agents)}")
        missing = [a for a in self.possible_agents if a not in actions]
        if missing:
            raise ValueError(f"agent {missing[0]}: no actions given")
        shapes = [(self.num_envs, k) for k in self._env.action_sizes]
        return [_checks.action(a, actions[a], shape) for a, shape in zip(self.possible_agents, shapes)]

    def step(
        self, actions: Mapping[str, Any]
    ) -> Tuple[Dict[str, np.ndarray], np.ndarray, np.ndarray, np.ndarray, Dict[str, Any]]:
        arrays = self._checked(actions)
        observations, rewards, terminated, truncated, info, finals = self._env.step(arrays)
        infos: Dict[str, Any] = {"aoi": info["mean_slot_aoi"], **info, "seed": self.episode_seeds()}
        if finals is not None:
            done = np.logical_or(terminated, truncated)
            infos["final_observation"] = dict(zip(self.possible_agents, finals))
            infos["_final_observation"] = done
        return dict(zip(self.possible_agents, observations)), rewards, terminated, truncated, infos

    def close(self) -> None:
        pass

    def __len__(self) -> int:
        return self.num_envs

    def __getstate__(self) -> Dict[str, Any]:
        return {
            "n": self.num_envs,
            "scenario": self._scenario,
            "seed": self._env.seed,
            "threads": self._threads,
            "autoreset": self.autoreset,
            "actions": self._env.actions,
            "started": self._started,
            "episodes": list(self._env.episodes),
            "pending": list(self._env.pending),
            # Each world's actions since its episode began, one (steps, act) array per agent.
            "history": [self._env.history(i) for i in range(self.num_envs)],
        }

    def __setstate__(self, state: Dict[str, Any]) -> None:
        VectorEnv.__init__(
            self, state["n"], state["scenario"], threads=state["threads"], autoreset=state["autoreset"], actions=state.get("actions", "paper")
        )
        if not state["started"]:
            return
        self._env.reset(state["seed"])
        self._started = True
        for i, (episode, pending, actions) in enumerate(zip(state["episodes"], state["pending"], state["history"])):
            self._env.restore(i, episode, [np.ascontiguousarray(a, dtype=np.float32) for a in actions], pending)
