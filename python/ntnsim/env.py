"""The PettingZoo ``ParallelEnv`` of a scenario, on the Rust environment."""

from __future__ import annotations

import logging
import os
import tempfile
from typing import Any, Callable, Dict, List, Mapping, Optional, Tuple

import gymnasium
import numpy as np
from gymnasium.spaces import Box
from pettingzoo import ParallelEnv as _PettingZooParallelEnv

from . import _checks, _ntnsim
from ._sets import as_sets
from ._source import ScenarioLike, source
from .layout import Layout

#: One played step, as a pickled env replays it: the actions given to the world, and the
#: built-in policies asked for actions before it (their state moves when they are asked).
_Step = Tuple[List[np.ndarray], List[str]]


# Slots of trail a state frame (`render_mode="rgb_array"`) draws.
RENDER_RECENT_SLOTS = 8


class ParallelEnv(_PettingZooParallelEnv):
    """The agents ``uav_0``, ``uav_1``, …, ``hap`` of one scenario, stepped together.

    ``scenario`` is a file, a shipped scenario's name (``"paper"``: :func:`ntnsim.scenarios`
    lists them), RON text, or a dict of the scenario's structure (as the RON file's). Observations
    are ``float32`` vectors whose every segment has bounds (``observation_space(agent)``;
    ``layout(agent)`` names them); actions are ``float32`` vectors in ``[-1, 1]``, decoded and
    projected onto the paper's constraints by the simulator, which counts every projection
    (``infos[agent]["clips"]``). The reward is the paper's, shared: ``-(1/M) Σ_m A_m(t)``.

    Seeds: ``reset(seed=s)`` plays seed ``s``; a later ``reset()`` without one plays
    ``episode_seed(s, k)`` for its ``k``-th episode since. The first ``reset()`` of a fresh env
    plays the scenario's own seed, so ``parallel_env(f).reset()`` stepped with greedy's actions
    is ``ntnsim run f`` (the same fingerprint).

    ``policy`` (a built-in name such as ``"greedy"`` or ``"max_age"``, a shipped policy such as
    ``"paper-shared"``, or a checkpoint folder) supplies the action of every agent that ``step``
    is not given one for. ``max_cycles`` truncates every episode after that many steps.

    ``actions`` chooses what an action means (:func:`ntnsim.action_interfaces`): ``"paper"``
    (the default) the paper's raw action; ``"ranked"`` one score per user (the shared plan
    serves the highest first; zeros play greedy); ``"optimiser_priority"`` one worth offset per
    user over the resource optimiser (zeros play the optimiser); ``"optimiser"`` the paper's
    layout as corrections of the optimiser's action. Values outside ``[-1, 1]`` are clamped
    there and counted (``infos[agent]["clamped"]``). ``policy`` needs ``"paper"``.

    An env pickles (and deep-copies) by its resolved scenario and the steps of its episode so
    far, replayed on load: the copy continues exactly as the original would.
    """

    metadata: Dict[str, Any] = {"render_modes": ["rgb_array", "human"], "name": "ntnsim_v0", "is_parallelizable": True}

    def __init__(
        self,
        scenario: ScenarioLike = "paper",
        seed: Optional[int] = None,
        overrides: Optional[Mapping[str, Any]] = None,
        policy: Optional[str] = None,
        render_mode: Optional[str] = None,
        render_path: Optional[str] = None,
        max_cycles: Optional[int] = None,
        actions: str = "paper",
    ) -> None:
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode: expected one of {self.metadata['render_modes']} or None, got {render_mode!r}")
        seed = _checks.seed("seed", seed)
        self.max_cycles = None if max_cycles is None else _checks.whole("max_cycles", max_cycles, 1, 2**31)
        text, kind = source(scenario)
        self._env = _ntnsim.Env(text, as_sets(overrides), seed, render_mode is not None, kind, _checks.interface(actions))
        self._policy = policy
        if policy is not None and actions != "paper":
            raise ValueError(f"policy: a policy fills in the paper's actions, and this env takes {actions!r} ones; use actions='paper'")
        if policy is not None:
            # Checked now, so that a bad name fails here and not at the first step.
            self._env.check_policy(policy)
        self.possible_agents: List[str] = list(self._env.agents)
        self.agents: List[str] = []
        self._layouts = {a: Layout.of(raw) for a, raw in zip(self.possible_agents, self._env.layouts())}
        self._observation_spaces = {a: Box(*self._layouts[a].observation.bounds(), dtype=np.float32) for a in self.possible_agents}
        self._action_spaces = {
            a: Box(-1.0, 1.0, shape=(n,), dtype=np.float32) for a, n in zip(self.possible_agents, self._env.action_sizes)
        }
        lows, highs = zip(*(self._layouts[a].observation.bounds() for a in self.possible_agents))
        self.state_space = Box(np.concatenate(lows), np.concatenate(highs), dtype=np.float32)
        self.render_mode = render_mode
        self.render_path = render_path
        self._base_seed = self._env.seed
        self._episodes_since_seed = -1
        self._history: List[_Step] = []
        self._asked: List[str] = []

    # -- spaces -------------------------------------------------------------------------------

    def _known(self, agent: str) -> str:
        if agent not in self._observation_spaces:
            raise ValueError(f"no agent {agent!r}: the agents are {', '.join(self.possible_agents)}")
        return agent

    def observation_space(self, agent: str) -> Box:
        return self._observation_spaces[self._known(agent)]

    def action_space(self, agent: str) -> Box:
        return self._action_spaces[self._known(agent)]

    def layout(self, agent: str) -> Layout:
        """What every index of ``agent``'s observation and action means, with its bounds."""
        return self._layouts[self._known(agent)]

    # -- the episode --------------------------------------------------------------------------

    def reset(
        self, seed: Optional[int] = None, options: Optional[Dict[str, Any]] = None
    ) -> Tuple[Dict[str, np.ndarray], Dict[str, Dict[str, Any]]]:
        # Checked before anything changes: a refused reset leaves the seeds as they were.
        seed = _checks.seed("seed", seed)
        base, k = (seed, 0) if seed is not None else (self._base_seed, self._episodes_since_seed + 1)
        episode_seed = _ntnsim.episode_seed(base, k)
        observations = self._env.reset(episode_seed)
        self._base_seed, self._episodes_since_seed = base, k
        self._history, self._asked = [], []
        self.agents = list(self.possible_agents)
        # A seed is a u64: carried as NumPy's, which Gymnasium's and SuperSuit's info arrays take.
        infos = {a: {"seed": np.uint64(episode_seed)} for a in self.agents}
        return dict(zip(self.agents, observations)), infos

    def _policy_actions(self, name: str) -> List[np.ndarray]:
        """What built-in policy ``name`` would do now (recorded: a pickled copy asks it too)."""
        out = self._env.policy_actions(name)
        self._asked.append(name)
        return out

    def _actions(self, actions: Mapping[str, Any]) -> List[np.ndarray]:
        if not isinstance(actions, Mapping):
            raise ValueError(f"actions: expected a dict of agent → action, got {type(actions).__name__}")
        for agent in actions:
            if agent not in self._action_spaces:
                raise ValueError(f"no agent {agent!r}: the agents are {', '.join(self.possible_agents)}")
        missing = [a for a in self.possible_agents if a not in actions]
        filled: Dict[str, np.ndarray] = {}
        if missing and self._policy:
            filled = dict(zip(self.possible_agents, self._policy_actions(self._policy)))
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

    def step(self, actions: Mapping[str, Any]) -> Tuple[
        Dict[str, np.ndarray], Dict[str, float], Dict[str, bool], Dict[str, bool], Dict[str, Dict[str, Any]]
    ]:
        if not self.agents:
            raise ValueError("step called with no live agents: call reset")
        played = self._actions(actions)
        observations, rewards, terminated, truncated, info = self._env.step(played)
        self._history.append(([a.copy() for a in played], self._asked))
        self._asked = []
        if self.max_cycles is not None and len(self._history) >= self.max_cycles:
            truncated = True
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
        if self._episodes_since_seed < 0:
            raise ValueError("state called before reset")
        return self._env.state()

    def fingerprint(self) -> Optional[str]:
        """The fingerprint of the events so far: at the episode's end, the summary's."""
        return self._env.fingerprint()

    def scenario_ron(self) -> str:
        """The scenario, every default filled in (RON): ``parallel_env(env.scenario_ron())`` is
        this env's scenario, overrides and seed included."""
        return self._env.scenario_ron()

    def render(self) -> Optional[np.ndarray]:
        if self.render_mode is None:
            gymnasium.logger.warn("render() called with no render_mode: pass render_mode='rgb_array' or 'human'")
            return None
        if self.render_mode == "rgb_array":
            # The current state, a frame per step (what RecordVideo records): where every user
            # and UAV is, with the last few slots' tails to show where each is heading.
            return self._env.render_rgb(RENDER_RECENT_SLOTS)
        if self.render_path is None:
            # Never into the working folder unasked: a folder of its own, said once.
            self.render_path = os.path.join(tempfile.mkdtemp(prefix="ntnsim-render-"), "trajectories")
            logging.getLogger("ntnsim").info("render: drawing to %s.png and .svg", self.render_path)
        self._env.render_png(self.render_path)
        return None

    def close(self) -> None:
        pass

    # -- pickling -----------------------------------------------------------------------------

    def __getstate__(self) -> Dict[str, Any]:
        return {
            "scenario": self._env.scenario_ron(),
            "policy": self._policy,
            "actions": self._env.actions,
            "render_mode": self.render_mode,
            "render_path": self.render_path,
            "max_cycles": self.max_cycles,
            "base_seed": self._base_seed,
            "episodes_since_seed": self._episodes_since_seed,
            "history": self._history,
            "asked": self._asked,
            "agents": list(self.agents),
        }

    def __setstate__(self, state: Dict[str, Any]) -> None:
        ParallelEnv.__init__(
            self,
            state["scenario"],
            policy=state["policy"],
            actions=state.get("actions", "paper"),
            render_mode=state["render_mode"],
            render_path=state["render_path"],
            max_cycles=state["max_cycles"],
        )
        self._base_seed, self._episodes_since_seed = state["base_seed"], state["episodes_since_seed"]
        if self._episodes_since_seed < 0:
            return
        self._env.reset(_ntnsim.episode_seed(self._base_seed, self._episodes_since_seed))
        for played, asked in state["history"]:
            for name in asked:
                self._env.policy_actions(name)
            self._env.step(played)
        for name in state["asked"]:
            self._env.policy_actions(name)
        self._history, self._asked = list(state["history"]), list(state["asked"])
        self.agents = list(state["agents"])


def parallel_env(
    scenario: ScenarioLike = "paper",
    seed: Optional[int] = None,
    overrides: Optional[Mapping[str, Any]] = None,
    policy: Optional[str] = None,
    render_mode: Optional[str] = None,
    max_cycles: Optional[int] = None,
    render_path: Optional[str] = None,
    actions: str = "paper",
) -> ParallelEnv:
    """The PettingZoo ``ParallelEnv`` of ``scenario`` (a file, a shipped scenario's name, RON
    text or a dict; the paper's by default); ``overrides`` takes the paths of ``--set``
    (``{"world.users.count": 20}``), ``seed`` replaces the scenario's master seed, ``policy``
    drives the agents ``step`` gets no action for, ``max_cycles`` truncates episodes,
    ``actions`` names the action interface (:class:`ParallelEnv`)."""
    return ParallelEnv(
        scenario,
        seed=seed,
        overrides=overrides,
        policy=policy,
        render_mode=render_mode,
        render_path=render_path,
        max_cycles=max_cycles,
        actions=actions,
    )


def env(
    scenario: ScenarioLike = "paper",
    seed: Optional[int] = None,
    overrides: Optional[Mapping[str, Any]] = None,
    policy: Optional[str] = None,
    render_mode: Optional[str] = None,
    max_cycles: Optional[int] = None,
    render_path: Optional[str] = None,
    actions: str = "paper",
) -> Any:
    """The same environment in PettingZoo's AEC form (agents act in turn): ``parallel_env``'s
    arguments, in its order, through ``pettingzoo.utils.parallel_to_aec``."""
    from pettingzoo.utils.conversions import parallel_to_aec

    return parallel_to_aec(
        parallel_env(
            scenario,
            seed=seed,
            overrides=overrides,
            policy=policy,
            render_mode=render_mode,
            max_cycles=max_cycles,
            render_path=render_path,
            actions=actions,
        )
    )


def policy(name: str, env: ParallelEnv) -> Callable[[Optional[Mapping[str, np.ndarray]]], Dict[str, np.ndarray]]:
    """The built-in policy ``name`` (``"greedy"``, ``"max_age"``, ``"random"``,
    ``"full_power+NAME"``, a shipped policy or a checkpoint folder) as a callable
    ``observations → actions`` for ``env``. The built-in schedulers read the world ``env`` holds
    (ages, queues, channels), not only the observations it returns, so the callable is bound to
    that env."""

    def act(observations: Optional[Mapping[str, np.ndarray]] = None) -> Dict[str, np.ndarray]:
        return dict(zip(env.possible_agents, env._policy_actions(name)))

    return act
