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
    with pytest.raises(ValueError, match=r"no agent 'uav9'"):
        env.step({**good, "uav9": good["uav0"]})
    with pytest.raises(ValueError, match=r"agent hap: expected an action of shape"):
        env.step({**good, "hap": np.zeros(3, np.float32)})
    nan = dict(good)
    nan["uav1"] = good["uav1"].copy()
    nan["uav1"][4] = np.nan
    with pytest.raises(ValueError, match=r"agent uav1: action value 4 is NaN"):
        env.step(nan)
    inf = dict(good)
    inf["hap"] = good["hap"].copy()
    inf["hap"][0] = np.inf
    with pytest.raises(ValueError, match=r"agent hap: action value 0 is inf"):
        env.step(inf)
    with pytest.raises(ValueError, match=r"agent uav0: no action given"):
        env.step({"uav1": good["uav1"], "hap": good["hap"]})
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
