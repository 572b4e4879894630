//! The hand-written MLP passes (`learned::dense`) and the update on them: a layer's gradients
//! by hand, every gradient against candle's autograd on a deeper network, and whole MADDPG /
//! P2P-VFRL updates against the autograd update from the same start.

use crate::learned::config::{Algorithm, GuideConfig, GuideMode, LearnConfig};
use crate::learned::dense::{DensePass, InputColumns};
use crate::learned::maddpg::Trainer;
use crate::learned::nets::Mlp;
use crate::learned::replay::Transition;
use candle_core::{Device, Tensor};
use ntnsim_engine::RandomStreams;
use rand::RngExt;

fn tensor(v: &[f32], rows: usize, cols: usize) -> Tensor {
    Tensor::from_vec(v.to_vec(), (rows, cols), &Device::Cpu).unwrap()
}

fn values(t: &Tensor) -> Vec<f32> {
    t.flatten_all().unwrap().to_vec1::<f32>().unwrap()
}

fn close(a: &[f32], b: &[f32], tol: f32, what: &str) {
    assert_eq!(a.len(), b.len(), "{what}: lengths");
    for (k, (x, y)) in a.iter().zip(b).enumerate() {
        assert!(
            (x - y).abs() <= tol * (1.0 + y.abs()),
            "{what}[{k}]: {x} vs {y}"
        );
    }
}

#[test]
fn one_linear_layer_by_hand() {
    // x = [[1, 2], [3, −1]], W = [[0.5, −1]], b = [0.25]:
    // out = [1·0.5 + 2·(−1) + 0.25, 3·0.5 + (−1)(−1) + 0.25] = [−1.25, 2.75].
    // With ∂L/∂out = [1, 2]: ∂L/∂W = [1·1 + 2·3, 1·2 + 2·(−1)] = [7, 0], ∂L/∂b = 1 + 2 = 3,
    // ∂L/∂x = ∂L/∂out · W = [[0.5, −1], [1, −2]] (column 1 alone: [−1, −2]).
    let mlp = Mlp::from_tensors(
        vec![(
            tensor(&[0.5, -1.0], 1, 2),
            Tensor::new(&[0.25f32], &Device::Cpu).unwrap(),
        )],
        false,
    )
    .unwrap();
    let x = [1.0, 2.0, 3.0, -1.0];
    let mut pass = DensePass::default();
    assert_eq!(pass.forward(&mlp, &x, 2).unwrap(), &[-1.25, 2.75]);
    let mut d_x = Vec::new();
    let columns = InputColumns {
        start: 1,
        width: 1,
        out: &mut d_x,
    };
    pass.backward(&mlp, &x, &[1.0, 2.0], true, Some(columns))
        .unwrap();
    assert_eq!(pass.grads(), &[vec![7.0, 0.0], vec![3.0]]);
    assert_eq!(d_x, vec![-1.0, -2.0]);
}

#[test]
fn every_gradient_matches_autograd() {
    for tanh_output in [false, true] {
        let mut rng = RandomStreams::new(5).stream("init");
        let mlp = Mlp::new(&[7, 6, 5, 3], tanh_output, &mut rng).unwrap();
        let rows = 4;
        let x: Vec<f32> = (0..rows * 7)
            .map(|_| rng.random::<f32>() * 2.0 - 1.0)
            .collect();
        let g: Vec<f32> = (0..rows * 3)
            .map(|_| rng.random::<f32>() * 2.0 - 1.0)
            .collect();
        // L = Σ out ⊙ g, so ∂L/∂out = g.
        let x_var = candle_core::Var::from_tensor(&tensor(&x, rows, 7)).unwrap();
        let out = mlp.forward(x_var.as_tensor()).unwrap();
        let loss = (&out * tensor(&g, rows, 3)).unwrap().sum_all().unwrap();
        let grads = loss.backward().unwrap();
        let mut pass = DensePass::default();
        close(
            pass.forward(&mlp, &x, rows).unwrap(),
            &values(&out),
            1e-6,
            "output",
        );
        let mut d_x = Vec::new();
        let columns = InputColumns {
            start: 2,
            width: 3,
            out: &mut d_x,
        };
        pass.backward(&mlp, &x, &g, true, Some(columns)).unwrap();
        for (k, v) in mlp.vars().iter().enumerate() {
            let want = values(grads.get(v.as_tensor()).unwrap());
            close(&pass.grads()[k], &want, 1e-5, &format!("variable {k}"));
        }
        let full = values(grads.get(x_var.as_tensor()).unwrap());
        let want: Vec<f32> = full.chunks(7).flat_map(|r| r[2..5].to_vec()).collect();
        close(&d_x, &want, 1e-5, "input columns");
    }
}

#[test]
fn a_pass_refuses_inputs_of_the_wrong_size() {
    let mut rng = RandomStreams::new(5).stream("init");
    let mlp = Mlp::new(&[3, 2], false, &mut rng).unwrap();
    let mut pass = DensePass::default();
    assert!(pass.forward(&mlp, &[0.0; 5], 2).is_err());
    assert!(
        pass.backward(&mlp, &[0.0; 6], &[0.0; 4], true, None)
            .is_err()
    );
    pass.forward(&mlp, &[0.0; 6], 2).unwrap();
    let mut d_x = Vec::new();
    let beyond = InputColumns {
        start: 2,
        width: 2,
        out: &mut d_x,
    };
    assert!(
        pass.backward(&mlp, &[0.0; 6], &[0.0; 4], false, Some(beyond))
            .is_err()
    );
}

/// A trainer of three agents of different sizes with 40 random transitions stored (with
/// demonstrations, under a guide).
fn trainer(
    algorithm: Algorithm,
    actor_every: u64,
    guide: Option<GuideMode>,
    autograd: bool,
) -> Trainer {
    let config = LearnConfig {
        guide: guide.map(|mode| GuideConfig {
            mode,
            ..GuideConfig::default()
        }),
        actor_hidden: vec![8, 6],
        critic_hidden: vec![9, 5],
        batch: 16,
        warmup: 16,
        actor_every,
        fl_every: 2,
        target_every: 1,
        ..LearnConfig::default()
    };
    let (obs, act) = ([5, 5, 4], [3, 3, 2]);
    let mut m = Trainer::new(algorithm, config, &obs, &act, 9).unwrap();
    m.use_autograd(autograd);
    let mut rng = RandomStreams::new(3).stream("values");
    let mut draw = |sizes: &[usize]| -> Vec<Vec<f32>> {
        sizes
            .iter()
            .map(|&n| (0..n).map(|_| rng.random::<f32>() * 2.0 - 1.0).collect())
            .collect()
    };
    for k in 0..40 {
        let (o, a, o2) = (draw(&obs), draw(&act), draw(&obs));
        let (g, g2) = (draw(&act), draw(&act));
        m.remember(&Transition {
            obs: &o,
            actions: &a,
            guide: guide.map(|_| g.as_slice()),
            next_guide: guide.map(|_| g2.as_slice()),
            reward: -(k as f32) / 10.0,
            next_obs: &o2,
            done: k % 7 == 6,
        });
    }
    m
}

#[test]
fn the_dense_update_is_the_autograd_update() {
    let cases = [
        (Algorithm::Maddpg, 1, None),
        (Algorithm::Vfrl, 2, None),
        // The guides whose losses the dense update writes out by hand.
        (Algorithm::Maddpg, 1, Some(GuideMode::Clone)),
        (Algorithm::Maddpg, 1, Some(GuideMode::Priority)),
    ];
    for (algorithm, actor_every, guide) in cases {
        let (mut dense, mut reference) = (
            trainer(algorithm, actor_every, guide, false),
            trainer(algorithm, actor_every, guide, true),
        );
        // The two trainers take the two paths, or the comparison compares autograd with itself.
        assert!(dense.dense_update_applies(), "{algorithm:?} {guide:?}");
        assert!(!reference.dense_update_applies());
        for step in 0..4 {
            let a = dense.update().unwrap().unwrap();
            let b = reference.update().unwrap().unwrap();
            let what = format!("{algorithm:?} {guide:?} update {step}");
            assert!(
                (a.critic - b.critic).abs() <= 1e-5 * (1.0 + b.critic.abs()),
                "{what}"
            );
            assert!(
                (a.actor - b.actor).abs() <= 1e-5 * (1.0 + b.actor.abs()),
                "{what}"
            );
        }
        for (i, (d, r)) in dense.learners.iter().zip(&reference.learners).enumerate() {
            let nets = [
                (&d.actor, &r.actor),
                (&d.critic, &r.critic),
                (&d.target_actor, &r.target_actor),
                (&d.target_critic, &r.target_critic),
            ];
            for (k, (x, y)) in nets.into_iter().enumerate() {
                let (x, y) = (x.flat_values().unwrap(), y.flat_values().unwrap());
                close(
                    &x,
                    &y,
                    1e-4,
                    &format!("{algorithm:?} agent {i} network {k}"),
                );
            }
        }
        // The actors moved: the comparison is not of untouched weights.
        let fresh = trainer(algorithm, actor_every, guide, false);
        assert_ne!(
            dense.learners[0].actor.flat_values().unwrap(),
            fresh.learners[0].actor.flat_values().unwrap()
        );
    }
}

#[test]
fn a_residual_guide_stays_on_autograd() {
    // Its played action composes the actor's with the demonstrator's, which the dense passes
    // do not differentiate: the update is autograd's, bit for bit, whichever is asked.
    let guide = Some(GuideMode::Residual);
    let (mut a, mut b) = (
        trainer(Algorithm::Maddpg, 1, guide, false),
        trainer(Algorithm::Maddpg, 1, guide, true),
    );
    assert!(!a.dense_update_applies());
    for _ in 0..3 {
        assert_eq!(a.update().unwrap(), b.update().unwrap());
    }
    for (x, y) in a.learners.iter().zip(&b.learners) {
        assert_eq!(
            x.actor.flat_values().unwrap(),
            y.actor.flat_values().unwrap()
        );
        assert_eq!(
            x.critic.flat_values().unwrap(),
            y.critic.flat_values().unwrap()
        );
    }
}
