//! One training episode of MADDPG / P2P-VFRL in the environment, and the held-out episodes a
//! trained policy is scored on. Files, progress bars and charts are the caller's (`ntnsim
//! train`); this is the loop itself, so that any front end trains the same bits.
//!
//! In an episode the agents explore (or, in a guided run's first `demo_episodes`, the
//! demonstrator plays with the exploration noise), every transition goes to the replay
//! buffer, and one update follows every step: of the critics alone while the demonstrator
//! plays, of every network after. When the last demonstration episode ends, the critics are
//! pretrained for `pretrain_updates` updates.

use ntnsim_engine::SeedPlan;
use ntnsim_env::{Env, EnvError};

use super::compose::Composer;
use super::config::{GuideConfig, LearnConfig};
use super::maddpg::Trainer;
use super::policy::LearnedPolicy;
use super::replay::Transition;
use crate::episode::run_episode;
use crate::{Policy, action_buffers};

/// What can stop a training episode.
#[derive(Debug, thiserror::Error)]
pub enum TrainingError {
    /// The environment refused.
    #[error(transparent)]
    Env(#[from] EnvError),
    /// A tensor operation failed.
    #[error("training failed: {0}")]
    Tensor(#[from] candle_core::Error),
}

/// What one training episode did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EpisodeOutcome {
    /// Its seed.
    pub seed: u64,
    /// Steps played.
    pub steps: u64,
    /// The sum of the shared reward.
    pub reward: f64,
    /// Mean critic loss over its updates.
    pub critic_loss: Option<f64>,
    /// Mean actor loss over its updates.
    pub actor_loss: Option<f64>,
    /// The exploration noise it was played with.
    pub noise_std: f64,
    /// Whether the demonstrator played it.
    pub demonstrated: bool,
}

/// The buffers and helpers that training episodes share.
pub struct EpisodeRunner {
    guide: Option<GuideConfig>,
    actions: Vec<Vec<f32>>,
    demo_actions: Vec<Vec<f32>>,
    next_demo_actions: Vec<Vec<f32>>,
    played: Vec<Vec<f32>>,
    /// A priority guide or a ranked decoding composes the played actions itself.
    composer: Option<Composer>,
    /// The other guides store the demonstrator's own actions beside the agents'.
    demo: Option<Box<dyn Policy>>,
}

impl EpisodeRunner {
    /// A runner for `env`'s agents, guided and decoded as `config` says.
    pub fn new(env: &Env, config: &LearnConfig) -> EpisodeRunner {
        let guide = config.guide.as_ref();
        let composer = Composer::of(guide, config.decoding);
        let demo = guide
            .filter(|_| composer.is_none())
            .map(|g| g.demonstrator.policy());
        EpisodeRunner {
            guide: guide.cloned(),
            actions: action_buffers(env),
            demo_actions: action_buffers(env),
            next_demo_actions: action_buffers(env),
            played: action_buffers(env),
            composer,
            demo,
        }
    }

    /// Trains episode `episode` (from 1) of a run whose master seed is `master_seed`.
    pub fn run(
        &mut self,
        m: &mut Trainer,
        env: &mut Env,
        episode: u64,
        master_seed: u64,
    ) -> Result<EpisodeOutcome, TrainingError> {
        let seed = SeedPlan::new(master_seed).training_episode(episode);
        env.reset(seed)?;
        let demonstrated = self
            .guide
            .as_ref()
            .is_some_and(|g| episode <= g.demo_episodes);
        if let Some(d) = self.demo.as_mut() {
            d.reset(seed);
            d.act(env, &mut self.demo_actions);
        }
        if let Some(c) = self.composer.as_mut() {
            c.reset(seed);
        }
        let mut outcome = EpisodeOutcome {
            seed,
            steps: 0,
            reward: 0.0,
            critic_loss: None,
            actor_loss: None,
            noise_std: m.noise_std,
            demonstrated,
        };
        let (mut critic, mut actor, mut updates) = (0.0, 0.0, 0u64);
        let mut obs: Vec<Vec<f32>> = env.observations().to_vec();
        while !env.is_done() {
            self.step(m, env, &obs, &mut outcome)?;
            obs.clone_from_slice(env.observations());
            // The actors learn once the demonstrator has handed over to them.
            let losses = if demonstrated {
                m.update_critics()?
            } else {
                m.update()?
            };
            if let Some(l) = losses {
                critic += l.critic;
                actor += l.actor;
                updates += 1;
            }
        }
        m.end_episode();
        if let Some(g) = self.guide.as_ref().filter(|g| g.demo_episodes == episode) {
            for _ in 0..g.pretrain_updates {
                m.update_critics()?;
            }
        }
        outcome.critic_loss = (updates > 0).then(|| critic / updates as f64);
        outcome.actor_loss = (updates > 0).then(|| actor / updates as f64);
        Ok(outcome)
    }

    /// One step: the agents' (or the demonstrator's) noisy actions, played and remembered.
    fn step(
        &mut self,
        m: &mut Trainer,
        env: &mut Env,
        obs: &[Vec<f32>],
        outcome: &mut EpisodeOutcome,
    ) -> Result<(), TrainingError> {
        let guided = self.demo.is_some();
        if outcome.demonstrated {
            m.explore_demo(&self.demo_actions, &mut self.actions);
        } else {
            let demo = guided.then_some(&self.demo_actions[..]);
            m.explore(obs, demo, &mut self.actions)?;
        }
        let step = match self.composer.as_mut() {
            Some(c) => {
                c.compose(env, &self.actions, &mut self.played);
                env.step(&self.played)?
            }
            None => env.step(&self.actions)?,
        };
        outcome.steps += 1;
        let r = step.reward;
        outcome.reward += f64::from(r);
        if let Some(d) = self.demo.as_mut() {
            if env.is_done() {
                self.next_demo_actions.clone_from_slice(&self.demo_actions);
            } else {
                d.act(env, &mut self.next_demo_actions);
            }
        }
        m.remember(&Transition {
            obs,
            actions: &self.actions,
            guide: guided.then_some(&self.demo_actions[..]),
            next_guide: guided.then_some(&self.next_demo_actions[..]),
            reward: r,
            next_obs: env.observations(),
            done: step.terminated || step.truncated,
        });
        std::mem::swap(&mut self.demo_actions, &mut self.next_demo_actions);
        Ok(())
    }
}

/// Seeds apart from the training seeds and from each other ([`SeedPlan::evaluation`],
/// [`SeedPlan::validation`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum HeldOutSeeds {
    /// The final evaluation's.
    Evaluation,
    /// Validation, for selecting the best actors during training.
    Validation,
}

impl HeldOutSeeds {
    /// The `k`-th seed of this set, for a run of master seed `master_seed`.
    pub fn seed(self, master_seed: u64, k: u64) -> u64 {
        let plan = SeedPlan::new(master_seed);
        match self {
            HeldOutSeeds::Evaluation => plan.evaluation(k),
            HeldOutSeeds::Validation => plan.validation(k),
        }
    }
}

/// The mean slot AoI of `policy` over the first `episodes` seeds of `seeds`.
pub fn evaluate(
    env: &mut Env,
    policy: &mut dyn Policy,
    master_seed: u64,
    seeds: HeldOutSeeds,
    episodes: u64,
) -> Result<f64, EnvError> {
    let mut sum = 0.0;
    for k in 0..episodes {
        let seed = seeds.seed(master_seed, k);
        sum += run_episode(env, policy, seed, |_, _| {})?.mean_slot_aoi;
    }
    Ok(sum / episodes.max(1) as f64)
}

/// The trainer's current actors as a policy (no noise).
pub fn current_policy(m: &Trainer) -> Result<LearnedPolicy, candle_core::Error> {
    let actors = m
        .learners
        .iter()
        .map(|l| l.actor.duplicate())
        .collect::<Result<Vec<_>, _>>()?;
    Ok(LearnedPolicy::new(
        actors,
        m.algorithm,
        m.config.guide.as_ref(),
        m.config.decoding,
    ))
}
