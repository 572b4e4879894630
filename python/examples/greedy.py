"""The greedy baseline and MaxAge through the environment, and the same runs as `ntnsim run`.

    python python/examples/greedy.py
"""

import ntnsim

for name in ("greedy", "max_age"):
    env = ntnsim.parallel_env("scenarios/paper.ron")
    act = ntnsim.policy(name, env)
    observations, _ = env.reset()
    aoi = []
    while env.agents:
        observations, rewards, terminations, truncations, infos = env.step(act(observations))
        aoi.append(infos["hap"]["aoi"])
    summary = ntnsim.run("scenarios/paper.ron", policy=name)
    same = summary["fingerprint"] == env.fingerprint()
    print(f"{name:8s} mean slot AoI {sum(aoi) / len(aoi):.3f} (ntnsim run: {summary['mean_slot_aoi']:.3f}, same events: {same})")
