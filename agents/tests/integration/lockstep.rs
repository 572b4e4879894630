//! Batched evaluation ([`Lockstep`]): a learned policy's worlds played in lockstep, one forward
//! pass a slot over their stacked observations, give every world the bytes it has played
//! alone — whatever the composition over the actors (the ranked plan, the optimiser, Baseline
//! 1), with worlds that end at different slots; a policy without networks plays them one by one.

use ntnsim_agents::PolicySpec;
use ntnsim_agents::episode::run_episode;
use ntnsim_agents::lockstep::Lockstep;
use ntnsim_env::Env;
use ntnsim_models::world::WorldConfig;

/// Small tasks, so that every user finishes before the horizon and the worlds end apart.
fn finishing_world() -> WorldConfig {
    let mut cfg = crate::common::crowded();
    cfg.users.count = 6;
    cfg.tasks.tasks_per_user = 2;
    cfg.tasks.size_bits = 1_000_000;
    cfg.horizon_slots = 60;
    cfg
}

fn assert_lockstep_plays_each_alone(policy: &str, cfg: &WorldConfig) {
    let spec = PolicySpec::parse(policy).expect("a policy");
    let seeds = [3, 14, 15, 92, 65];
    let mut lockstep = Lockstep::new(&spec, cfg, &seeds).expect("its worlds");
    // Every slot's plan (powers, shares, links, velocities: what the actors' outputs became),
    // printed exactly (`{:?}` writes each float so that it reads back to the same bits).
    let mut plans = vec![Vec::new(); seeds.len()];
    let together =
        lockstep.play_observed(|i, env, _| plans[i].push(format!("{:?}", env.world().plan())));
    let mut slots = Vec::new();
    for (((lane, got), &seed), plans) in
        lockstep.lanes().iter().zip(together).zip(&seeds).zip(plans)
    {
        let got = got.expect("plays");
        let mut env = Env::new(cfg.clone()).unwrap();
        let mut alone = spec.build(&env).unwrap();
        let mut want_plans = Vec::new();
        let want = run_episode(&mut env, alone.as_mut(), seed, |env, _| {
            want_plans.push(format!("{:?}", env.world().plan()))
        })
        .unwrap();
        assert!(
            plans == want_plans,
            "{policy}, seed {seed}: the plans differ"
        );
        assert_eq!(got, want, "{policy}, seed {seed}");
        assert_eq!(
            lane.env().fingerprint(),
            env.fingerprint(),
            "{policy}, seed {seed}"
        );
        assert_eq!(lane.policy().solve_counts(), alone.solve_counts());
        slots.push(got.slots);
    }
    if cfg.horizon_slots == finishing_world().horizon_slots {
        slots.dedup();
        assert!(
            slots.len() > 1,
            "{policy}: the worlds all ended at one slot"
        );
    }
}

#[test]
fn a_learned_policy_in_lockstep_plays_every_world_as_alone() {
    let cfg = finishing_world();
    // The ranked shared actors, the full-action learners over the optimiser, Baseline 1 over
    // one of them.
    for policy in [
        "paper-shared",
        "paper-full-maddpg",
        "full_power+paper-full-vfrl",
    ] {
        assert_lockstep_plays_each_alone(policy, &cfg);
    }
}

#[test]
fn the_paper_world_in_lockstep_is_each_world_alone() {
    // The size the shared networks were trained at (40 users, 2 UAVs, 8 subchannels): the
    // products there are the tall ones batching stacks.
    let cfg = WorldConfig {
        horizon_slots: 6,
        ..WorldConfig::default()
    };
    for policy in ["paper-shared", "paper-full-maddpg"] {
        assert_lockstep_plays_each_alone(policy, &cfg);
    }
}

#[test]
fn a_policy_without_networks_plays_its_worlds_one_by_one() {
    assert_lockstep_plays_each_alone("max_age", &finishing_world());
}

#[test]
fn a_lockstep_holds_as_many_worlds_as_one_forward_pass_stacks() {
    // Up to 16 worlds and 640 users' rows for a policy with networks (640 / 150 = 4.3 → 4;
    // 640 / 1000 → 1), one for any other: stacking gains it nothing and each world is memory.
    let at = |users: usize| WorldConfig {
        users: ntnsim_models::world::UserConfig {
            count: users,
            ..WorldConfig::default().users
        },
        ..WorldConfig::default()
    };
    let worlds = |policy: &str, users: usize| {
        Lockstep::worlds_for(&PolicySpec::parse(policy).unwrap(), &at(users))
    };
    assert_eq!(worlds("paper-shared", 40), 16);
    assert_eq!(worlds("paper-shared", 10), 16);
    assert_eq!(worlds("full_power+paper-full-vfrl", 150), 4);
    assert_eq!(worlds("paper-shared", 1000), 1);
    assert_eq!(worlds("max_age", 40), 1);
    assert_eq!(worlds("full_power+optimiser", 40), 1);
}
