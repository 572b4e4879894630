//! MADDPG learns a trivially learnable task, and does so bit for bit reproducibly.

use ntnsim_agents::learned::maddpg::{Algorithm, LearnConfig, Maddpg};
use ntnsim_engine::RandomStreams;
use rand::RngExt;

/// A one-step task: observe x ∈ [−1, 1]², act a, reward −(a − x₀)². The best action is x₀.
fn train(seed: u64, updates: usize) -> (Maddpg, f64, f64) {
    let config = LearnConfig {
        actor_hidden: vec![32, 32],
        critic_hidden: vec![32, 32],
        actor_lr: 3e-3,
        critic_lr: 3e-3,
        tau: 0.05,
        batch: 32,
        warmup: 64,
        noise_std: 0.5,
        reward_scale: 1.0,
        ..LearnConfig::default()
    };
    let mut m = Maddpg::new(Algorithm::Maddpg, config, &[2], &[1], seed).unwrap();
    let mut rng = RandomStreams::new(seed).stream("task");
    let error = |m: &Maddpg, rng: &mut ntnsim_engine::StreamRng| {
        let mut total = 0.0;
        for _ in 0..200 {
            let x = vec![
                rng.random::<f32>() * 2.0 - 1.0,
                rng.random::<f32>() * 2.0 - 1.0,
            ];
            let mut a = vec![vec![0.0]];
            m.act(std::slice::from_ref(&x), &mut a).unwrap();
            total += f64::from((a[0][0] - x[0]).powi(2));
        }
        total / 200.0
    };
    let before = error(&m, &mut rng);
    let mut actions = vec![vec![0.0f32]];
    for _ in 0..updates {
        let x = vec![
            rng.random::<f32>() * 2.0 - 1.0,
            rng.random::<f32>() * 2.0 - 1.0,
        ];
        m.explore(std::slice::from_ref(&x), &mut actions).unwrap();
        let reward = -(actions[0][0] - x[0]).powi(2);
        let next = std::slice::from_ref(&x);
        m.remember(next, &actions, reward, next, true);
        m.update().unwrap();
    }
    let after = error(&m, &mut rng);
    (m, before, after)
}

#[test]
fn maddpg_learns_a_trivial_task_markedly() {
    let (_, before, after) = train(1, 1500);
    // An untrained actor is off by about the spread of x₀ (mean square ≈ 1/3 + its bias);
    // a trained one must be several times closer.
    assert!(
        after < before / 4.0,
        "mean squared error {before:.4} → {after:.4}"
    );
    assert!(after < 0.05, "mean squared error after training {after:.4}");
}

#[test]
fn the_same_seed_gives_the_same_weights_bit_for_bit() {
    let (a, _, _) = train(7, 300);
    let (b, _, _) = train(7, 300);
    let (c, _, _) = train(8, 300);
    let bits = |m: &Maddpg| -> Vec<u32> {
        m.learners[0]
            .actor
            .flat_values()
            .unwrap()
            .iter()
            .map(|v| v.to_bits())
            .collect()
    };
    let (wa, wb, wc) = (bits(&a), bits(&b), bits(&c));
    assert_eq!(wa, wb);
    assert_ne!(wa, wc);
}

#[test]
fn a_checkpoint_round_trips_bit_for_bit() {
    use ntnsim_agents::learned::checkpoint;
    let (m, _, _) = train(3, 200);
    let dir = std::env::temp_dir().join(format!("ntnsim-ckpt-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    checkpoint::save(&dir, &m, "digest", 5, 3).unwrap();
    let loaded = checkpoint::load(&dir).unwrap();
    assert_eq!(loaded.meta.episode, 5);
    let back = loaded.trainer().unwrap();
    for (a, b) in m.learners.iter().zip(&back.learners) {
        for (x, y) in [
            (&a.actor, &b.actor),
            (&a.critic, &b.critic),
            (&a.target_actor, &b.target_actor),
            (&a.target_critic, &b.target_critic),
        ] {
            let xs: Vec<u32> = x
                .flat_values()
                .unwrap()
                .iter()
                .map(|v| v.to_bits())
                .collect();
            let ys: Vec<u32> = y
                .flat_values()
                .unwrap()
                .iter()
                .map(|v| v.to_bits())
                .collect();
            assert_eq!(xs, ys);
        }
        assert_eq!(a.actor_opt.state().1, b.actor_opt.state().1);
        assert_eq!(a.critic_opt.state().2, b.critic_opt.state().2);
    }
    assert_eq!(back.updates, m.updates);
    assert_eq!(back.replay_rng.get_word_pos(), m.replay_rng.get_word_pos());
    // A truncated weights file is an error naming the file, not a panic.
    let weights = dir.join(checkpoint::WEIGHTS_FILE);
    let bytes = std::fs::read(&weights).unwrap();
    std::fs::write(&weights, &bytes[..bytes.len() / 2]).unwrap();
    let e = checkpoint::load(&dir)
        .err()
        .expect("a truncated file must not load")
        .to_string();
    assert!(
        e.contains("weights.safetensors: not a valid checkpoint file"),
        "{e}"
    );
    // A corrupt metadata file too.
    std::fs::write(dir.join(checkpoint::META_FILE), "{ not json").unwrap();
    let e = checkpoint::load(&dir)
        .err()
        .expect("corrupt metadata must not load")
        .to_string();
    assert!(
        e.contains("checkpoint.json: not a valid checkpoint file"),
        "{e}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}
