//! The sparse path (`Policy::decide`, `Env::step_decision`) against the dense one: the same
//! policy through either reaches the same bytes (fingerprints, summaries, every step's plan),
//! in both timings and both transmission modes, with and without inter-cell interference;
//! and a bad decision is refused by name before anything changes.

use ntnsim_agents::Policy;
use ntnsim_agents::baselines::{FullPower, GreedyPolicy};
use ntnsim_agents::classical::IndexPolicy;
use ntnsim_agents::classical::index::IndexRule;
use ntnsim_agents::episode::run_episode;
use ntnsim_agents::optimiser::Optimiser;
use ntnsim_env::{Decision, Env, EnvError, LinkChoice};
use ntnsim_models::compute::TransmissionMode;
use ntnsim_models::ids::{SubchannelId, UserId};
use ntnsim_models::world::{SlotPlan, Timing, WorldConfig};

/// A policy played only through its dense vectors (its `decide` hidden).
struct DenseOnly<P>(P);

impl<P: Policy> Policy for DenseOnly<P> {
    fn name(&self) -> &str {
        self.0.name()
    }
    fn reset(&mut self, seed: u64) {
        self.0.reset(seed);
    }
    fn act(&mut self, env: &Env, actions: &mut [Vec<f32>]) {
        self.0.act(env, actions);
    }
}

fn policies() -> Vec<Box<dyn Policy>> {
    let mut v: Vec<Box<dyn Policy>> = vec![
        Box::new(GreedyPolicy::default()),
        Box::new(FullPower::new(GreedyPolicy::default())),
    ];
    for rule in [
        IndexRule::MaxAge,
        IndexRule::MaxWeight,
        IndexRule::Whittle,
        IndexRule::AgeDropPerCycle,
    ] {
        v.push(Box::new(IndexPolicy::new(rule)));
    }
    v.push(Box::new(Optimiser::default()));
    v.push(Box::new(FullPower::new(Optimiser::default())));
    v
}

/// Small worlds of every kind the decoder distinguishes; more users than subchannels, so
/// NOMA cells form.
fn configs() -> Vec<WorldConfig> {
    let mut out = Vec::new();
    for (timing, mode, interference) in [
        (Timing::Slotted, TransmissionMode::Elastic, true),
        (Timing::Event, TransmissionMode::Elastic, true),
        (Timing::Slotted, TransmissionMode::Fixed, false),
        (Timing::Event, TransmissionMode::Fixed, true),
    ] {
        let mut cfg = WorldConfig::default();
        cfg.users.count = 14;
        cfg.uavs.count = 3;
        cfg.radio.subchannels = 4;
        cfg.horizon_slots = 40;
        cfg.timing = timing;
        cfg.mode = mode;
        cfg.radio.inter_cell_interference = interference;
        out.push(cfg);
    }
    out
}

/// Every step's plan, and the run's fingerprint and summary.
fn play(cfg: &WorldConfig, policy: &mut dyn Policy, seed: u64) -> (Vec<String>, String) {
    let mut env = Env::new(cfg.clone()).unwrap();
    let mut plans = Vec::new();
    let summary = run_episode(&mut env, policy, seed, |env, step| {
        let plan: &SlotPlan = env.world().plan();
        plans.push(format!("{:?} {:?} {:?}", plan, step.reward, step.info));
    })
    .unwrap();
    let fingerprint = env.fingerprint().unwrap();
    (plans, format!("{fingerprint:?} {summary:?}"))
}

#[test]
fn every_planner_policy_reaches_the_same_bytes_sparse_and_dense() {
    for cfg in configs() {
        for (sparse, dense) in policies().into_iter().zip(policies()) {
            let name = sparse.name().to_owned();
            let (mut sparse, mut dense) = (sparse, DenseOnly(dense));
            for seed in [1, 2] {
                let a = play(&cfg, sparse.as_mut(), seed);
                let b = play(&cfg, &mut dense, seed);
                assert!(a.0.len() > 10, "{name}: too short an episode to compare");
                assert_eq!(
                    a, b,
                    "{name}, {:?}, {:?}, seed {seed}",
                    cfg.timing, cfg.mode
                );
            }
        }
    }
}

#[test]
fn a_sparse_run_leaves_the_observations_as_it_found_them() {
    let cfg = &configs()[0];
    let mut env = Env::new(cfg.clone()).unwrap();
    run_episode(&mut env, &mut GreedyPolicy::default(), 3, |env, _| {
        assert!(env.observations().iter().all(Vec::is_empty), "not written");
    })
    .unwrap();
    assert!(env.observing());
    let sizes: Vec<usize> = env.observations().iter().map(Vec::len).collect();
    let expected: Vec<usize> = env.agents().iter().map(|a| a.observation_size).collect();
    assert_eq!(sizes, expected);
}

/// A decision `mend` has spoilt is refused with `expected` in its message, and the world has
/// not moved.
fn refused(mend: impl Fn(&Env, &mut Decision), expected: &str) {
    let cfg = &configs()[0];
    let mut env = Env::new(cfg.clone()).unwrap();
    env.reset(5).unwrap();
    let mut greedy = GreedyPolicy::default();
    let mut d = Decision::default();
    // Play until some user has nothing to send (so is served by no UAV).
    while env.world().users().iter().all(|u| u.serving.is_some()) {
        assert!(greedy.decide(&env, &mut d));
        env.step_decision(&d).unwrap();
    }
    assert!(greedy.decide(&env, &mut d));
    mend(&env, &mut d);
    let before = (env.world().slot(), env.fingerprint());
    let err = env.step_decision(&d).unwrap_err();
    assert!(matches!(err, EnvError::Action(_)), "{err}");
    assert!(err.to_string().contains(expected), "{err}");
    assert_eq!((env.world().slot(), env.fingerprint()), before);
}

#[test]
fn bad_decisions_are_refused_by_name() {
    refused(
        |_, d| d.uav_share.pop().map(drop).unwrap(),
        "uav_share has 13 values, expected 14",
    );
    refused(
        |_, d| d.velocity.clear(),
        "velocity has 0 values, expected 3",
    );
    refused(|_, d| d.hap_share[2] = f32::NAN, "hap_share[2] is NaN");
    refused(
        |_, d| d.links[0].power = f32::INFINITY,
        "links.power[0] is inf",
    );
    refused(
        |_, d| d.links[0].subchannel = SubchannelId(4),
        "subchannel 4: there are 4 subchannels (0..4)",
    );
    refused(|_, d| d.links[0].user = UserId(14), "user 14 on subchannel");
    refused(
        |_, d| {
            let l = d.links[0];
            d.links.push(l);
        },
        "chosen twice",
    );
    refused(
        |env, d| {
            let idle = env.world().users().iter().position(|u| u.serving.is_none());
            let user = UserId(idle.expect("an unserved user") as u32);
            d.links.push(LinkChoice {
                user,
                subchannel: SubchannelId(0),
                power: 1.0,
            });
        },
        "served by no UAV",
    );
}

/// A random decision for `env`'s slot: values in `[-1.5, 1.5]` (so some are clipped), a random
/// subset of the served users' links.
fn random_decision(env: &Env, rng: &mut impl rand::RngExt) -> Decision {
    let world = env.world();
    let (uavs, users) = (world.uavs().len(), world.users().len());
    let mut value = || rng.random_range(-1.5f32..1.5);
    let mut d = Decision::new(uavs, users);
    d.velocity.iter_mut().flatten().for_each(|v| *v = value());
    d.uav_share.iter_mut().for_each(|v| *v = value());
    d.hap_share.iter_mut().for_each(|v| *v = value());
    d.backhaul_power.iter_mut().for_each(|v| *v = value());
    for (m, user) in world.users().iter().enumerate() {
        for n in 0..env.config().radio.subchannels {
            if user.serving.is_some() && value() > 0.5 {
                let power = value();
                d.links.push(LinkChoice {
                    user: UserId(m as u32),
                    subchannel: SubchannelId(n as u16),
                    power,
                });
            }
        }
    }
    d
}

/// Any decision, not only the planner's, decodes as its dense encoding does: the same plan,
/// rewards, clip counts and fingerprint, step after step.
#[test]
fn any_decision_decodes_as_its_dense_encoding() {
    use rand::SeedableRng;
    for cfg in configs() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
        let (mut sparse, mut dense) = (Env::new(cfg.clone()).unwrap(), Env::new(cfg).unwrap());
        sparse.reset(9).unwrap();
        dense.reset(9).unwrap();
        let mut actions = ntnsim_agents::action_buffers(&dense);
        let mut clipped = 0;
        while !sparse.is_done() {
            let d = random_decision(&sparse, &mut rng);
            d.write_dense(dense.world(), &dense.layout(), &mut actions);
            let a = sparse.step_decision(&d).unwrap();
            let b = dense.step(&actions).unwrap();
            clipped += a.info.clips.total();
            assert_eq!(a, b);
            assert_eq!(
                format!("{:?}", sparse.world().plan()),
                format!("{:?}", dense.world().plan())
            );
        }
        assert!(clipped > 0, "no value was clipped: the test lost its reach");
        assert_eq!(sparse.fingerprint(), dense.fingerprint());
    }
}
