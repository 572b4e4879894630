//! The learners' arithmetic, checked by hand: the residual composition in both forms, critic-
//! only updates, the TD target, the soft update, P2P-VFRL's averaging weights, Adam's first
//! step.

use candle_core::{Device, Tensor};
use ntnsim_agents::learned::adam::Adam;
use ntnsim_agents::learned::config::{Algorithm, GuideConfig, LearnConfig};
use ntnsim_agents::learned::guide::{compose_residual, compose_residual_tensor};
use ntnsim_agents::learned::maddpg::{Trainer, td_target};
use ntnsim_agents::learned::nets::Mlp;
use ntnsim_agents::learned::replay::Transition;
use ntnsim_engine::RandomStreams;
use rand::RngExt;

#[test]
fn the_batched_residual_equals_the_per_step_one() {
    let mut rng = RandomStreams::new(2).stream("values");
    let mut draw =
        |n: usize| -> Vec<f32> { (0..n).map(|_| rng.random::<f32>() * 2.0 - 1.0).collect() };
    let (raw, demo) = (draw(30), draw(30));
    let played = compose_residual_tensor(
        &Tensor::from_vec(demo.clone(), (10, 3), &Device::Cpu).unwrap(),
        0.5,
        &Tensor::from_vec(raw.clone(), (10, 3), &Device::Cpu).unwrap(),
    )
    .unwrap()
    .flatten_all()
    .unwrap()
    .to_vec1::<f32>()
    .unwrap();
    let mut want = raw;
    compose_residual(&demo, 0.5, &mut want);
    for (p, w) in played.iter().zip(&want) {
        assert!((p - w).abs() < 1e-6, "{p} vs {w}");
    }
}

#[test]
fn critic_only_updates_leave_the_actors_alone() {
    let config = LearnConfig {
        actor_hidden: vec![4],
        critic_hidden: vec![4],
        batch: 4,
        warmup: 4,
        guide: Some(GuideConfig::default()),
        ..LearnConfig::default()
    };
    let mut m = Trainer::new(Algorithm::Maddpg, config, &[2], &[3], 1).unwrap();
    let mut rng = RandomStreams::new(2).stream("values");
    let mut draw = |n: usize| -> Vec<Vec<f32>> {
        vec![(0..n).map(|_| rng.random::<f32>() * 2.0 - 1.0).collect()]
    };
    for _ in 0..8 {
        let (o, a, g, o2, g2) = (draw(2), draw(3), draw(3), draw(2), draw(3));
        m.remember(&Transition {
            obs: &o,
            actions: &a,
            guide: Some(&g),
            next_guide: Some(&g2),
            reward: -1.0,
            next_obs: &o2,
            done: false,
        });
    }
    let actor = |m: &Trainer| m.learners[0].actor.flat_values().unwrap();
    let critic = |m: &Trainer| m.learners[0].critic.flat_values().unwrap();
    let (a0, c0) = (actor(&m), critic(&m));
    m.update_critics().unwrap();
    assert_eq!(actor(&m), a0);
    assert_ne!(critic(&m), c0);
    m.update().unwrap();
    assert_ne!(
        actor(&m),
        a0,
        "a full update moves the (zero-initialised) residual actor"
    );
}

#[test]
fn td_target_by_hand() {
    // r = (1, −2), Q' = (4, 10), γ = 0.5, done = (0, 1):
    // y = (1 + 0.5·4·1, −2 + 0.5·10·0) = (3, −2).
    assert_eq!(td_target(1.0, 4.0, 1.0, 0.5), 3.0);
    assert_eq!(td_target(-2.0, 10.0, 0.0, 0.5), -2.0);
}

#[test]
fn soft_update_by_hand() {
    let mut rng = RandomStreams::new(1).stream("init");
    let target = Mlp::new(&[2, 3, 1], false, &mut rng).unwrap();
    let source = Mlp::new(&[2, 3, 1], false, &mut rng).unwrap();
    let (t0, s0) = (target.flat_values().unwrap(), source.flat_values().unwrap());
    target.soft_update_from(&source, 0.25).unwrap();
    // Each value: 0.25·s + 0.75·t.
    for ((after, t), s) in target.flat_values().unwrap().iter().zip(&t0).zip(&s0) {
        assert!((after - (0.25 * s + 0.75 * t)).abs() < 1e-6);
    }
}

#[test]
fn peer_averaging_weights_by_hand() {
    // Two UAV-like agents (obs 4, act 2) and a HAP-like one (obs 6, act 3), hidden (5, 5):
    // the middle layer 5→5 has one shape for all three, so it becomes the mean of three
    // (ω_i = ω' = 1/3); the outer layers are shared by the two UAVs only (1/2 each); the
    // HAP's outer layers stay its own.
    let config = LearnConfig {
        actor_hidden: vec![5, 5],
        critic_hidden: vec![4],
        ..LearnConfig::default()
    };
    let m = Trainer::new(Algorithm::Vfrl, config, &[4, 4, 6], &[2, 2, 3], 3).unwrap();
    // Every actor's variables, each flattened.
    let values = |m: &Trainer| -> Vec<Vec<Vec<f32>>> {
        m.learners
            .iter()
            .map(|l| {
                l.actor
                    .vars()
                    .iter()
                    .map(|v| {
                        v.as_tensor()
                            .flatten_all()
                            .unwrap()
                            .to_vec1::<f32>()
                            .unwrap()
                    })
                    .collect()
            })
            .collect()
    };
    let before = values(&m);
    m.average_actors().unwrap();
    let after = values(&m);
    // Variable 2 is the middle layer's weight.
    for k in 0..25 {
        let mean = (before[0][2][k] + before[1][2][k] + before[2][2][k]) / 3.0;
        for agent in &after {
            assert!((agent[2][k] - mean).abs() < 1e-6);
        }
    }
    // Variable 0 is the first layer's weight: the UAVs share it, the HAP keeps its own.
    for k in 0..20 {
        let mean = (before[0][0][k] + before[1][0][k]) / 2.0;
        assert!((after[0][0][k] - mean).abs() < 1e-6 && (after[1][0][k] - mean).abs() < 1e-6);
    }
    assert_eq!(after[2][0], before[2][0]);
}

#[test]
fn adam_first_step_by_hand() {
    // g = 2, lr = 0.1: m = 0.2, v = 0.004; step size 0.1·√(1 − 0.999)/(1 − 0.9) = 0.0316228;
    // Δ = 0.0316228 · 0.2 / √0.004 = 0.1: Adam's first step moves by the learning rate.
    let w = candle_core::Var::from_tensor(&Tensor::new(&[1.0f32], &Device::Cpu).unwrap()).unwrap();
    let loss = (w.as_tensor() * 2.0).unwrap().sum_all().unwrap();
    let grads = loss.backward().unwrap();
    let mut adam = Adam::new(0.1);
    adam.step(&[&w], &grads).unwrap();
    let v = w.as_tensor().to_vec1::<f32>().unwrap()[0];
    assert!((v - 0.9).abs() < 1e-6, "{v}");
}
