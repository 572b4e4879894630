//! MADDPG learns a trivially learnable task, and does so bit for bit reproducibly.

use ntnsim_agents::learned::config::{Algorithm, GuideConfig, GuideMode, LearnConfig};
use ntnsim_agents::learned::guide::compose_residual;
use ntnsim_agents::learned::maddpg::Trainer;
use ntnsim_agents::learned::replay::Transition;
use ntnsim_engine::RandomStreams;

use rand::RngExt;

/// A one-step task: observe x ∈ [−1, 1]², act a, reward −(a − x₀)². The best action is x₀.
fn train(seed: u64, updates: usize) -> (Trainer, f64, f64) {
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
    let mut m = Trainer::new(Algorithm::Maddpg, config, &[2], &[1], seed).unwrap();
    let mut rng = RandomStreams::new(seed).stream("task");
    let (before, after) = one_step_task(&mut m, &mut rng, updates, false, |x| x[0]);
    (m, before, after)
}

/// The demonstrator of the guided one-step task: `−0.8·x₀`, which the reward does not prefer.
fn demonstrated(x: &[f32]) -> f32 {
    -0.8 * x[0]
}

/// Plays the one-step task `updates` times (observe x ∈ [−1, 1]², act a, reward −(a − x₀)²,
/// with the [`demonstrated`] actions stored when `guided`), updating after each; returns the
/// deterministic actions' mean squared distance to `want(x)` before and after.
fn one_step_task(
    m: &mut Trainer,
    rng: &mut ntnsim_engine::StreamRng,
    updates: usize,
    guided: bool,
    want: fn(&[f32]) -> f32,
) -> (f64, f64) {
    let draw = |rng: &mut ntnsim_engine::StreamRng| -> Vec<f32> {
        (0..2).map(|_| rng.random::<f32>() * 2.0 - 1.0).collect()
    };
    let error = |m: &Trainer, rng: &mut ntnsim_engine::StreamRng| {
        let mut total = 0.0;
        for _ in 0..200 {
            let x = draw(rng);
            let mut a = vec![vec![0.0]];
            m.act(std::slice::from_ref(&x), None, &mut a).unwrap();
            total += f64::from((a[0][0] - want(&x)).powi(2));
        }
        total / 200.0
    };
    let before = error(m, rng);
    let mut actions = vec![vec![0.0f32]];
    for _ in 0..updates {
        let x = draw(rng);
        let demo = [vec![demonstrated(&x)]];
        let guide = guided.then_some(&demo[..]);
        m.explore(std::slice::from_ref(&x), guide, &mut actions)
            .unwrap();
        let reward = -(actions[0][0] - x[0]).powi(2);
        let next = std::slice::from_ref(&x);
        m.remember(&Transition {
            obs: next,
            actions: &actions,
            guide,
            next_guide: guide,
            reward,
            next_obs: next,
            done: true,
        });
        m.update().unwrap();
    }
    (before, error(m, rng))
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
    let bits = |m: &Trainer| -> Vec<u32> {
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
    // Optimisers keep their own step counts, which critic-only updates set apart.
    let mut m = m;
    m.update_critics().unwrap();
    checkpoint::save(&dir, &m, "digest", 6, 3).unwrap();
    let back = checkpoint::load(&dir).unwrap().trainer().unwrap();
    for (a, b) in m.learners.iter().zip(&back.learners) {
        assert_eq!(a.actor_opt.steps() + 1, a.critic_opt.steps());
        assert_eq!(a.actor_opt.steps(), b.actor_opt.steps());
        assert_eq!(a.critic_opt.steps(), b.critic_opt.steps());
    }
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

/// A small world for the guided-policy tests: 6 users, 2 UAVs, 4 subchannels, 20 slots.
fn small_env() -> ntnsim_env::Env {
    let mut cfg = ntnsim_models::world::WorldConfig::default();
    cfg.users.count = 6;
    cfg.radio.subchannels = 4;
    cfg.horizon_slots = 20;
    ntnsim_env::Env::new(cfg).unwrap()
}

fn residual_guide(scale: f64) -> GuideConfig {
    GuideConfig {
        mode: GuideMode::Residual,
        residual_scale: scale,
        ..GuideConfig::default()
    }
}

#[test]
fn a_residual_policy_without_correction_is_its_demonstrator() {
    // A full correction up (+1 at scale 0.5) moves every decoded share and power half way to
    // 1, which is a different run.
    crate::common::zero_correction_plays_greedy(
        &mut small_env(),
        &residual_guide(0.5),
        "maddpg+greedy",
    );
}

#[test]
fn the_residual_correction_keeps_the_demonstrators_binary_choices_and_given_shares() {
    // Every value a demonstrator may give, corrections across (−1, 1) (a tanh output never
    // reaches ±1), scales up to 1/2.
    let demo: Vec<f32> = (0..=40).map(|k| -1.0 + k as f32 / 20.0).collect();
    for scale in [0.1, 0.3, 0.5] {
        for k in 0..=40 {
            let r = (-1.0 + k as f32 / 20.0) * 0.9999;
            let mut played = vec![r; demo.len()];
            compose_residual(&demo, scale, &mut played);
            for (&d, &p) in demo.iter().zip(&played) {
                assert!((-1.0..=1.0).contains(&p));
                // A binary choice, which the demonstrator gives as ±1, stays.
                if d.abs() == 1.0 {
                    assert_eq!(
                        d >= 0.0,
                        p >= 0.0,
                        "demo {d}, correction {r}, scale {scale}"
                    );
                }
                // The decoded share moves a fraction scale·r of the way toward 1 or 0: it
                // stays within [0, 1], and a positive share stays positive.
                let (ds, ps) = ((d + 1.0) / 2.0, (p + 1.0) / 2.0);
                let t = scale as f32 * r;
                let want = if t >= 0.0 {
                    ds + t * (1.0 - ds)
                } else {
                    ds * (1.0 + t)
                };
                assert!((ps - want).abs() < 1e-5, "{ds} → {ps}, want {want}");
                assert!(ds == 0.0 || ps > 0.0);
            }
        }
    }
}

#[test]
fn guided_cloning_imitates_the_demonstrator() {
    // The one-step task of the learning test, with a demonstrator that plays a = −0.8·x₀:
    // with λ = 0 the actor's loss is pure cloning, so its action must approach −0.8·x₀
    // whatever the critic says (the reward prefers +x₀).
    let config = LearnConfig {
        actor_hidden: vec![32],
        critic_hidden: vec![32],
        actor_lr: 3e-3,
        critic_lr: 3e-3,
        batch: 32,
        warmup: 32,
        guide: Some(GuideConfig {
            mode: GuideMode::Clone,
            q_weight: 0.0,
            ..GuideConfig::default()
        }),
        ..LearnConfig::default()
    };
    let mut m = Trainer::new(Algorithm::Maddpg, config, &[2], &[1], 5).unwrap();
    let mut rng = RandomStreams::new(6).stream("task");
    let (before, after) = one_step_task(&mut m, &mut rng, 1_500, true, demonstrated);
    assert!(
        after < 0.02 && after < before / 4.0,
        "before {before}, after {after}"
    );
}
