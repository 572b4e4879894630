"""PettingZoo's own test suites, and the spaces and seeds they do not check."""

import numpy as np
from pettingzoo.test import parallel_api_test, parallel_seed_test

import ntnsim


def test_parallel_api(smoke):
    parallel_api_test(ntnsim.parallel_env(smoke), num_cycles=50)


def test_parallel_seed(smoke):
    parallel_seed_test(lambda: ntnsim.parallel_env(smoke), num_cycles=50)


def test_spaces_are_the_same_objects_and_fit(smoke):
    env = ntnsim.parallel_env(smoke)
    obs, _ = env.reset(seed=3)
    for a in env.possible_agents:
        assert env.observation_space(a) is env.observation_space(a)
        assert env.action_space(a) is env.action_space(a)
        assert obs[a].dtype == np.float32 and env.observation_space(a).contains(obs[a])
    assert env.state().shape == env.state_space.shape


def whole_episode(env, seed, actions_seed):
    rng = np.random.default_rng(actions_seed)
    obs, _ = env.reset(seed=seed)
    trace = [np.concatenate([obs[a] for a in env.possible_agents])]
    rewards = []
    while env.agents:
        actions = {a: rng.uniform(-1, 1, env.action_space(a).shape).astype(np.float32) for a in env.agents}
        obs, rew, term, trunc, info = env.step(actions)
        trace.append(np.concatenate([obs[a] for a in env.possible_agents]))
        rewards.append(rew["hap"])
    return np.array(trace), np.array(rewards), env.fingerprint()


def test_whole_episodes_are_deterministic(smoke):
    # parallel_seed_test stops after one step; this plays every slot of two episodes.
    a = whole_episode(ntnsim.parallel_env(smoke), 7, 0)
    b = whole_episode(ntnsim.parallel_env(smoke), 7, 0)
    assert np.array_equal(a[0], b[0]) and np.array_equal(a[1], b[1]) and a[2] == b[2]
    assert 0 < len(a[1]) <= 20  # the scenario's horizon, or earlier when every task is done
    c = whole_episode(ntnsim.parallel_env(smoke), 8, 0)
    assert a[2] != c[2]


def test_resets_without_a_seed_continue_the_seeded_sequence(smoke):
    env = ntnsim.parallel_env(smoke)
    _, first = env.reset(seed=5)
    _, second = env.reset()
    assert first["hap"]["seed"] == 5
    assert second["hap"]["seed"] == ntnsim.world_seed(5, 1)
    fresh = ntnsim.parallel_env(smoke)
    _, infos = fresh.reset()
    assert infos["hap"]["seed"] == 42  # the scenario's own seed, as `ntnsim run` plays


def test_infos_carry_aoi_clips_outages_and_completions(smoke):
    env = ntnsim.parallel_env(smoke, policy="greedy")
    env.reset()
    _, _, _, _, infos = env.step({})
    info = infos["uav_0"]
    for key in ("aoi", "mean_slot_aoi", "completions", "outages", "clips", "slot"):
        assert key in info
    assert info["slot"] == 1 and isinstance(info["clips"], dict)


def test_render(smoke, tmp_path):
    env = ntnsim.parallel_env(smoke, render_mode="rgb_array")
    env.reset()
    env.step({a: env.action_space(a).sample() for a in env.agents})
    image = env.render()
    assert image.dtype == np.uint8 and image.ndim == 3 and image.shape[2] == 3
    assert image.std() > 0  # something was drawn
    human = ntnsim.ParallelEnv(smoke, render_mode="human", render_path=str(tmp_path / "frame"))
    human.reset()
    assert human.render() is None and (tmp_path / "frame.png").is_file()
