"""Gymnasium's single-agent and vector APIs over ntnsim: the centralised view, one learner
acting for every agent (the UAVs and the HAP), its observation every agent's concatenated (the
``state`` of the PettingZoo env) and its action every agent's concatenated, in
``possible_agents`` order. The multi-agent view is the PettingZoo env (:func:`ntnsim.parallel_env`).

>>> env = gymnasium.make("ntnsim/Ntn-v0", scenario="train_small")
>>> envs = gymnasium.make_vec("ntnsim/Ntn-v0", num_envs=16, vectorization_mode="vector_entry_point")

:class:`NtnVectorEnv` is a ``gymnasium.vector.VectorEnv`` stepping its worlds in Rust on all
cores (``autoreset_mode`` next-step, Gymnasium's default, or same-step with ``final_obs``);
``SyncVectorEnv``/``AsyncVectorEnv`` over :class:`NtnEnv` work too.
"""

from __future__ import annotations

from typing import Any, Dict, List, Mapping, Optional, Tuple

import gymnasium
import numpy as np
from gymnasium.spaces import Box
from gymnasium.vector import AutoresetMode
from gymnasium.vector.utils import batch_space

from ._source import ScenarioLike
from .layout import Layout
from .env import ParallelEnv
from .vector import VectorEnv


def _joined(spaces: List[Box]) -> Box:
    return Box(np.concatenate([s.low for s in spaces]), np.concatenate([s.high for s in spaces]), dtype=np.float32)


def _stacked(observations: Mapping[str, np.ndarray], agents: List[str]) -> np.ndarray:
    """Every world's observations of every agent, joined per world: ``(n, Σ obs)``."""
    return np.concatenate([observations[a] for a in agents], axis=1)


def _split(action: np.ndarray, agents: List[str], sizes: List[int], axis: int) -> Dict[str, np.ndarray]:
    cuts = np.cumsum(sizes)[:-1]
    return dict(zip(agents, np.split(np.asarray(action, dtype=np.float32), cuts, axis=axis)))


class NtnEnv(gymnasium.Env):
    """One world, every agent's view at once (a ``gymnasium.Env``): ``scenario`` and the other
    arguments (``actions``, the action interface, among them) as :func:`ntnsim.parallel_env`'s.
    The reward is the paper's shared one."""

    metadata = {"render_modes": ["rgb_array"], "render_fps": 4}

    def __init__(
        self,
        scenario: ScenarioLike = "paper",
        seed: Optional[int] = None,
        overrides: Optional[Mapping[str, Any]] = None,
        render_mode: Optional[str] = None,
        actions: str = "paper",
    ) -> None:
        self._env = ParallelEnv(scenario, seed=seed, overrides=overrides, render_mode=render_mode, actions=actions)
        self.agents = list(self._env.possible_agents)
        self._sizes = [self._env.action_space(a).shape[0] for a in self.agents]
        self.observation_space = _joined([self._env.observation_space(a) for a in self.agents])
        self.action_space = _joined([self._env.action_space(a) for a in self.agents])
        self.render_mode = render_mode

    def _joined(self, observations: Mapping[str, np.ndarray]) -> np.ndarray:
        return np.concatenate([observations[a] for a in self.agents]).astype(np.float32)

    def reset(self, *, seed: Optional[int] = None, options: Optional[Dict[str, Any]] = None) -> Tuple[np.ndarray, Dict[str, Any]]:
        super().reset(seed=seed)
        observations, infos = self._env.reset(seed=seed, options=options)
        return self._joined(observations), dict(infos[self.agents[0]])

    def step(self, action: np.ndarray) -> Tuple[np.ndarray, float, bool, bool, Dict[str, Any]]:
        actions = _split(action, self.agents, self._sizes, axis=0)
        observations, rewards, terms, truncs, infos = self._env.step(actions)
        a = self.agents[0]
        return self._joined(observations), rewards[a], terms[a], truncs[a], infos[a]

    def render(self) -> Optional[np.ndarray]:
        return self._env.render()

    def layout(self, agent: str) -> Layout:
        """``agent``'s observation and action layout (its part of the joined vectors follows the
        agents before it, in ``agents`` order)."""
        return self._env.layout(agent)


def _autoreset_mode(mode: "AutoresetMode | str") -> AutoresetMode:
    """``mode`` as Gymnasium's enum: the enum itself, its value (``"SameStep"``), its name
    (``"SAME_STEP"``) or ``ntnsim.VectorEnv``'s spelling (``"same_step"``), in any case."""
    if isinstance(mode, AutoresetMode):
        return mode
    key = str(mode).replace("_", "").replace("-", "").lower()
    for m in AutoresetMode:
        if key in (m.name.replace("_", "").lower(), str(m.value).lower()):
            return m
    names = ", ".join(m.name for m in AutoresetMode)
    raise ValueError(f"autoreset_mode: one of {names} (or same_step, next_step), got {mode!r}")


class NtnVectorEnv(gymnasium.vector.VectorEnv):
    """``num_envs`` worlds, every agent's view at once, stepped in Rust on ``threads`` threads
    (all cores by default): a ``gymnasium.vector.VectorEnv``. World ``i`` plays the seeds a
    sweep's run ``i`` would (``ntnsim.world_seed``), whatever ``num_envs`` and ``threads``.

    ``autoreset_mode`` is Gymnasium 1.x's: ``NEXT_STEP`` (the default) returns an ended
    episode's last observation and resets that world at the next step (its action ignored,
    reward 0); ``SAME_STEP`` resets at once and puts the last observation in
    ``infos["final_obs"]`` (``infos["_final_obs"]`` marks the worlds that ended). ``infos``
    holds what ``sync`` and ``async`` vectors of :class:`NtnEnv` hold — ``aoi``,
    ``mean_slot_aoi``, ``slot``, ``completions``, ``outages``, ``clamped``, ``clips`` (a dict of one array per
    constraint, with its own masks) — and each world's episode ``seed`` (``uint64``), with
    Gymnasium's ``_key`` masks.
    """

    def __init__(
        self,
        num_envs: int,
        scenario: ScenarioLike = "paper",
        seed: Optional[int] = None,
        overrides: Optional[Mapping[str, Any]] = None,
        threads: Optional[int] = None,
        autoreset_mode: AutoresetMode | str = AutoresetMode.NEXT_STEP,
        actions: str = "paper",
    ) -> None:
        mode = _autoreset_mode(autoreset_mode)
        if mode not in (AutoresetMode.NEXT_STEP, AutoresetMode.SAME_STEP):
            raise ValueError(f"autoreset_mode: NEXT_STEP or SAME_STEP, got {mode}")
        autoreset = "next_step" if mode == AutoresetMode.NEXT_STEP else "same_step"
        self._vec = VectorEnv(num_envs, scenario, seed=seed, overrides=overrides, threads=threads, autoreset=autoreset, actions=actions)
        self.agents = list(self._vec.possible_agents)
        self._sizes = [self._vec.action_space(a).shape[0] for a in self.agents]
        self.num_envs = num_envs
        self.single_observation_space = _joined([self._vec.observation_space(a) for a in self.agents])
        self.single_action_space = _joined([self._vec.action_space(a) for a in self.agents])
        self.observation_space = batch_space(self.single_observation_space, num_envs)
        self.action_space = batch_space(self.single_action_space, num_envs)
        self.metadata = {"autoreset_mode": mode}
        self.render_mode = None
        self._observations: Optional[np.ndarray] = None

    def _infos(self, arrays: Mapping[str, Any]) -> Dict[str, Any]:
        # Gymnasium's layout of per-world infos: each key's array and its `_key` mask, a
        # dict-valued key (clips) nested the same way.
        infos: Dict[str, Any] = {}
        for key, value in arrays.items():
            infos[key] = self._infos(value) if isinstance(value, Mapping) else value
            infos[f"_{key}"] = np.ones(self.num_envs, dtype=bool)
        return infos

    def reset(self, *, seed: Optional[int] = None, options: Optional[Dict[str, Any]] = None) -> Tuple[np.ndarray, Dict[str, Any]]:
        if isinstance(seed, (list, tuple)):
            raise ValueError("seed: one master seed (world i plays world_seed(seed, i)), not one per world")
        self._observations = _stacked(self._vec.reset(seed=seed), self.agents)
        return self._observations, self._infos({"seed": self._vec.episode_seeds()})

    def step(self, actions: np.ndarray) -> Tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, Dict[str, Any]]:
        actions = np.asarray(actions, dtype=np.float32)
        if actions.shape != self.action_space.shape:
            raise ValueError(f"actions: expected shape {self.action_space.shape}, got {actions.shape}")
        observations, rewards, terminated, truncated, info = self._vec.step(_split(actions, self.agents, self._sizes, axis=1))
        infos = self._infos({k: v for k, v in info.items() if not k.startswith("_") and k != "final_observation"})
        if "final_observation" in info:
            infos["final_obs"] = _stacked(info["final_observation"], self.agents)
            infos["_final_obs"] = info["_final_observation"]
        self._observations = _stacked(observations, self.agents)
        return self._observations, rewards.astype(np.float64), terminated, truncated, infos

    def state(self) -> np.ndarray:
        """The current observations (every agent's, joined): for centralised critics."""
        if self._observations is None:
            raise ValueError("state called before reset")
        return self._observations

    def close_extras(self, **kwargs: Any) -> None:
        pass


gymnasium.register(id="ntnsim/Ntn-v0", entry_point="ntnsim.gym:NtnEnv", vector_entry_point="ntnsim.gym:NtnVectorEnv")
