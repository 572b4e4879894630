//! A multi-step task with a known optimum, for checking MADDPG's credit assignment apart
//! from the NTN: why the paper's MLP does not learn from scratch.
//!
//! One agent walks a line: it observes `(x_t, t/T)`, plays `a ∈ [−1, 1]^(1+D)`, and only
//! the first value moves it, `x_{t+1} = clip(x_t + 0.1·a_0, −1, 1)`; the other `D` are
//! distractors, as most of the paper's 700 action values are for any one decision. The
//! reward is 0 until the last of `T` steps and `x_T` then, so every step's credit arrives
//! up to `T` steps late (γ = 0.99 discounts it by `0.99^T`). Starts are uniform in
//! `[−1, 0]`; the optimum is `a_0 = 1` throughout, which reaches `x_T = 1` from any start
//! in at most 20 steps, so a policy's score — its mean `x_T` without noise — is 1 at best and
//! about `−0.5` for one that stands still.

use ntnsim_engine::RandomStreams;
use rand::RngExt;

use super::config::{Algorithm, LearnConfig};
use super::maddpg::Trainer;
use super::replay::Transition;

/// The task's shape.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Chain {
    /// Steps per episode, `T`.
    pub steps: usize,
    /// Action values that do nothing, `D`.
    pub distractors: usize,
}

/// How a training on the chain went.
#[derive(Debug, Clone, PartialEq)]
pub struct ChainOutcome {
    /// The deterministic policy's mean `x_T` over the evaluation starts, before training.
    pub before: f64,
    /// The same after every episode (the learning curve).
    pub after: Vec<f64>,
}

impl Chain {
    /// One episode from `start`; explores and learns when `learn`, else plays the actors'
    /// deterministic actions. Returns `x_T`.
    fn episode(&self, m: &mut Trainer, start: f32, learn: bool) -> candle_core::Result<f64> {
        let mut x = start;
        let mut a = vec![vec![0.0f32; 1 + self.distractors]];
        for t in 0..self.steps {
            let obs = [vec![x, t as f32 / self.steps as f32]];
            if learn {
                m.explore(&obs, None, &mut a)?;
            } else {
                m.act(&obs, None, &mut a)?;
            }
            x = (x + 0.1 * a[0][0]).clamp(-1.0, 1.0);
            if learn {
                let last = t + 1 == self.steps;
                let next = [vec![x, (t + 1) as f32 / self.steps as f32]];
                m.remember(&Transition {
                    obs: &obs,
                    actions: &a,
                    guide: None,
                    next_guide: None,
                    reward: if last { x } else { 0.0 },
                    next_obs: &next,
                    done: last,
                });
                m.update()?;
            }
        }
        Ok(f64::from(x))
    }

    /// The mean `x_T` of the deterministic policy over 10 fixed starts spread over `[−1, 0]`.
    fn score(&self, m: &mut Trainer) -> candle_core::Result<f64> {
        let mut sum = 0.0;
        for k in 0..10 {
            sum += self.episode(m, -(k as f32) / 9.0, false)?;
        }
        Ok(sum / 10.0)
    }

    /// Trains MADDPG with `config` for `episodes` episodes from seed `seed`.
    pub fn train(
        &self,
        config: LearnConfig,
        episodes: usize,
        seed: u64,
    ) -> candle_core::Result<ChainOutcome> {
        let mut m = Trainer::new(
            Algorithm::Maddpg,
            config,
            &[2],
            &[1 + self.distractors],
            seed,
        )?;
        let mut starts = RandomStreams::new(seed).stream("starts");
        let before = self.score(&mut m)?;
        let mut after = Vec::with_capacity(episodes);
        for _ in 0..episodes {
            let start = -starts.random::<f32>();
            self.episode(&mut m, start, true)?;
            m.end_episode();
            after.push(self.score(&mut m)?);
        }
        Ok(ChainOutcome { before, after })
    }
}
