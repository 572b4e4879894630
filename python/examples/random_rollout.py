"""A random rollout of the paper scenario through the PettingZoo API (run from the repository root).

    python python/examples/random_rollout.py
"""

import ntnsim

env = ntnsim.parallel_env("scenarios/paper.ron", render_mode="rgb_array")
observations, infos = env.reset(seed=1)
total = 0.0
while env.agents:
    actions = {agent: env.action_space(agent).sample() for agent in env.agents}
    observations, rewards, terminations, truncations, infos = env.step(actions)
    total += rewards["hap"]
print(f"random: {infos['hap']['slot']} slots, return {total:.1f}, last AoI {infos['hap']['aoi']:.2f}")
frame = env.render()
assert frame is not None  # render_mode="rgb_array"
print("trajectories image:", frame.shape)
