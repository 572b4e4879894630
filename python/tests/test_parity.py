"""Through Python, the same scenario, seed and policy give the same fingerprint and summary
as `ntnsim run`."""

import ntnsim

from conftest import ROOT, cli_summary

FIELDS = ("fingerprint", "mean_slot_aoi", "tasks_completed", "slots", "outages", "constraint_clips")


def test_run_matches_the_command_line_greedy(paper, tmp_path):
    cli = cli_summary(tmp_path, paper)
    py = ntnsim.run(paper)
    for f in FIELDS:
        assert py[f] == cli[f], f


def test_run_matches_the_command_line_shipped_checkpoint(paper, tmp_path):
    policy = str(ROOT / "policies" / "paper-maddpg")
    cli = cli_summary(tmp_path, paper, "--policy", policy)
    py = ntnsim.run(paper, policy=policy)
    for f in FIELDS:
        assert py[f] == cli[f], f


def test_run_matches_the_command_line_shared_policy_at_another_size(paper, tmp_path):
    # policies/paper-shared (shared networks) runs at any network size, from Python too.
    policy = str(ROOT / "policies" / "paper-shared")
    size = {"world.users.count": 12, "world.uavs.count": 3}
    sets = [a for k, v in size.items() for a in ("--set", f"{k}={v}")]
    cli = cli_summary(tmp_path, paper, "--policy", policy, *sets)
    py = ntnsim.run(paper, policy=policy, overrides=size)
    assert py["policy"] == "search-ranked"
    for f in FIELDS:
        assert py[f] == cli[f], f


def test_stepping_the_env_with_greedy_is_ntnsim_run(paper, tmp_path):
    cli = cli_summary(tmp_path, paper, "--seed", "9")
    env = ntnsim.parallel_env(paper, seed=9)
    greedy = ntnsim.policy("greedy", env)
    obs, _ = env.reset()
    while env.agents:
        obs, *_ = env.step(greedy(obs))
    assert env.fingerprint() == cli["fingerprint"]


def test_per_slot_rows(smoke):
    s = ntnsim.run(smoke, per_slot=True, overrides={"world.users.count": 3})
    # One row per slot and entity: 3 users and 2 UAVs.
    assert len(s["per_slot"]) == 5 * s["slots"]
    assert ntnsim.run(smoke, overrides={"world.users.count": 3})["fingerprint"] == s["fingerprint"]


def test_load_actors():
    tensors, meta = ntnsim.load_actors(str(ROOT / "policies" / "paper-maddpg"))
    assert meta["algorithm"] == "Maddpg"
    assert all(t.dtype.name == "float32" for t in tensors.values())
    assert any(t.ndim == 2 for t in tensors.values())
