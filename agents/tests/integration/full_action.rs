//! The full-action learners' decoding (a `Residual` guide over the resource optimiser): with
//! no correction they play the optimiser exactly, and every kind of output — velocity,
//! subchannel choice, power, θ, η, backhaul power — reaches the world's plan when it alone
//! changes.

use ntnsim_agents::baselines::{
    CentroidFlight, FullPower, GreedyPolicy, NoisePolicy, PriorityOffsets, ZeroPolicy,
};
use ntnsim_agents::episode::run_episode;
use ntnsim_agents::learned::config::{
    Algorithm, Demonstrator, GuideConfig, GuideMode, LearnConfig,
};
use ntnsim_agents::learned::guide::compose_residual;
use ntnsim_agents::learned::maddpg::Trainer;
use ntnsim_agents::learned::training::current_policy;
use ntnsim_agents::optimiser::Optimiser;
use ntnsim_agents::{Policy, PolicySpec, action_buffers};
use ntnsim_env::{ActionLayout, Env, NetworkSize};
use ntnsim_models::world::{SlotPlan, WorldConfig};

use crate::common::crowded;

fn full_action_config() -> LearnConfig {
    LearnConfig {
        actor_hidden: vec![16],
        critic_hidden: vec![16],
        guide: Some(GuideConfig {
            demonstrator: Demonstrator::Optimiser,
            mode: GuideMode::Residual,
            residual_scale: 1.0,
            ..GuideConfig::default()
        }),
        ..LearnConfig::default()
    }
}

/// Learners of `config` for `env`'s agents, their actors at no correction.
fn trainer(env: &Env, algorithm: Algorithm, config: LearnConfig, seed: u64) -> Trainer {
    let obs: Vec<usize> = env.agents().iter().map(|a| a.observation_size).collect();
    let act: Vec<usize> = env.agents().iter().map(|a| a.action_size).collect();
    Trainer::new(algorithm, config, &obs, &act, seed).expect("a trainer")
}

#[test]
fn with_no_correction_the_learner_plays_the_optimiser() {
    // A residual actor starts with a zero output layer: its composition with the optimiser's
    // action (decode, move by 0, encode) gives back the optimiser's values, so the episode is
    // the optimiser's to the bit.
    let cfg = crowded();
    let mut env = Env::new(cfg.clone()).unwrap();
    let m = trainer(&env, Algorithm::Maddpg, full_action_config(), 3);
    let mut learned = current_policy(&m).unwrap();
    assert_eq!(learned.name(), "maddpg+optimiser");
    let got = run_episode(&mut env, &mut learned, 11, |_, _| {}).unwrap();
    let want = run_episode(&mut env, &mut Optimiser::default(), 11, |_, _| {}).unwrap();
    assert_eq!(got.mean_slot_aoi.to_bits(), want.mean_slot_aoi.to_bits());
    assert!(learned.solve_counts().is_some_and(|c| c.solves > 0));
}

/// The plan `env` decodes, one slot on from `slot`'s state, for the optimiser's action
/// corrected by `correction` (one vector per agent; zeros where nothing is corrected).
fn plan_after(cfg: &WorldConfig, slot: u64, correct: impl Fn(&mut [Vec<f32>])) -> SlotPlan {
    let mut env = Env::new(cfg.clone()).unwrap();
    let mut optimiser = Optimiser::default();
    run_to(&mut env, &mut optimiser, slot);
    let mut demo = action_buffers(&env);
    optimiser.act(&env, &mut demo);
    let mut played = action_buffers(&env);
    correct(&mut played);
    for (p, d) in played.iter_mut().zip(&demo) {
        compose_residual(d, 1.0, p);
    }
    env.step(&played).unwrap();
    env.world().plan().clone()
}

/// Plays `policy` from seed 5 until `slot` slots have passed.
fn run_to(env: &mut Env, policy: &mut dyn Policy, slot: u64) {
    env.reset(5).unwrap();
    policy.reset(5);
    let mut actions = action_buffers(env);
    for _ in 0..slot {
        policy.act(env, &mut actions);
        env.step(&actions).unwrap();
    }
}

#[test]
fn every_kind_of_output_reaches_the_world() {
    let cfg = crowded();
    let slot = 3;
    let layout = ActionLayout::new(NetworkSize::of(&cfg));
    let uavs = cfg.uavs.count;
    let base = plan_after(&cfg, slot, |_| {});
    // The optimiser's own action at that slot, to find a chosen and an unchosen link.
    let mut env = Env::new(cfg.clone()).unwrap();
    let mut optimiser = Optimiser::default();
    run_to(&mut env, &mut optimiser, slot);
    let mut demo = action_buffers(&env);
    optimiser.act(&env, &mut demo);
    let chosen = *base.requests.first().expect("the optimiser chose a link");
    let (m, u) = (chosen.user.index(), chosen.uav.index());
    let unchosen = (0..cfg.radio.subchannels)
        .find(|&n| demo[u][layout.subchannel_choice(m, n)] < 0.0)
        .expect("a subchannel the user was not given");
    let task = env.world().users()[m]
        .task
        .as_ref()
        .expect("a task in flight");
    let s = task.id().share_index(cfg.tasks.tasks_per_user);

    let velocity = plan_after(&cfg, slot, |a| a[0][layout.velocity(0)] = 1.0);
    assert_ne!(velocity.uav_velocity[0], base.uav_velocity[0], "velocity");

    let added = plan_after(&cfg, slot, |a| {
        a[u][layout.subchannel_choice(m, unchosen)] = 1.0;
        a[u][layout.power(m, unchosen)] = 1.0;
    });
    let has = |p: &SlotPlan, n: usize| {
        p.requests
            .iter()
            .any(|r| r.user.index() == m && r.subchannel.index() == n)
    };
    assert!(
        !has(&base, unchosen) && has(&added, unchosen),
        "subchannel choice"
    );

    let n = chosen.subchannel.index();
    let dropped = plan_after(&cfg, slot, |a| a[u][layout.subchannel_choice(m, n)] = -1.0);
    assert!(has(&base, n) && !has(&dropped, n), "a chosen link dropped");

    let quieter = plan_after(&cfg, slot, |a| a[u][layout.power(m, n)] = -0.5);
    let power = |p: &SlotPlan| {
        p.requests
            .iter()
            .find(|r| r.user.index() == m && r.subchannel.index() == n)
            .map(|r| r.power_w)
    };
    assert!(power(&quieter) < power(&base), "power");

    let theta = plan_after(&cfg, slot, |a| a[u][layout.uav_share(m, s)] = 0.5);
    assert_ne!(theta.uav_share[m], base.uav_share[m], "θ");

    let eta = plan_after(&cfg, slot, |a| a[uavs][layout.hap_share(m, s)] = 0.5);
    assert_ne!(eta.hap_share[m], base.hap_share[m], "η");

    let backhaul = plan_after(&cfg, slot, |a| a[uavs][layout.backhaul_power(0)] = -0.5);
    assert!(
        backhaul.backhaul_power_w[0] < base.backhaul_power_w[0],
        "backhaul power"
    );
}

#[test]
fn baseline_one_over_a_learner_plans_for_full_power_and_plays_it() {
    // `full_power+` a full-action learner tells its optimiser to plan at full power and holds
    // every played power at the maximum: the same as Baseline 1 over the optimiser itself
    // when the learner corrects nothing.
    let cfg = crowded();
    let mut env = Env::new(cfg).unwrap();
    let m = trainer(&env, Algorithm::Vfrl, full_action_config(), 3);
    let mut learned = FullPower::new(current_policy(&m).unwrap());
    assert_eq!(learned.name(), "full_power+vfrl+optimiser");
    let got = run_episode(&mut env, &mut learned, 2, |_, _| {}).unwrap();
    assert_eq!(env.world().stats().mean_user_power_fraction(), Some(1.0));
    let mut twin = FullPower::new(Optimiser::default());
    let want = run_episode(&mut env, &mut twin, 2, |_, _| {}).unwrap();
    assert_eq!(got.mean_slot_aoi.to_bits(), want.mean_slot_aoi.to_bits());
}

#[test]
fn the_trivial_baselines_play_what_they_say() {
    // Zero: every value 0, so every link of a served user with bits is requested (0 ≥ 0) at
    // half power. Noise: every value within ±1, its spread near 0.1, the same from one seed.
    let cfg = crowded();
    let mut env = Env::new(cfg).unwrap();
    let mut actions = action_buffers(&env);
    env.reset(1).unwrap();
    ZeroPolicy.act(&env, &mut actions);
    assert!(actions.iter().flatten().all(|&v| v == 0.0));
    env.step(&actions).unwrap();
    let requests = &env.world().plan().requests;
    assert!(!requests.is_empty() && requests.iter().all(|r| r.power_w > 0.0));

    let mut noise = NoisePolicy::default();
    noise.reset(4);
    noise.act(&env, &mut actions);
    let values: Vec<f32> = actions.iter().flatten().copied().collect();
    let std = (values.iter().map(|v| v * v).sum::<f32>() / values.len() as f32).sqrt();
    assert!((0.09..0.11).contains(&std), "std {std}");
    let mut again = action_buffers(&env);
    noise.reset(4);
    noise.act(&env, &mut again);
    assert_eq!(actions, again);
}

#[test]
fn the_centroid_rule_flies_another_policy_and_keeps_the_rest() {
    // `centroid+optimiser` plays the optimiser's radio, powers and shares with greedy's
    // velocities: slot by slot its velocity actions are greedy's and the others the
    // optimiser's (the dense path); a whole episode (the sparse path, `decide`) of the one the
    // registry builds from `centroid+optimiser` is the same as of the one built here.
    let cfg = crowded();
    let mut env = Env::new(cfg).unwrap();
    let layout = env.layout();
    env.reset(3).unwrap();
    let mut flown = CentroidFlight::new(Optimiser::default());
    assert_eq!(flown.name(), "centroid+optimiser");
    let (mut optimiser, mut greedy) = (Optimiser::default(), GreedyPolicy::default());
    let (mut a, mut o, mut g) = (
        action_buffers(&env),
        action_buffers(&env),
        action_buffers(&env),
    );
    let mut moved = false;
    for _ in 0..6 {
        flown.act(&env, &mut a);
        optimiser.act(&env, &mut o);
        greedy.act(&env, &mut g);
        for u in 0..env.config().uavs.count {
            for k in 0..a[u].len() {
                let velocity = (0..3).any(|axis| layout.velocity(axis) == k);
                let want = if velocity { g[u][k] } else { o[u][k] };
                assert_eq!(a[u][k], want, "UAV {u} value {k}");
                moved |= velocity && g[u][k] != o[u][k];
            }
        }
        assert_eq!(a.last(), o.last(), "the HAP's action is the optimiser's");
        env.step(&a).unwrap();
    }
    assert!(
        moved,
        "the two flights never differed: the test shows nothing"
    );
    let spec = PolicySpec::parse("centroid+optimiser").unwrap();
    assert_eq!(spec.name(), "centroid+optimiser");
    let dense = run_episode(
        &mut env,
        &mut CentroidFlight::new(Optimiser::default()),
        9,
        |_, _| {},
    );
    let mut built = spec.build(&env).unwrap();
    let sparse = run_episode(&mut env, built.as_mut(), 9, |_, _| {});
    assert_eq!(
        dense.unwrap().mean_slot_aoi.to_bits(),
        sparse.unwrap().mean_slot_aoi.to_bits()
    );
}

fn priority_config() -> LearnConfig {
    let mut config = full_action_config();
    if let Some(g) = config.guide.as_mut() {
        g.mode = GuideMode::Priority;
        g.priority_slots = 1000.0;
    }
    config
}

#[test]
fn a_priority_learner_over_the_optimiser_starts_as_the_optimiser() {
    let mut env = Env::new(crowded()).unwrap();
    let m = trainer(&env, Algorithm::Maddpg, priority_config(), 4);
    let mut learned = current_policy(&m).unwrap();
    assert_eq!(learned.name(), "maddpg+optimiser-priority");
    let got = run_episode(&mut env, &mut learned, 8, |_, _| {}).unwrap();
    let want = run_episode(&mut env, &mut Optimiser::default(), 8, |_, _| {}).unwrap();
    assert_eq!(got.mean_slot_aoi.to_bits(), want.mean_slot_aoi.to_bits());
}

#[test]
fn a_worth_offset_moves_a_user_ahead_on_the_radio() {
    // 24 users on 4 subchannels of 2 UAVs: some waiting users get no link. Raising one of
    // them by 1000 slots of age (an offset of 1 at its task's θ position, in its serving
    // UAV's output) puts it first in its UAV's order, so the solve gives it a link.
    let mut cfg = crowded();
    cfg.users.count = 24;
    let layout = ActionLayout::new(NetworkSize::of(&cfg));
    let mut env = Env::new(cfg.clone()).unwrap();
    let mut optimiser = Optimiser::default();
    run_to(&mut env, &mut optimiser, 2);
    let mut actions = action_buffers(&env);
    optimiser.act(&env, &mut actions);
    let world = env.world();
    let linked = |a: &[Vec<f32>], m: usize, u: usize| {
        (0..cfg.radio.subchannels).any(|n| a[u][layout.subchannel_choice(m, n)] >= 0.0)
    };
    let (m, u) = (0..cfg.users.count)
        .filter_map(|m| {
            let user = &world.users()[m];
            let u = user.serving?.index();
            let waiting = user.task.as_ref()?.at_user_bits() > 0;
            (waiting && !linked(&actions, m, u)).then_some((m, u))
        })
        .next()
        .expect("a waiting user without a link");
    let s = world.users()[m]
        .task
        .as_ref()
        .unwrap()
        .id()
        .share_index(cfg.tasks.tasks_per_user);
    let mut offsets = action_buffers(&env);
    offsets[u][layout.uav_share(m, s)] = 1.0;
    let mut shifted = action_buffers(&env);
    optimiser.act_with_offsets(
        &env,
        PriorityOffsets {
            offsets: &offsets,
            slots: 1000.0,
        },
        &mut shifted,
    );
    assert!(linked(&shifted, m, u), "user {m} still has no link");
    // Zero offsets are the plain solve.
    let zero = action_buffers(&env);
    optimiser.act_with_offsets(
        &env,
        PriorityOffsets {
            offsets: &zero,
            slots: 1000.0,
        },
        &mut shifted,
    );
    assert_eq!(shifted, actions);
}
