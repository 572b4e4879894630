//! The action interfaces an outside learner is given (`ntnsim_agents::interface`): their sizes,
//! what a zero action plays, that each per-user value reaches the plan, the clamping count, and
//! the error a wrong name gets.

use ntnsim_agents::baselines::{GreedyPolicy, PriorityOffsets};
use ntnsim_agents::episode::run_episode;
use ntnsim_agents::interface::{
    ActionDecoder, ActionInterface, INTERFACE_PRIORITY_SLOTS, INTERFACES,
};
use ntnsim_agents::optimiser::Optimiser;
use ntnsim_agents::{Policy, action_buffers};
use ntnsim_env::{ActionLayout, Env, NetworkSize};
use ntnsim_models::world::WorldConfig;

use crate::common::crowded;

/// A policy that plays `inputs(slot, agent, user-or-index)` through a decoder.
struct Decoded<F: Fn(u64, usize, usize) -> f32> {
    decoder: ActionDecoder,
    inputs: F,
    clamped: u64,
}

impl<F: Fn(u64, usize, usize) -> f32 + Send> Policy for Decoded<F> {
    fn name(&self) -> &str {
        self.decoder.interface().name()
    }

    fn reset(&mut self, seed: u64) {
        self.decoder.reset(seed);
    }

    fn act(&mut self, env: &Env, actions: &mut [Vec<f32>]) {
        let slot = env.world().slot();
        let sizes = self.decoder.interface().action_sizes(env);
        let inputs: Vec<Vec<f32>> = sizes
            .iter()
            .enumerate()
            .map(|(a, &n)| (0..n).map(|k| (self.inputs)(slot, a, k)).collect())
            .collect();
        self.clamped += self.decoder.decode(env, &inputs, actions).unwrap();
    }
}

fn decoded<F: Fn(u64, usize, usize) -> f32>(interface: ActionInterface, inputs: F) -> Decoded<F> {
    Decoded {
        decoder: ActionDecoder::new(interface),
        inputs,
        clamped: 0,
    }
}

/// The mean slot AoI's bits of one episode of `policy` on seed 7.
fn aoi_bits(cfg: &WorldConfig, policy: &mut dyn Policy) -> u64 {
    let mut env = Env::new(cfg.clone()).unwrap();
    run_episode(&mut env, policy, 7, |_, _| {})
        .unwrap()
        .mean_slot_aoi
        .to_bits()
}

#[test]
fn sizes_are_the_papers_or_one_value_per_user() {
    // crowded(): UAV 3 + 2·10·4 + 10·3 = 113, HAP 2 + 10·3 = 32; per user 10 and 10.
    let env = Env::new(crowded()).unwrap();
    let size = |name| ActionInterface::parse(name).unwrap().action_sizes(&env);
    assert_eq!(size("paper"), vec![113, 113, 32]);
    assert_eq!(size("optimiser"), vec![113, 113, 32]);
    assert_eq!(size("ranked"), vec![10, 10, 10]);
    assert_eq!(size("optimiser_priority"), vec![10, 10, 10]);
    for entry in INTERFACES {
        assert_eq!(entry.interface.name(), entry.name);
    }
}

#[test]
fn a_zero_action_plays_the_plan_the_interface_is_relative_to() {
    let cfg = crowded();
    let greedy = aoi_bits(&cfg, &mut GreedyPolicy::default());
    let optimiser = aoi_bits(&cfg, &mut Optimiser::default());
    assert_ne!(greedy, optimiser, "the two plans differ on this world");
    let zero = |_, _, _| 0.0;
    assert_eq!(
        aoi_bits(&cfg, &mut decoded(ActionInterface::Ranked, zero)),
        greedy
    );
    for interface in [
        ActionInterface::OptimiserPriority,
        ActionInterface::Optimiser,
    ] {
        assert_eq!(aoi_bits(&cfg, &mut decoded(interface, zero)), optimiser);
    }
}

#[test]
fn paper_is_the_identity() {
    let env = {
        let mut env = Env::new(crowded()).unwrap();
        env.reset(3).unwrap();
        env
    };
    let inputs: Vec<Vec<f32>> = action_buffers(&env)
        .iter()
        .map(|a| (0..a.len()).map(|k| (k as f32 * 0.37).sin()).collect())
        .collect();
    let mut out = action_buffers(&env);
    let clamped = ActionDecoder::new(ActionInterface::Paper)
        .decode(&env, &inputs, &mut out)
        .unwrap();
    assert_eq!((out, clamped), (inputs, 0));
}

#[test]
fn a_per_user_offset_is_the_offset_at_every_share_position_of_its_user() {
    // optimiser_priority's value v for user m equals the optimiser given v at each of m's
    // share positions (θ of (m, s) for the UAVs, η for the HAP) and 0 elsewhere.
    let cfg = crowded();
    let layout = ActionLayout::new(NetworkSize::of(&cfg));
    let mut env = Env::new(cfg.clone()).unwrap();
    let mut optimiser = Optimiser::default();
    env.reset(5).unwrap();
    optimiser.reset(5);
    let mut actions = action_buffers(&env);
    for _ in 0..4 {
        optimiser.act(&env, &mut actions);
        env.step(&actions).unwrap();
    }
    let value = |a: usize, m: usize| if (a + m).is_multiple_of(3) { 0.9 } else { -0.6 };
    let inputs: Vec<Vec<f32>> = (0..3)
        .map(|a| (0..10).map(|m| value(a, m)).collect())
        .collect();
    let mut full = action_buffers(&env);
    for (a, row) in full.iter_mut().enumerate() {
        for m in 0..10 {
            for s in 0..3 {
                let at = if a < 2 {
                    layout.uav_share(m, s)
                } else {
                    layout.hap_share(m, s)
                };
                row[at] = value(a, m);
            }
        }
    }
    let mut want = action_buffers(&env);
    let mut reference = optimiser.clone();
    let offsets = PriorityOffsets {
        offsets: &full,
        slots: INTERFACE_PRIORITY_SLOTS,
    };
    reference.act_with_offsets(&env, offsets, &mut want);
    let mut decoder = ActionDecoder::new(ActionInterface::OptimiserPriority);
    decoder.reset(5);
    let mut got = action_buffers(&env);
    decoder.decode(&env, &inputs, &mut got).unwrap();
    assert_eq!(got, want);
    let mut plain = action_buffers(&env);
    optimiser.act(&env, &mut plain);
    assert_ne!(got, plain, "these offsets change the optimiser's plan");
}

#[test]
fn each_per_user_interface_moves_the_episode_with_its_values() {
    // Scores that favour the users in turn (a different user each slot) are not greedy's
    // order, nor the optimiser's worths: the episodes differ from the zero action's.
    let cfg = crowded();
    let rotating = |slot: u64, _a: usize, m: usize| if m as u64 == slot % 10 { 1.0 } else { -1.0 };
    for interface in [ActionInterface::Ranked, ActionInterface::OptimiserPriority] {
        let zero = aoi_bits(&cfg, &mut decoded(interface, |_, _, _| 0.0));
        let moved = aoi_bits(&cfg, &mut decoded(interface, rotating));
        assert_ne!(zero, moved, "{}", interface.name());
    }
}

#[test]
fn values_beyond_the_range_are_clamped_and_counted() {
    // Every value 3.0 is clamped to 1.0, so the episode is the all-ones episode, and every
    // value of every slot played (3 agents × 10 users a slot) is counted.
    let cfg = crowded();
    let mut far = decoded(ActionInterface::Ranked, |_, _, _| 3.0);
    let mut ones = decoded(ActionInterface::Ranked, |_, _, _| 1.0);
    let mut env = Env::new(cfg.clone()).unwrap();
    let played = run_episode(&mut env, &mut far, 7, |_, _| {}).unwrap();
    assert_eq!(played.mean_slot_aoi.to_bits(), aoi_bits(&cfg, &mut ones));
    assert!(played.slots > 0);
    assert_eq!((far.clamped, ones.clamped), (played.slots * 3 * 10, 0));
}

#[test]
fn a_wrong_name_lists_the_interfaces() {
    let err = ActionInterface::parse("ranks").unwrap_err().to_string();
    assert_eq!(
        err,
        "no action interface \"ranks\": the interfaces are paper, ranked, optimiser_priority, optimiser"
    );
}

#[test]
fn inputs_of_the_wrong_shape_or_not_finite_are_refused_as_the_env_refuses_actions() {
    // Per user: 10 values an agent in crowded(); the messages are ntnsim_env's ActionError's.
    let mut env = Env::new(crowded()).unwrap();
    env.reset(1).unwrap();
    let mut decoder = ActionDecoder::new(ActionInterface::Ranked);
    let mut out = action_buffers(&env);
    let mut inputs = vec![vec![0.0; 10]; 3];
    inputs[1].push(0.0);
    let err = decoder
        .decode(&env, &inputs, &mut out)
        .unwrap_err()
        .to_string();
    assert_eq!(err, "agent uav_1: expected 10 action values, got 11");
    inputs[1].pop();
    inputs[2][4] = f32::NAN;
    let err = decoder
        .decode(&env, &inputs, &mut out)
        .unwrap_err()
        .to_string();
    assert_eq!(err, "agent hap: action value 4 is NaN, not a finite number");
    let err = decoder
        .decode(&env, &inputs[..2], &mut out)
        .unwrap_err()
        .to_string();
    assert_eq!(err, "expected one action vector per agent (3), got 2");
    assert_eq!(out, action_buffers(&env), "nothing was written");
}
