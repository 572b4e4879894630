//! The learned index: its features against numbers worked by hand and at two scales of one
//! world, its network's arithmetic by hand, a network of zeros playing greedy exactly, the
//! search the same bits at any thread count and across a resume, and `index.json` checked whole.

use std::path::Path;

use ntnsim_agents::Policy;
use ntnsim_agents::baselines::GreedyPolicy;
use ntnsim_agents::classical::index::IndexInputs;
use ntnsim_agents::episode::run_episode;
use ntnsim_agents::generalist::LearnedIndexPolicy;
use ntnsim_agents::generalist::es::{self, EsConfig, EsState, TrainingWorld};
use ntnsim_agents::generalist::features::{
    INPUTS, SlotContext, TASK_FEATURES, WorldContext, task_inputs,
};
use ntnsim_agents::generalist::file::IndexFile;
use ntnsim_agents::generalist::net::IndexNet;
use ntnsim_agents::planner::Stage;
use ntnsim_agents::registry::PolicySpec;
use ntnsim_engine::SeedPlan;
use ntnsim_env::Env;
use ntnsim_models::compute::TransmissionMode;
use ntnsim_models::world::WorldConfig;

fn small_world(users: usize) -> WorldConfig {
    let mut cfg = WorldConfig::default();
    cfg.users.count = users;
    cfg.horizon_slots = 30;
    cfg.tasks.tasks_per_user = 2;
    cfg
}

#[test]
fn the_context_reads_the_same_at_twice_the_size() {
    // 40 users, 2 UAVs, 8 subchannels, HAP 5e9 against 80 users, 4 UAVs, 8 subchannels,
    // HAP 10e9: users per subchannel 40/16 = 80/32 = 2.5; offered load and the HAP's share
    // both double in numerator and denominator.
    let a = WorldConfig::default();
    let mut b = WorldConfig::default();
    b.users.count = 2 * a.users.count;
    b.uavs.count = 2 * a.uavs.count;
    b.hap.cpu.cycles_per_slot = 2.0 * a.hap.cpu.cycles_per_slot;
    let (ca, cb) = (WorldContext::of(&a), WorldContext::of(&b));
    assert!((ca.users_per_subchannel - cb.users_per_subchannel).abs() < 1e-12);
    assert!((ca.offered_load - cb.offered_load).abs() < 1e-12);
    assert!((ca.hap_share - cb.hap_share).abs() < 1e-12);
    assert_eq!(ca.task_in_uav_slots, cb.task_in_uav_slots);
    // By hand, the paper's world: ln(40 / 16) = 0.9163; UAV CPU 1e9/200 = 5e6 bits a slot,
    // HAP 5e9/500 = 1e7: offered 40 · 0.5 · 1e7 = 2e8 over 2·5e6 + 1e7 = 2e7, ln 10 = 2.3026;
    // HAP share ln(1e7 / 1e7) = 0; a task ln(1e7 / 5e6) = ln 2 = 0.6931.
    assert!((ca.users_per_subchannel - 2.5f64.ln()).abs() < 1e-12);
    assert!((ca.offered_load - 10f64.ln()).abs() < 1e-12);
    assert!(ca.hap_share.abs() < 1e-12);
    assert!((ca.task_in_uav_slots - 2f64.ln()).abs() < 1e-12);
    assert_eq!(ca.fixed, 0.0);
    let mut f = a.clone();
    f.mode = TransmissionMode::Fixed;
    assert_eq!(WorldContext::of(&f).fixed, 1.0);
}

#[test]
fn task_features_by_hand_and_scale_free() {
    let mut env = Env::new(small_world(6)).expect("a valid world");
    env.reset(3).expect("resets");
    let world = env.world();
    let slot = SlotContext {
        world: WorldContext::of(world.config()),
        progress: 0.5,
        mean_log_age: 1.0,
    };
    // h = 9, t = 20, F = 15: d = 9 + 1 − 5 = 5; r = 3e6 bits on C = 1e6 bits a slot.
    let task = IndexInputs {
        age_slots: 9,
        slot: 20,
        generated_slot: 15,
        remaining_bits: 3_000_000,
        capacity_bits_per_slot: 1e6,
        cycles_per_bit: 200.0,
    };
    let x = task_inputs(world, 0, Stage::UavCpu, &task, &slot);
    assert!((x[0] - 10f64.ln()).abs() < 1e-12, "ln(1 + h) = ln 10");
    assert!((x[1] - 6f64.ln()).abs() < 1e-12, "ln(1 + d) = ln 6");
    assert_eq!(x[2], 0.0, "not a first task");
    assert!((x[3] - 3f64.ln()).abs() < 1e-12, "ln(r / C) = ln 3");
    // Whittle: p = 1/3, W = (p/2)·5·(5 + 6 − 1) = 50/6 = 8.333…; ln(1 + W) = ln(9.333…).
    assert!((x[4] - (1.0 + 50.0 / 6.0f64).ln()).abs() < 1e-12);
    assert!(
        (x[5] - (10f64.ln() - 1.0)).abs() < 1e-12,
        "age against the slot's mean"
    );
    assert!((0.0..=1.0).contains(&x[6]) && (0.0..=1.0).contains(&x[7]));
    assert_eq!(x[TASK_FEATURES + 5], 0.5, "the slot's progress");
    assert!(x.iter().all(|v| v.is_finite()));
    // Twice the bits on twice the CPU: the same work in slots, the same Whittle index.
    let doubled = IndexInputs {
        remaining_bits: 6_000_000,
        capacity_bits_per_slot: 2e6,
        ..task
    };
    let y = task_inputs(world, 0, Stage::UavCpu, &doubled, &slot);
    assert_eq!(&x[..6], &y[..6]);
    // A first task (F = 0) is flagged.
    let first = IndexInputs {
        generated_slot: 0,
        ..task
    };
    assert_eq!(task_inputs(world, 0, Stage::HapCpu, &first, &slot)[2], 1.0);
}

#[test]
fn the_network_by_hand() {
    // hidden 1: a = tanh(w·x + b1); each stage's output w2[stage]·a + b2[stage]; the layout
    // W1 [1 × INPUTS], b1 [1], W2 [4 × 1], b2 [4].
    let h = 1;
    let mut weights = vec![0.0; IndexNet::weight_count(h)];
    assert_eq!(weights.len(), INPUTS + 1 + 4 + 4);
    let (w2, b2) = (INPUTS + 1, INPUTS + 5);
    weights[0] = 1.0; // reads x[0]
    weights[INPUTS] = 0.5; // b1
    weights[w2] = 2.0; // radio's output weight
    weights[w2 + 1] = -1.0; // UAV CPU's
    weights[w2 + 2] = 0.0; // HAP CPU's
    weights[w2 + 3] = 3.0; // the pull's
    weights[b2 + 2] = 0.25; // HAP CPU's bias
    let net = IndexNet { hidden: h, weights };
    let mut x = [0.0; INPUTS];
    x[0] = 0.5;
    // tanh(0.5 + 0.5) = tanh 1 = 0.761594…
    let a = 1f64.tanh();
    assert!((net.score(&x, Stage::Radio) - 2.0 * a).abs() < 1e-15);
    assert!((net.score(&x, Stage::UavCpu) + a).abs() < 1e-15);
    assert_eq!(net.score(&x, Stage::HapCpu), 0.25);
    assert!((net.score(&x, Stage::Steer) - 3.0 * a).abs() < 1e-15);
}

#[test]
fn a_network_of_zeros_plays_greedy() {
    // Every score equal: every decision falls to greedy's order, so the same episode.
    let net = IndexNet {
        hidden: 4,
        weights: vec![0.0; IndexNet::weight_count(4)],
    };
    for users in [3, 12] {
        let mut env = Env::new(small_world(users)).expect("a valid world");
        let mut learned = LearnedIndexPolicy::new("zeros", net.clone());
        let a = run_episode(&mut env, &mut learned, 5, |_, _| {}).expect("plays");
        let b = run_episode(&mut env, &mut GreedyPolicy::default(), 5, |_, _| {}).expect("plays");
        assert_eq!(a.mean_slot_aoi.to_bits(), b.mean_slot_aoi.to_bits());
        assert_eq!(a.tasks_completed, b.tasks_completed);
        assert_eq!(learned.name(), "zeros");
    }
}

fn worlds() -> Vec<TrainingWorld> {
    [3, 8]
        .into_iter()
        .map(|users| TrainingWorld {
            name: format!("users-{users}"),
            world: small_world(users),
            seeds: SeedPlan::new(9),
        })
        .collect()
}

fn config() -> EsConfig {
    EsConfig {
        hidden: 4,
        population: 3,
        episodes: 3,
        ..EsConfig::default()
    }
}

fn generations(state: &mut EsState, n: usize, threads: usize) {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .expect("a pool");
    pool.install(|| {
        for _ in 0..n {
            es::generation(state, &config(), &worlds(), 4).expect("a generation");
        }
    });
}

#[test]
fn the_search_is_the_same_bits_at_any_thread_count_and_across_a_resume() {
    let mut one = EsState::new(&config(), 4);
    generations(&mut one, 2, 1);
    let mut two = EsState::new(&config(), 4);
    generations(&mut two, 2, 2);
    assert_eq!(one, two);
    assert_eq!(one.generation, 2);
    assert_ne!(one.net, EsState::new(&config(), 4).net, "the weights moved");
    // Saved after one generation, read back, one more: the same state.
    let mut first = EsState::new(&config(), 4);
    generations(&mut first, 1, 2);
    let text = serde_json::to_string(&first).expect("serialises");
    let mut resumed: EsState = serde_json::from_str(&text).expect("reads back");
    generations(&mut resumed, 1, 1);
    assert_eq!(resumed, one);
}

#[test]
fn every_episode_of_a_generation_is_a_training_episode_of_its_world() {
    let w = worlds();
    let e = es::generation_episodes(&w, 3, 4);
    // Generation 3, 4 per generation: episodes 9..12 cycle the two worlds from 8 mod 2 = 0.
    let picked: Vec<usize> = e.iter().map(|&(i, _)| i).collect();
    assert_eq!(picked, vec![0, 1, 0, 1]);
    assert_eq!(e[0].1, SeedPlan::new(9).generation_episode(3, 4, 0));
    assert!(e.iter().all(|&(_, s)| s != SeedPlan::new(9).validation(0)));
}

#[test]
fn index_files_are_checked_whole() {
    let net = IndexNet {
        hidden: 2,
        weights: vec![0.5; IndexNet::weight_count(2)],
    };
    let file = IndexFile::new(net.clone(), serde_json::json!({"suite": "test"}));
    let path = Path::new("index.json");
    let back = IndexFile::parse(&file.to_json(), path).expect("round-trips");
    assert_eq!(back, file);
    let short = IndexFile::new(
        IndexNet {
            hidden: 3,
            weights: net.weights.clone(),
        },
        serde_json::Value::Null,
    );
    let e = IndexFile::parse(&short.to_json(), path).expect_err("a weight count off");
    assert!(e.to_string().contains("expected"), "{e}");
    // A width no search writes is refused before any weight count is computed from it.
    let wide = file
        .to_json()
        .replacen("\"hidden\": 2", "\"hidden\": 18446744073709551615", 1);
    let e = IndexFile::parse(&wide, path).expect_err("too wide");
    assert!(e.to_string().contains("hidden must be 1 to 256"), "{e}");
    let text = file.to_json();
    let e = IndexFile::parse(&text[..text.len() / 2], path).expect_err("truncated");
    assert!(e.to_string().contains("index.json"), "{e}");
    let other = text.replace("ntnsim-learned-index", "something-else");
    let e = IndexFile::parse(&other, path).expect_err("another format");
    assert!(e.to_string().contains("this build reads"), "{e}");
}

#[test]
fn a_folder_with_index_json_is_a_policy() {
    let dir = tempfile::tempdir().expect("a folder");
    let net = EsState::new(
        &EsConfig {
            hidden: 3,
            ..EsConfig::default()
        },
        1,
    )
    .net;
    let file = IndexFile::new(net, serde_json::Value::Null);
    std::fs::write(dir.path().join("index.json"), file.to_json()).expect("written");
    let name = dir.path().display().to_string();
    let spec = PolicySpec::parse(&name).expect("a learned index folder");
    assert_eq!(spec, PolicySpec::LearnedIndex(name.clone()));
    assert_eq!(spec.name(), name);
    let cfg = small_world(5);
    spec.check_fits(&cfg).expect("fits any world");
    let mut env = Env::new(cfg).expect("a valid world");
    let mut policy = spec.build(&env).expect("builds");
    let r = run_episode(&mut env, policy.as_mut(), 1, |_, _| {}).expect("plays");
    assert!(r.mean_slot_aoi.is_finite());
    assert_eq!(policy.name(), name);
}
