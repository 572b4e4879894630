"""VectorEnv: world i of n equals one env on world i's seed, at any thread count."""

import pickle

import numpy as np
import pytest

import ntnsim


def single(smoke, seed, steps, actions):
    """One env's observations until its episode ends (the last, terminal one left out: there a
    VectorEnv returns its next episode's first)."""
    env = ntnsim.parallel_env(smoke)
    obs, _ = env.reset(seed=seed)
    out = [obs]
    for t in range(steps):
        obs, _, term, trunc, _ = env.step({a: actions[t][a] for a in env.possible_agents})
        if term["hap"] or trunc["hap"]:
            break
        out.append(obs)
    return out


# More threads than worlds, uneven splits, and rayon's global pool (None): no world depends on
# which thread steps it.
@pytest.mark.parametrize("threads, n", [(1, 4), (2, 4), (3, 4), (5, 5), (None, 5)])
def test_world_i_is_a_single_env_on_its_seed(smoke, threads, n):
    steps = 12
    venv = ntnsim.VectorEnv(n, smoke, seed=11, threads=threads)
    rng = np.random.default_rng(1)
    actions = [
        {a: rng.uniform(-1, 1, (n,) + venv.action_space(a).shape).astype(np.float32) for a in venv.possible_agents}
        for _ in range(steps)
    ]
    stacked = [venv.reset()]
    for t in range(steps):
        obs, rewards, term, trunc, infos = venv.step(actions[t])
        assert rewards.shape == (n,) and term.shape == (n,) and infos["mean_slot_aoi"].shape == (n,)
        stacked.append(obs)
    for i in range(n):
        seed = ntnsim.world_seed(11, i)
        mine = single(smoke, seed, steps, [{a: act[a][i] for a in act} for act in actions])
        for t, obs in enumerate(mine):
            for a in venv.possible_agents:
                assert np.array_equal(obs[a], stacked[t][a][i]), (i, t, a)


def test_autoreset_starts_the_next_episode(smoke):
    venv = ntnsim.VectorEnv(2, smoke, overrides={"world.horizon_slots": 3})
    venv.reset()
    zero = {a: np.zeros((2,) + venv.action_space(a).shape, np.float32) for a in venv.possible_agents}
    done = []
    for _ in range(7):
        _, _, term, trunc, _ = venv.step(zero)
        done.append(bool((term | trunc).all()))
    assert done == [False, False, True, False, False, True, False]


def test_bad_vector_actions_name_the_agent_and_world(smoke):
    venv = ntnsim.VectorEnv(3, smoke)
    venv.reset()
    actions = {a: np.zeros((3,) + venv.action_space(a).shape, np.float32) for a in venv.possible_agents}
    actions["uav_1"][2, 5] = np.nan
    with pytest.raises(ValueError, match=r"agent uav_1: world 2, action value 5 is NaN"):
        venv.step(actions)
    actions["uav_1"] = actions["uav_1"][:2]
    with pytest.raises(ValueError, match=r"agent uav_1: expected actions of shape \(3, "):
        venv.step(actions)


def test_a_copy_of_a_copy_continues_across_autoresets(smoke):
    # The history a pickle carries is each world's actions since its episode began, kept in
    # Rust (a copy's replayed prefix included): a copy of a copy, taken mid-episode, still plays
    # like the original, through every world's later episodes; a world's history holds only its
    # unfinished episode.
    venv = ntnsim.VectorEnv(3, smoke, seed=5, threads=2)
    venv.reset(seed=5)
    rng = np.random.default_rng(0)
    actions = [
        {a: rng.uniform(-1, 1, (3,) + venv.action_space(a).shape).astype(np.float32) for a in venv.possible_agents}
        for _ in range(60)
    ]
    for t in range(7):
        venv.step(actions[t])
    first = pickle.loads(pickle.dumps(venv))
    for t in range(7, 20):
        venv.step(actions[t])
        first.step(actions[t])
    second = pickle.loads(pickle.dumps(first))
    for t in range(20, 60):
        mine, rewards, *_ = venv.step(actions[t])
        theirs, their_rewards, *_ = second.step(actions[t])
        for a in venv.possible_agents:
            assert np.array_equal(mine[a], theirs[a]), (t, a)
        assert np.array_equal(rewards, their_rewards)
    assert min(venv._env.episodes) >= 2, "the test must cross autoresets"
    for i in range(3):
        steps = [h.shape[0] for h in venv._env.history(i)]
        assert len(set(steps)) == 1 and steps[0] < 40, steps
