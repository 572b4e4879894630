//! Helpers shared by the guided-policy and decoding tests.
// Each test binary uses some of these helpers, not all.
#![allow(dead_code)]

use ntnsim_agents::Policy;
use ntnsim_agents::baselines::GreedyPolicy;
use ntnsim_agents::episode::run_episode;
use ntnsim_agents::learned::architecture::Net;
use ntnsim_agents::learned::config::{Algorithm, Decoding, GuideConfig};
use ntnsim_agents::learned::nets::Mlp;
use ntnsim_agents::learned::policy::LearnedPolicy;
use ntnsim_env::Env;
use ntnsim_models::world::WorldConfig;

/// 10 users, 2 UAVs, 4 subchannels, 3 tasks each, 30 slots: more waiting users than
/// subchannels, so that some links are chosen and some are not, and the order decides who
/// transmits.
pub fn crowded() -> WorldConfig {
    let mut cfg = WorldConfig::default();
    cfg.users.count = 10;
    cfg.radio.subchannels = 4;
    cfg.tasks.tasks_per_user = 3;
    cfg.horizon_slots = 30;
    cfg
}

/// Actors whose every output is `value` (zero weights, the bias `atanh(value)`).
pub fn constant_actors(env: &Env, value: f32) -> Vec<Net> {
    use candle_core::{DType, Device, Tensor};
    env.agents()
        .iter()
        .map(|a| {
            let (o, n) = (a.observation_size, a.action_size);
            let w = Tensor::zeros((n, o), DType::F32, &Device::Cpu).unwrap();
            let b = Tensor::from_vec(vec![value.atanh(); n], n, &Device::Cpu).unwrap();
            Net::Mlp(Mlp::from_tensors(vec![(w, b)], true).unwrap())
        })
        .collect()
}

/// Checks that `guide`'s policy of actors with no correction is named `name` and plays greedy
/// exactly (the same fingerprints and AoI over two seeds), and that one whose every output
/// is near 1 plays otherwise.
pub fn zero_correction_plays_greedy(env: &mut Env, guide: &GuideConfig, name: &str) {
    let mut learned = LearnedPolicy::new(
        constant_actors(env, 0.0),
        Algorithm::Maddpg,
        Some(guide),
        Decoding::Direct,
    );
    assert_eq!(learned.name(), name);
    for seed in [1, 2] {
        let a = run_episode(env, &mut learned, seed, |_, _| {}).unwrap();
        let fa = env.fingerprint();
        let g = run_episode(env, &mut GreedyPolicy::default(), seed, |_, _| {}).unwrap();
        assert_eq!(fa, env.fingerprint(), "seed {seed}");
        assert_eq!(a.mean_slot_aoi, g.mean_slot_aoi);
    }
    let mut up = LearnedPolicy::new(
        constant_actors(env, 0.999),
        Algorithm::Maddpg,
        Some(guide),
        Decoding::Direct,
    );
    run_episode(env, &mut up, 1, |_, _| {}).unwrap();
    let fu = env.fingerprint();
    run_episode(env, &mut GreedyPolicy::default(), 1, |_, _| {}).unwrap();
    assert_ne!(fu, env.fingerprint());
}
