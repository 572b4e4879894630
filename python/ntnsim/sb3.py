"""Stable-Baselines3 on the Rust vector: :class:`SB3VecEnv` presents :class:`ntnsim.VectorEnv`
as an SB3 ``VecEnv``, one learner acting for every agent (the centralised view of
:mod:`ntnsim.gym`: observations and actions joined in ``possible_agents`` order).

>>> from stable_baselines3 import PPO
>>> from ntnsim.sb3 import SB3VecEnv
>>> venv = SB3VecEnv(8, "train_small", seed=0, actions="optimiser_priority")
>>> model = PPO("MlpPolicy", venv, seed=0).learn(20_000)

The worlds step in Rust on all cores, reset in the same call when they end, as SB3 expects:
the returned row is the next episode's first observation and ``infos[i]["terminal_observation"]``
the ended one's last, ``infos[i]["TimeLimit.truncated"]`` true where the horizon (not the last
task) ended it. SB3 is not a dependency of ntnsim: this module imports it, so install it first
(``docs/python.md``, "Stable-Baselines3", gives the combination CI tests: Debian's
``python3-torch`` in a venv with system site packages, ``stable-baselines3==2.4.1`` without its
pins).
"""

from __future__ import annotations

from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple, Type

import gymnasium
import numpy as np
from stable_baselines3.common.vec_env import VecEnv

from ._source import ScenarioLike
from .gym import _joined, _split, _stacked
from .vector import VectorEnv


class SB3VecEnv(VecEnv):
    """``num_envs`` worlds of ``scenario`` as an SB3 ``VecEnv``; ``seed``, ``overrides``,
    ``threads`` and ``actions`` (the action interface) as :class:`ntnsim.VectorEnv`'s. World
    ``i`` plays the seeds a sweep's run ``i`` would; ``seed(s)`` sets the master seed of the
    next ``reset``. Infos carry a single env's keys (``aoi``, ``slot``, ``completions``,
    ``outages``, ``clamped``, ``clips``) and each world's episode ``seed``."""

    def __init__(
        self,
        num_envs: int,
        scenario: ScenarioLike = "paper",
        seed: Optional[int] = None,
        overrides: Optional[Mapping[str, Any]] = None,
        threads: Optional[int] = None,
        actions: str = "paper",
    ) -> None:
        self.vector = VectorEnv(num_envs, scenario, seed=seed, overrides=overrides, threads=threads, actions=actions)
        self.agents: List[str] = list(self.vector.possible_agents)
        self._sizes = [self.vector.action_space(a).shape[0] for a in self.agents]
        observation_space = _joined([self.vector.observation_space(a) for a in self.agents])
        action_space = _joined([self.vector.action_space(a) for a in self.agents])
        # Read by SB3's VecEnv through get_attr: the worlds draw no frames.
        self.render_mode: Optional[str] = None
        super().__init__(num_envs, observation_space, action_space)
        self._next_seed: Optional[int] = None
        self._actions: Optional[np.ndarray] = None

    def reset(self) -> np.ndarray:
        seed, self._next_seed = self._next_seed, None
        observations = _stacked(self.vector.reset(seed=seed), self.agents)
        self.reset_infos = [{"seed": int(s)} for s in self.vector.episode_seeds()]
        return observations

    def seed(self, seed: Optional[int] = None) -> Sequence[None]:
        """The master seed of the next ``reset`` (world ``i`` plays ``world_seed(seed, i)``)."""
        self._next_seed = seed
        return [None] * self.num_envs

    def step_async(self, actions: np.ndarray) -> None:
        actions = np.asarray(actions, dtype=np.float32)
        expected = (self.num_envs,) + tuple(self.action_space.shape or ())
        if actions.shape != expected:
            raise ValueError(f"actions: expected shape {expected}, got {actions.shape}")
        self._actions = actions

    def step_wait(self) -> Tuple[np.ndarray, np.ndarray, np.ndarray, List[Dict[str, Any]]]:
        if self._actions is None:
            raise ValueError("step_wait called before step_async")
        actions, self._actions = self._actions, None
        observations, rewards, terminated, truncated, info = self.vector.step(_split(actions, self.agents, self._sizes, axis=1))
        dones = np.logical_or(terminated, truncated)
        infos = self._infos(info, terminated, truncated)
        return _stacked(observations, self.agents), rewards.astype(np.float32), dones, infos

    def _infos(self, info: Mapping[str, Any], terminated: np.ndarray, truncated: np.ndarray) -> List[Dict[str, Any]]:
        """One dict per world, as SB3 reads them (``terminal_observation``, ``TimeLimit.truncated``)."""
        finals = info.get("final_observation")
        keys = [k for k in info if not k.startswith("_") and k not in ("final_observation", "clips")]
        out: List[Dict[str, Any]] = []
        for i in range(self.num_envs):
            row: Dict[str, Any] = {k: info[k][i].item() for k in keys}
            row["clips"] = {c: int(v[i]) for c, v in info["clips"].items()}
            if terminated[i] or truncated[i]:
                row["TimeLimit.truncated"] = bool(truncated[i] and not terminated[i])
                if finals is not None:
                    row["terminal_observation"] = np.concatenate([finals[a][i] for a in self.agents])
            out.append(row)
        return out

    def close(self) -> None:
        pass

    # SB3's per-world attribute calls: a world here is no separate object, so an attribute is
    # the vector's (or this adapter's), the same for every world, and there are no per-world
    # methods to call.

    def _indices(self, indices: Any) -> List[int]:
        if indices is None:
            return list(range(self.num_envs))
        if isinstance(indices, int):
            return [indices]
        return list(indices)

    def get_attr(self, attr_name: str, indices: Any = None) -> List[Any]:
        value = getattr(self.vector, attr_name) if hasattr(self.vector, attr_name) else getattr(self, attr_name)
        return [value for _ in self._indices(indices)]

    def set_attr(self, attr_name: str, value: Any, indices: Any = None) -> None:
        raise AttributeError(f"set_attr({attr_name!r}): the worlds of an ntnsim vector take no attributes")

    def env_method(self, method_name: str, *method_args: Any, indices: Any = None, **method_kwargs: Any) -> List[Any]:
        raise AttributeError(f"env_method({method_name!r}): the worlds of an ntnsim vector have no methods of their own; call SB3VecEnv.vector's")

    def env_is_wrapped(self, wrapper_class: Type[gymnasium.Wrapper], indices: Any = None) -> List[bool]:
        return [False for _ in self._indices(indices)]

    def get_images(self) -> Sequence[Optional[np.ndarray]]:
        return [None for _ in range(self.num_envs)]
