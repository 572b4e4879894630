"""Stable-Baselines3 on the Rust vector (ntnsim.sb3), run for real by scripts/sb3-test in a venv
with SB3 and Debian's PyTorch: the adapter returns what ntnsim.VectorEnv returns in SB3's
conventions, SB3's PPO trains through it (deterministically from its seed), SB3's own
evaluation runs on it, and the single-file example runs end to end."""

from __future__ import annotations

import pathlib
import subprocess
import sys

import numpy as np
import pytest
import supersuit as ss
import torch
from stable_baselines3 import PPO
from stable_baselines3.common.evaluation import evaluate_policy
from stable_baselines3.common.utils import set_random_seed
from stable_baselines3.common.vec_env import VecNormalize

import ntnsim
from ntnsim.sb3 import SB3VecEnv

EXAMPLE = pathlib.Path(__file__).resolve().parents[1] / "examples" / "sb3_ppo.py"


def test_the_adapter_is_the_vector_in_sb3s_conventions() -> None:
    # 61 steps of train_small (60 slots a horizon) with random actions: every world ends once
    # by the horizon; the adapter's rows, rewards and dones are the vector's, and an ended
    # world's terminal observation is the vector's final one.
    adapter = SB3VecEnv(3, "train_small", seed=4, actions="ranked")
    vector = ntnsim.VectorEnv(3, "train_small", seed=4, actions="ranked")
    agents = vector.possible_agents
    first = adapter.reset()
    assert np.array_equal(first, np.concatenate([v for v in vector.reset().values()], axis=1))
    assert [i["seed"] for i in adapter.reset_infos] == vector.episode_seeds().tolist()
    rng = np.random.default_rng(0)
    ended = 0
    for _ in range(61):
        joined = rng.uniform(-1, 1, (3, 18)).astype(np.float32)
        obs, rewards, dones, infos = adapter.step(joined)
        v_obs, v_rew, v_term, v_trunc, v_info = vector.step({a: joined[:, 6 * k : 6 * k + 6] for k, a in enumerate(agents)})
        assert np.array_equal(obs, np.concatenate([v_obs[a] for a in agents], axis=1))
        assert np.array_equal(rewards, v_rew) and np.array_equal(dones, v_term | v_trunc)
        for i in np.flatnonzero(dones):
            ended += 1
            final = np.concatenate([v_info["final_observation"][a][i] for a in agents])
            assert np.array_equal(infos[i]["terminal_observation"], final)
            assert infos[i]["TimeLimit.truncated"] == bool(v_trunc[i] and not v_term[i])
        assert [i["aoi"] for i in infos] == v_info["aoi"].tolist()
    assert ended >= 3


def _trained(seed: int) -> PPO:
    venv = VecNormalize(SB3VecEnv(4, "train_small", seed=seed, actions="optimiser_priority"))
    model = PPO("MlpPolicy", venv, n_steps=64, batch_size=128, n_epochs=2, seed=seed, device="cpu")
    return model.learn(512)


def test_ppo_trains_through_the_adapter_and_repeats_from_its_seed() -> None:
    torch.set_num_threads(1)
    a, b = _trained(0), _trained(0)
    assert a.num_timesteps == 512
    for (name, x), (_, y) in zip(a.policy.state_dict().items(), b.policy.state_dict().items()):
        assert torch.equal(x, y), name
    initial = PPO("MlpPolicy", SB3VecEnv(4, "train_small", seed=0, actions="optimiser_priority"), seed=0, device="cpu")
    moved = [not torch.equal(x, y) for x, y in zip(a.policy.state_dict().values(), initial.policy.state_dict().values())]
    assert any(moved), "learning changed the policy"


def test_sb3s_evaluation_runs_on_the_adapter() -> None:
    venv = SB3VecEnv(2, "train_small", seed=1, actions="optimiser_priority")
    model = PPO("MlpPolicy", venv, seed=1, device="cpu")
    with pytest.warns(UserWarning, match="Monitor"):
        mean, std = evaluate_policy(model, venv, n_eval_episodes=2)
    # The reward is minus the slot's mean AoI, summed over an episode of 60 slots.
    assert -60 * 20 < mean < 0 and std >= 0


def test_attribute_calls_answer_or_say_why_not() -> None:
    venv = SB3VecEnv(2, "train_small")
    assert venv.get_attr("render_mode") == [None, None]
    assert venv.get_attr("num_envs", [1]) == [2]
    assert venv.env_is_wrapped(object) == [False, False]  # type: ignore[arg-type]
    with pytest.raises(AttributeError, match="no methods of their own"):
        venv.env_method("reset")
    with pytest.raises(ValueError, match=r"actions: expected shape \(2, 176\)"):
        venv.step_async(np.zeros((2, 3), np.float32))


def test_the_supersuit_recipe_shares_one_policy_over_distinct_worlds() -> None:
    # docs/python.md's recipe: observations padded to the longest (UAV 150 vs HAP 132) with the
    # agent's one-hot appended; per-user actions are 6 for every agent, so no action padding.
    env = ss.agent_indicator_v0(ss.pad_observations_v0(ntnsim.parallel_env("train_small", actions="optimiser_priority")))
    vec = ss.concat_vec_envs_v1(ss.pettingzoo_env_to_vec_env_v1(env), 4, num_cpus=1, base_class="stable_baselines3")
    assert (vec.num_envs, vec.observation_space.shape, vec.action_space.shape) == (12, (153,), (6,))
    first, _ = vec.venv.reset(seed=0)
    # Copy k plays seed k: its UAV's first observation is not copy 0's.
    assert not any(np.array_equal(first[0], first[3 * k]) for k in range(1, 4))
    with pytest.raises(AttributeError, match="seed"):
        PPO("MlpPolicy", vec, seed=0, device="cpu")  # why the recipe seeds with set_random_seed
    set_random_seed(0)
    model = PPO("MlpPolicy", vec, n_steps=64, batch_size=128, n_epochs=2, device="cpu").learn(768)
    assert model.num_timesteps == 768


def test_the_example_trains_and_scores_on_held_out_seeds() -> None:
    out = subprocess.run(
        [sys.executable, str(EXAMPLE), "--worlds", "2", "--timesteps", "512", "--eval-seeds", "2"],
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert out.returncode == 0, out.stderr
    assert "trained 512 steps" in out.stdout
    for name in ("sb3_ppo", "random", "zero", "noise", "greedy", "max_age"):
        assert f"{name:8s} mean slot AoI" in out.stdout, out.stdout


def test_the_documented_supersuit_recipe_runs() -> None:
    text = (pathlib.Path(__file__).resolve().parents[2] / "docs" / "python.md").read_text()
    blocks = [b for b in text.split("```python\n")[1:] if "supersuit" in b.split("```")[0]]
    assert len(blocks) == 1
    code = blocks[0].split("```")[0].replace("learn(10_000)", "learn(768)")
    namespace: dict = {}
    exec(compile("import ntnsim\n" + code, "docs/python.md", "exec"), namespace)
    assert namespace["model"].num_timesteps == 768
