"""Bad input raises ValueError with the command line's message and changes nothing; a Rust
panic becomes a Python exception."""

import numpy as np
import pytest

import ntnsim
from ntnsim import _ntnsim


def test_a_bad_scenario_names_the_file_line_and_column(tmp_path):
    bad = tmp_path / "bad.ron"
    bad.write_text("(\n    name: \"x\",\n    world: (horizon_slots: \"many\"),\n)\n")
    with pytest.raises(ValueError, match=r"bad\.ron:3:"):
        ntnsim.parallel_env(str(bad))
    with pytest.raises(ValueError, match=r"world.uavs.count: must be at least 1"):
        ntnsim.parallel_env(_good(tmp_path), overrides={"world.uavs.count": 0})
    with pytest.raises(ValueError, match=r"no field"):
        ntnsim.parallel_env(_good(tmp_path), overrides={"world.nonsense": 1})
    with pytest.raises(ValueError, match=r"cannot read"):
        ntnsim.parallel_env(str(tmp_path / "missing.ron"))


def _good(tmp_path):
    good = tmp_path / "good.ron"
    good.write_text("(name: \"good\", world: (horizon_slots: 5, users: (count: 3)))\n")
    return str(good)


def test_bad_actions_name_the_agent_and_index_and_change_nothing(smoke):
    env = ntnsim.parallel_env(smoke)
    twin = ntnsim.parallel_env(smoke)
    obs, _ = env.reset(seed=1)
    twin.reset(seed=1)
    good = {a: np.zeros(env.action_space(a).shape, np.float32) for a in env.agents}
    with pytest.raises(ValueError, match=r"no agent 'uav_9'"):
        env.step({**good, "uav_9": good["uav_0"]})
    with pytest.raises(ValueError, match=r"agent hap: expected an action of shape"):
        env.step({**good, "hap": np.zeros(3, np.float32)})
    nan = dict(good)
    nan["uav_1"] = good["uav_1"].copy()
    nan["uav_1"][4] = np.nan
    with pytest.raises(ValueError, match=r"agent uav_1: action value 4 is NaN"):
        env.step(nan)
    inf = dict(good)
    inf["hap"] = good["hap"].copy()
    inf["hap"][0] = np.inf
    with pytest.raises(ValueError, match=r"agent hap: action value 0 is inf"):
        env.step(inf)
    with pytest.raises(ValueError, match=r"agent uav_0: no action given"):
        env.step({"uav_1": good["uav_1"], "hap": good["hap"]})
    # Nothing changed: the env steps exactly as its twin that saw no bad call.
    a = env.step(good)
    b = twin.step(good)
    for agent in env.possible_agents:
        assert np.array_equal(a[0][agent], b[0][agent])
    assert env.fingerprint() == twin.fingerprint()


def test_unknown_agents_in_spaces_and_policies(smoke):
    env = ntnsim.parallel_env(smoke)
    with pytest.raises(ValueError, match=r"no agent 'uav7'"):
        env.observation_space("uav7")
    with pytest.raises(ValueError, match=r"expected greedy, random"):
        ntnsim.parallel_env(smoke, policy="not-a-policy")


def test_step_after_the_end_is_refused(smoke):
    env = ntnsim.parallel_env(smoke, policy="greedy")
    env.reset()
    while env.agents:
        env.step({})
    with pytest.raises(ValueError, match=r"call reset"):
        env.step({})


def test_a_rust_panic_is_a_python_exception():
    with pytest.raises(BaseException, match=r"deliberate panic"):
        _ntnsim._panic_for_test()


def test_a_refused_seed_changes_nothing_and_names_the_parameter(smoke):
    # #25 case 23: reset(seed=-1) was refused but changed the base seed, so every later reset()
    # raised; negative seeds raised OverflowError naming nothing; '5' and 2.7 were accepted.
    env = ntnsim.parallel_env(smoke)
    env.reset(seed=3)
    for bad in (-1, 2**64, "5", 2.7, True):
        with pytest.raises(ValueError, match=r"seed: "):
            env.reset(seed=bad)
    _, infos = env.reset()
    assert infos["hap"]["seed"] == ntnsim.episode_seed(3, 1), "the refused calls changed the seeds"
    for bad in (-1, 2.5, True):
        with pytest.raises(ValueError, match=r"seed: "):
            ntnsim.parallel_env(smoke, seed=bad)


def test_vector_arguments_and_actions_are_checked_by_name(smoke):
    # #25 case 23: VectorEnv(-1) raised OverflowError; VectorEnv(2.5), threads=0 or 100000,
    # and string or boolean actions were accepted.
    for n in (-1, 0, 2.5, "2", True):
        with pytest.raises(ValueError, match=r"^n: "):
            ntnsim.VectorEnv(n, smoke)
    for threads in (-1, 0, 100000, 1.5):
        with pytest.raises(ValueError, match=r"^threads: "):
            ntnsim.VectorEnv(2, smoke, threads=threads)
    venv = ntnsim.VectorEnv(2, smoke, threads=1)
    venv.reset()
    actions = {a: np.zeros((2,) + venv.action_space(a).shape, np.float32) for a in venv.possible_agents}
    for bad in ("text", True):
        wrong = dict(actions)
        wrong["hap"] = np.full(actions["hap"].shape, bad)
        with pytest.raises(ValueError, match=r"agent hap: actions are numbers"):
            venv.step(wrong)
    env = ntnsim.parallel_env(smoke)
    env.reset(seed=1)
    single = {a: np.zeros(env.action_space(a).shape, np.float32) for a in env.agents}
    single["uav_0"] = np.full(single["uav_0"].shape, "0.5")
    with pytest.raises(ValueError, match=r"agent uav_0: actions are numbers"):
        env.step(single)


def test_state_before_reset_is_an_error(smoke):
    # #25 case 23: state() before reset() returned an array of shape (0,).
    env = ntnsim.parallel_env(smoke)
    with pytest.raises(ValueError, match=r"state called before reset"):
        env.state()


def test_an_env_steps_from_a_thread_pool_as_from_its_own_thread(smoke):
    # #25 case 24: stepping a ParallelEnv from another thread raised pyo3's PanicException;
    # #44 case 9: then a RuntimeError, ruling out thread-pool evaluation. The env is now
    # Send: a worker thread steps it, and the episode is the one the making thread plays.
    from concurrent.futures import ThreadPoolExecutor

    def episode(env) -> list:
        env.reset(seed=1)
        ages = []
        while env.agents:
            _, _, _, _, infos = env.step({a: np.zeros(env.action_space(a).shape, np.float32) for a in env.agents})
            ages.append(infos["hap"]["aoi"])
        return ages

    here = episode(ntnsim.parallel_env(smoke))
    env = ntnsim.parallel_env(smoke)
    with ThreadPoolExecutor(max_workers=2) as pool:
        there = pool.submit(episode, env).result()
    assert there == here and len(here) > 0


def test_what_would_not_fit_memory_is_refused_up_front(smoke):
    # #25 case 9: run(per_slot=True) on a long horizon grew without bound until the
    # interpreter died; VectorEnv(4096, users=20000) aborted.
    with pytest.raises(MemoryError, match=r"per_slot: up to"):
        ntnsim.run(smoke, overrides={"world.horizon_slots": 10**9}, per_slot=True)
    with pytest.raises(MemoryError, match=r"n: 4096 worlds"):
        ntnsim.VectorEnv(4096, smoke, overrides={"world.users.count": 20000})


def test_a_seed_range_past_the_last_index_is_refused_not_wrapped(smoke):
    # #43 case 3: first_seed=2**64 - 1 with two seeds wrapped to index 1, a training's seeds.
    with pytest.raises(ValueError, match="pass the last seed index"):
        ntnsim.compare(smoke, ["greedy"], seeds=2, first_seed=2**64 - 1)
