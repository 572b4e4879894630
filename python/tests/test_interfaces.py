"""The action interfaces (``actions=``, issue #44's build 1): their sizes and layouts, what a
zero action plays (greedy for ``ranked``, the resource optimiser for the optimiser's two),
clamping, the same worlds from every entry point, pickling mid-episode, and the errors."""

from __future__ import annotations

import copy
import pickle
from typing import Dict, List

import gymnasium
import numpy as np
import pytest

import ntnsim
from ntnsim.gym import NtnVectorEnv

INTERFACES = ["paper", "ranked", "optimiser_priority", "optimiser"]


def _zeros(env: ntnsim.ParallelEnv) -> Dict[str, np.ndarray]:
    return {a: np.zeros(env.action_space(a).shape, np.float32) for a in env.agents}


def _episode(env: ntnsim.ParallelEnv, seed: int, act: object = None) -> List[float]:
    env.reset(seed=seed)
    ages = []
    while env.agents:
        actions = _zeros(env) if act is None else act(env)  # type: ignore[operator]
        _, _, _, _, infos = env.step(actions)
        ages.append(infos["hap"]["aoi"])
    return ages


def test_the_interfaces_are_listed_with_what_their_values_are() -> None:
    listed = ntnsim.action_interfaces()
    assert list(listed) == INTERFACES
    assert "zero: greedy" in listed["ranked"] and "zero: the optimiser" in listed["optimiser_priority"]


def test_sizes_and_layouts() -> None:
    # train_small: 6 users, 2 UAVs, 4 subchannels, 4 tasks each: UAV 3 + 2·6·4 + 6·4 = 75,
    # HAP 2 + 6·4 = 26; the per-user interfaces 6 each.
    sizes = {}
    for interface in INTERFACES:
        env = ntnsim.parallel_env("train_small", actions=interface)
        sizes[interface] = [env.action_space(a).shape[0] for a in env.possible_agents]
        assert [env.layout(a).action.size for a in env.possible_agents] == sizes[interface]
    assert sizes == {"paper": [75, 75, 26], "optimiser": [75, 75, 26], "ranked": [6, 6, 6], "optimiser_priority": [6, 6, 6]}
    env = ntnsim.parallel_env("train_small", actions="ranked")
    assert env.layout("uav_0").action["score"] == slice(0, 6)


def _builtin_ages(name: str, seed: int) -> List[float]:
    env = ntnsim.parallel_env("train_small")
    act = ntnsim.policy(name, env)
    return _episode(env, seed, lambda e: act(None))


@pytest.mark.parametrize(("interface", "plan"), [("ranked", "greedy"), ("optimiser_priority", "optimiser"), ("optimiser", "optimiser")])
def test_a_zero_action_plays_the_plan_the_interface_is_relative_to(interface: str, plan: str) -> None:
    env = ntnsim.parallel_env("train_small", actions=interface)
    assert _episode(env, 5) == _builtin_ages(plan, 5)


def test_values_beyond_the_range_are_clamped_and_counted() -> None:
    env = ntnsim.parallel_env("train_small", actions="ranked")
    env.reset(seed=2)
    far = {a: np.full(6, 4.0, np.float32) for a in env.agents}
    *_, infos = env.step(far)
    assert infos["hap"]["clamped"] == 18
    *_, infos = env.step({a: np.full(6, 1.0, np.float32) for a in env.agents})
    assert infos["hap"]["clamped"] == 0


def test_a_value_that_is_not_finite_is_refused_naming_the_agent_and_index() -> None:
    env = ntnsim.parallel_env("train_small", actions="optimiser_priority")
    env.reset(seed=2)
    bad = _zeros(env)
    bad["uav_1"][4] = np.nan
    with pytest.raises(ValueError, match="agent uav_1: action value 4 is NaN"):
        env.step(bad)
    env.step(_zeros(env))  # the refused call changed nothing


def test_the_vector_plays_the_single_envs_worlds() -> None:
    # World i of the vector plays world_seed(seed, i); the same actions give the same ages.
    venv = ntnsim.VectorEnv(2, "train_small", seed=9, actions="ranked")
    venv.reset()
    rng = np.random.default_rng(0)
    steps = [{a: rng.uniform(-1, 1, (2, 6)).astype(np.float32) for a in venv.possible_agents} for _ in range(20)]
    vector_ages = [venv.step(s)[4]["aoi"] for s in steps]
    for i in range(2):
        env = ntnsim.parallel_env("train_small", actions="ranked")
        env.reset(seed=ntnsim.world_seed(9, i))
        ages = [env.step({a: s[a][i] for a in env.agents})[4]["hap"]["aoi"] for s in steps]
        assert ages == [v[i] for v in vector_ages]


@pytest.mark.parametrize("interface", ["ranked", "optimiser_priority", "optimiser"])
def test_a_pickled_env_goes_on_as_the_original(interface: str) -> None:
    env = ntnsim.parallel_env("train_small", actions=interface)
    env.reset(seed=4)
    rng = np.random.default_rng(1)
    act = lambda: {a: rng.uniform(-1, 1, env.action_space(a).shape).astype(np.float32) for a in env.agents}  # noqa: E731
    for _ in range(7):
        env.step(act())
    twin = pickle.loads(pickle.dumps(env))
    assert twin._env.actions == interface
    for _ in range(5):
        actions = act()
        assert env.step(actions)[4] == twin.step(actions)[4]
    venv = ntnsim.VectorEnv(2, "train_small", seed=3, actions=interface)
    venv.reset()
    shape = {a: (2,) + venv.action_space(a).shape for a in venv.possible_agents}
    for _ in range(6):
        venv.step({a: rng.uniform(-1, 1, s).astype(np.float32) for a, s in shape.items()})
    vtwin = copy.deepcopy(venv)
    actions = {a: rng.uniform(-1, 1, s).astype(np.float32) for a, s in shape.items()}
    assert np.array_equal(venv.step(actions)[0]["hap"], vtwin.step(actions)[0]["hap"])


def test_gymnasium_takes_the_interface_in_every_mode() -> None:
    single = gymnasium.make("ntnsim/Ntn-v0", scenario="train_small", actions="optimiser_priority")
    assert single.action_space.shape == (18,)
    vec = NtnVectorEnv(2, "train_small", actions="ranked")
    vec.reset(seed=1)
    _, _, _, _, infos = vec.step(np.zeros((2, 18), np.float32))
    assert infos["clamped"].tolist() == [0, 0]


def test_a_wrong_name_lists_the_interfaces() -> None:
    with pytest.raises(ValueError, match="actions: no action interface \"rank\": the interfaces are paper, ranked"):
        ntnsim.parallel_env("train_small", actions="rank")
    with pytest.raises(ValueError, match="actions: no action interface"):
        ntnsim.VectorEnv(2, "train_small", actions="rank")


def test_built_in_policies_need_the_papers_actions() -> None:
    with pytest.raises(ValueError, match="policy: a policy fills in the paper's actions"):
        ntnsim.parallel_env("train_small", policy="greedy", actions="ranked")
    env = ntnsim.parallel_env("train_small", actions="ranked")
    env.reset(seed=1)
    with pytest.raises(ValueError, match="takes \"ranked\" actions"):
        ntnsim.policy("greedy", env)(None)
