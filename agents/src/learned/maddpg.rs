//! MADDPG (Lowe et al. 2017) and P2P-VFRL (the paper's Algorithm 1) for the NTN agents.
//!
//! Each agent `i` has an actor `μ_i(o_i)` (decentralised: its own observation) and a critic
//! `Q_i(o_1..o_N, a_1..a_N)` (centralised), with target copies. One update samples a
//! mini-batch from the shared replay buffer and, for every agent:
//! - critic: `y = r + γ (1 − d) Q'_i(o', μ'_1(o'_1), …, μ'_N(o'_N))`, loss `mean((Q_i − y)²)`;
//! - actor: loss `−mean Q_i(o, a_1, …, μ_i(o_i), …, a_N)` (the others' actions as stored);
//! - every `T_up` updates the targets move `θ' ← τθ + (1 − τ)θ'`.
//!
//! [`Trainer`] trains both algorithms (hence not named after one): P2P-VFRL is MADDPG plus the
//! peer averaging of the actors every `T_FL` updates ([`super::vfrl`]).
//!
//! Randomness: weights from `"init"`, mini-batches from `"replay"`, exploration noise from
//! `"exploration"`, all substreams of the run's seed, so training is bit-for-bit repeatable.

use candle_core::{Device, Result, Tensor};
use ntnsim_engine::{RandomStreams, StreamRng};
use rand::RngExt;
use rand_distr::{Distribution, StandardNormal};
use serde::Serialize;

use ntnsim_env::NetworkSize;

use super::adam::Adam;
use super::architecture::{Net, NetShape};
use super::config::{Algorithm, GuideConfig, GuideMode, LearnConfig};
use super::dense::DenseScratch;
use super::guide::{compose_residual, compose_residual_tensor};
use super::replay::{Batch, Replay, Transition};
use super::shared::Role;
/// One agent's networks and optimisers.
pub struct Learner {
    /// The actor.
    pub actor: Net,
    /// The critic.
    pub critic: Net,
    /// The target actor.
    pub target_actor: Net,
    /// The target critic.
    pub target_critic: Net,
    /// The actor's optimiser.
    pub actor_opt: Adam,
    /// The critic's optimiser.
    pub critic_opt: Adam,
}

/// Every agent's learner, the replay buffer and the random streams of a training run.
pub struct Trainer {
    /// The algorithm.
    pub algorithm: Algorithm,
    /// The hyperparameters.
    pub config: LearnConfig,
    /// One learner per agent.
    pub learners: Vec<Learner>,
    /// The replay buffer.
    pub replay: Replay,
    /// The mini-batch stream.
    pub replay_rng: StreamRng,
    /// The exploration stream.
    pub noise_rng: StreamRng,
    /// The current exploration noise.
    pub noise_std: f64,
    /// Updates done.
    pub updates: u64,
    /// Observation size of each agent.
    pub obs_sizes: Vec<usize>,
    /// Action size of each agent.
    pub act_sizes: Vec<usize>,
    /// The network size (users, UAVs, …) the agents were built for; shared networks need it.
    pub size: Option<NetworkSize>,
    /// The buffers of the update on hand-written passes, kept between updates.
    pub(crate) dense: DenseScratch,
    /// Whether every update runs on candle's autograd, MLPs included (the reference the
    /// hand-written passes are checked and timed against).
    pub(crate) autograd_only: bool,
}

/// The losses of one update, averaged over agents.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct Losses {
    /// Critic loss.
    pub critic: f64,
    /// Actor loss.
    pub actor: f64,
}

/// The critic's target `y = r + γ (1 − d) Q'` of one transition (`not_done` = 1 − d); no
/// gradient flows into it. Rounded as candle rounded the batch form the update used before:
/// `γ·Q'` in `f32` as candle's affine map computes it (`x·γ + 0`, whose `+ 0` turns `−0` into
/// `+0`), then the product, then the sum.
pub fn td_target(reward: f32, q_next: f32, not_done: f32, gamma: f64) -> f32 {
    #[allow(clippy::suboptimal_flops)]
    let discounted = q_next * gamma as f32 + 0.0;
    reward + discounted * not_done
}

/// The shape of agent `i`'s actor (observation `obs`, action `act` values).
pub(crate) fn actor_shape(
    config: &LearnConfig,
    size: Option<NetworkSize>,
    i: usize,
    obs: usize,
    act: usize,
) -> NetShape<'_> {
    let role = size.map(|s| (if i < s.uavs { Role::Uav(i) } else { Role::Hap }, s));
    NetShape {
        architecture: &config.architecture,
        hidden: &config.actor_hidden,
        input: obs,
        output: act,
        tanh_output: true,
        shared: role,
    }
}

impl Trainer {
    /// Learners for agents with the given observation and action sizes, seeded with `seed`
    /// (the paper's MLPs; [`Trainer::for_size`] builds any architecture).
    pub fn new(
        algorithm: Algorithm,
        config: LearnConfig,
        obs_sizes: &[usize],
        act_sizes: &[usize],
        seed: u64,
    ) -> Result<Trainer> {
        Trainer::for_size(algorithm, config, None, obs_sizes, act_sizes, seed)
    }

    /// Learners for the agents of a network of `size` (which a shared architecture needs).
    pub fn for_size(
        algorithm: Algorithm,
        config: LearnConfig,
        size: Option<NetworkSize>,
        obs_sizes: &[usize],
        act_sizes: &[usize],
        seed: u64,
    ) -> Result<Trainer> {
        let streams = RandomStreams::new(seed);
        let mut init = streams.stream("init");
        let joint = obs_sizes.iter().sum::<usize>() + act_sizes.iter().sum::<usize>();
        let mut learners = Vec::with_capacity(obs_sizes.len());
        for (i, (&o, &a)) in obs_sizes.iter().zip(act_sizes).enumerate() {
            let actor = Net::new(actor_shape(&config, size, i, o, a), &mut init)?;
            if config.guide.as_ref().is_some_and(|g| g.mode.corrects()) {
                // A residual actor starts with no correction: it plays the demonstrator.
                actor.zero_output_layer()?;
            }
            let critic_shape = NetShape {
                architecture: &config.architecture,
                hidden: &config.critic_hidden,
                input: joint,
                output: 1,
                tanh_output: false,
                shared: size.map(|s| (Role::Critic, s)),
            };
            let critic = Net::new(critic_shape, &mut init)?;
            let mut critic_opt = Adam::new(config.critic_lr);
            // A search steps the actors along its estimate, unclipped, at its own rate.
            let mut actor_opt = match algorithm {
                Algorithm::Search => Adam::new(config.search.learning_rate),
                _ => Adam::new(config.actor_lr),
            };
            if algorithm != Algorithm::Search {
                actor_opt.max_grad_norm = config.max_grad_norm;
            }
            critic_opt.max_grad_norm = config.max_grad_norm;
            learners.push(Learner {
                target_actor: actor.duplicate()?,
                target_critic: critic.duplicate()?,
                actor,
                critic,
                actor_opt,
                critic_opt,
            });
        }
        Ok(Trainer {
            algorithm,
            // A search keeps no transitions.
            replay: Replay::new(
                if algorithm == Algorithm::Search {
                    1
                } else {
                    config.buffer.max(1)
                },
                obs_sizes,
                act_sizes,
                config
                    .guide
                    .as_ref()
                    .is_some_and(|g| g.mode.stores_demonstrations()),
            ),
            noise_std: config.noise_std,
            config,
            learners,
            replay_rng: streams.stream("replay"),
            noise_rng: streams.stream("exploration"),
            updates: 0,
            obs_sizes: obs_sizes.to_vec(),
            act_sizes: act_sizes.to_vec(),
            size,
            dense: DenseScratch::default(),
            autograd_only: false,
        })
    }

    /// Runs every later update on candle's autograd, the paper's MLPs included, instead of
    /// their hand-written passes: the same update, slower, rounded in another order (the
    /// reference for tests and `bench train --autograd`).
    pub fn use_autograd(&mut self, on: bool) {
        self.autograd_only = on;
    }

    /// The residual scale when the actors correct a demonstrator.
    fn residual_scale(&self) -> Option<f64> {
        self.config
            .guide
            .as_ref()
            .filter(|g| g.mode == GuideMode::Residual)
            .map(|g| g.residual_scale)
    }

    /// The agents' deterministic actions for their observations; `demo` holds the
    /// demonstrator's actions, which a residual actor corrects (and which is otherwise unused).
    pub fn act(
        &self,
        observations: &[Vec<f32>],
        demo: Option<&[Vec<f32>]>,
        out: &mut [Vec<f32>],
    ) -> Result<()> {
        for (i, l) in self.learners.iter().enumerate() {
            let x = Tensor::from_vec(
                observations[i].clone(),
                (1, self.obs_sizes[i]),
                &Device::Cpu,
            )?;
            out[i] = l.actor.forward(&x)?.flatten_all()?.to_vec1::<f32>()?;
            if let (Some(scale), Some(d)) = (self.residual_scale(), demo) {
                compose_residual(&d[i], scale, &mut out[i]);
            }
        }
        Ok(())
    }

    /// The actions plus Gaussian exploration noise, clipped to `[-1, 1]`.
    pub fn explore(
        &mut self,
        observations: &[Vec<f32>],
        demo: Option<&[Vec<f32>]>,
        out: &mut [Vec<f32>],
    ) -> Result<()> {
        match (self.residual_scale(), demo) {
            (Some(scale), Some(d)) => {
                // Noise inside the correction, so exploration keeps the demonstrator's shape.
                self.act(observations, None, out)?;
                self.add_noise(out);
                for (o, d) in out.iter_mut().zip(d) {
                    compose_residual(d, scale, o);
                }
            }
            _ => {
                self.act(observations, demo, out)?;
                self.add_noise(out);
            }
        }
        Ok(())
    }

    /// The demonstrator's actions with exploration noise, for the episodes it plays: the noise
    /// is added as to the actors' own (inside the correction for a residual guide). For a
    /// [`GuideMode::Priority`] guide, `out` gets the noisy corrections (of a zero correction)
    /// for the caller to compose, and `demo` is not read.
    pub fn explore_demo(&mut self, demo: &[Vec<f32>], out: &mut [Vec<f32>]) {
        let corrects = self
            .config
            .guide
            .as_ref()
            .is_some_and(|g| g.mode.corrects());
        if corrects {
            out.iter_mut().for_each(|o| o.fill(0.0));
        } else {
            out.clone_from_slice(demo);
        }
        self.add_noise(out);
        if let Some(scale) = self.residual_scale() {
            for (o, d) in out.iter_mut().zip(demo) {
                compose_residual(d, scale, o);
            }
        }
    }

    /// The played action tensor for actor outputs `raw` (a batch): `raw` itself, or its
    /// composition with the demonstrator's `demo` under a residual guide.
    pub(crate) fn played(&self, raw: &Tensor, demo: Option<&Tensor>) -> Result<Tensor> {
        match (self.residual_scale(), demo) {
            (Some(scale), Some(d)) => compose_residual_tensor(d, scale, raw),
            _ => Ok(raw.clone()),
        }
    }

    /// Stores one transition (the reward is the shared one, scaled here).
    pub fn remember(&mut self, t: &Transition<'_>) {
        let reward = t.reward * self.config.reward_scale as f32;
        self.replay.push(&Transition { reward, ..*t });
    }

    /// Adds the exploration noise to `actions` in place, clipped to `[-1, 1]`.
    pub(crate) fn add_noise(&mut self, actions: &mut [Vec<f32>]) {
        let std = self.noise_std as f32;
        for a in actions.iter_mut() {
            for v in a.iter_mut() {
                let n: f32 = StandardNormal.sample(&mut self.noise_rng);
                *v = (*v + std * n).clamp(-1.0, 1.0);
            }
        }
    }

    /// Decays the exploration noise (once per episode).
    pub(crate) fn end_episode(&mut self) {
        self.noise_std = (self.noise_std * self.config.noise_decay).max(self.config.noise_min);
    }

    /// A mini-batch of `batch` transitions drawn uniformly from the replay stream.
    fn sample(&mut self) -> Result<Batch> {
        let idx: Vec<usize> = (0..self.config.batch)
            .map(|_| self.replay_rng.random_range(0..self.replay.len()))
            .collect();
        self.replay.batch(&idx)
    }

    /// One MADDPG update of every agent, if the buffer holds enough; returns the losses.
    pub fn update(&mut self) -> Result<Option<Losses>> {
        self.update_nets(true, self.config.warmup.max(self.config.batch))
    }

    /// One update of the critics alone (and the targets), leaving the actors as they are: the
    /// guided pretraining, so that the actors start learning from a critic that knows the
    /// demonstrator's values rather than from random ones. It needs a mini-batch's worth of
    /// transitions, not the warm-up's: the demonstrations are not random play.
    pub fn update_critics(&mut self) -> Result<Option<Losses>> {
        self.update_nets(false, self.config.batch)
    }

    fn update_nets(&mut self, actors: bool, min_len: usize) -> Result<Option<Losses>> {
        if self.replay.len() < min_len.max(1) {
            return Ok(None);
        }
        let batch = self.sample()?;
        // TD3's delayed policy updates: the actors step every `actor_every` updates, so the
        // critic settles between their steps.
        let actors = actors && self.updates.is_multiple_of(self.config.actor_every.max(1));
        let losses = if self.dense_update_applies() {
            self.update_dense(&batch, actors)?
        } else {
            self.update_autograd(&batch, actors)?
        };
        self.updates += 1;
        self.after_update()?;
        Ok(Some(losses))
    }

    /// The update on candle's autograd (shared networks, guides).
    fn update_autograd(&mut self, batch: &Batch, actors: bool) -> Result<Losses> {
        let (joint, next_joint) = self.critic_inputs(batch)?;
        let mut losses = Losses::default();
        let n = self.learners.len();
        let gamma = self.config.gamma;
        let (reward, not_done) = (column(&batch.reward)?, column(&batch.not_done)?);
        for i in 0..n {
            // Critic.
            let demo = batch.guide.as_ref().map(|g| &g[i]);
            let l = &mut self.learners[i];
            let q_next = column(&l.target_critic.forward(&next_joint)?)?;
            let y: Vec<f32> = (0..q_next.len())
                .map(|b| td_target(reward[b], q_next[b], not_done[b], gamma))
                .collect();
            let y = Tensor::from_vec(y, (q_next.len(), 1), &Device::Cpu)?;
            let q = l.critic.forward(&joint)?;
            let critic_loss = (q - y)?.sqr()?.mean_all()?;
            let grads = critic_loss.backward()?;
            l.critic_opt.step(&l.critic.vars(), &grads)?;
            losses.critic += f64::from(critic_loss.to_scalar::<f32>()?) / n as f64;
            if !actors {
                continue;
            }
            // Actor, through the updated critic.
            let mine_raw = self.learners[i].actor.forward(&batch.obs[i])?;
            let mine = self.played(&mine_raw, demo)?;
            let l = &mut self.learners[i];
            let mut parts: Vec<&Tensor> = batch.obs.iter().collect();
            for (j, a) in batch.act.iter().enumerate() {
                parts.push(if j == i { &mine } else { a });
            }
            let x = Tensor::cat(&parts, 1)?;
            let q_mine = l.critic.forward(&x)?;
            let actor_loss =
                actor_loss(self.config.guide.as_ref(), &q_mine, &mine, &mine_raw, demo)?;
            let grads = actor_loss.backward()?;
            l.actor_opt.step(&l.actor.vars(), &grads)?;
            losses.actor += f64::from(actor_loss.to_scalar::<f32>()?) / n as f64;
        }
        Ok(losses)
    }

    /// The joint (observations, actions) the critics see, for the batch and for its next
    /// states (with the target actors' played actions, detached).
    fn critic_inputs(&self, batch: &Batch) -> Result<(Tensor, Tensor)> {
        let target_actions: Vec<Tensor> = self
            .learners
            .iter()
            .zip(&batch.next_obs)
            .enumerate()
            .map(|(i, (l, o))| {
                let raw = l.target_actor.forward(o)?;
                let demo = batch.next_guide.as_ref().map(|g| &g[i]);
                self.played(&raw, demo).map(|a| a.detach())
            })
            .collect::<Result<_>>()?;
        let mut next_joint: Vec<&Tensor> = batch.next_obs.iter().collect();
        next_joint.extend(target_actions.iter());
        let mut joint: Vec<&Tensor> = batch.obs.iter().collect();
        joint.extend(batch.act.iter());
        Ok((Tensor::cat(&joint, 1)?, Tensor::cat(&next_joint, 1)?))
    }

    /// The soft target updates and P2P-VFRL's averaging, on their schedules.
    fn after_update(&mut self) -> Result<()> {
        if self.updates.is_multiple_of(self.config.target_every.max(1)) {
            for l in &self.learners {
                l.target_actor.soft_update_from(&l.actor, self.config.tau)?;
                l.target_critic
                    .soft_update_from(&l.critic, self.config.tau)?;
            }
        }
        if self.algorithm == Algorithm::Vfrl
            && self.updates.is_multiple_of(self.config.fl_every.max(1))
        {
            self.average_actors()?;
        }
        Ok(())
    }
}

/// A `[batch, 1]` tensor's values.
fn column(t: &Tensor) -> Result<Vec<f32>> {
    t.flatten_all()?.to_vec1::<f32>()
}

/// An actor's loss: `−mean Q` (the paper's), or with a guide TD3+BC's
/// `−λ·mean Q / mean|Q| + anchor`, where λ / mean|Q| makes the critic's term scale-free and
/// the anchor is the distance to the demonstration (`Clone`) or the correction's size.
fn actor_loss(
    guide: Option<&GuideConfig>,
    q_mine: &Tensor,
    mine: &Tensor,
    mine_raw: &Tensor,
    demo: Option<&Tensor>,
) -> Result<Tensor> {
    let Some(g) = guide else {
        return q_mine.mean_all()?.neg();
    };
    let q_abs = f64::from(q_mine.abs()?.mean_all()?.to_scalar::<f32>()?);
    let lambda = g.q_weight / q_abs.max(1e-6);
    let anchor = match (g.mode, demo) {
        (GuideMode::Clone, Some(demo)) => (mine - demo)?.sqr()?.mean_all()?,
        // A correction: small unless the critic asks for more.
        _ => mine_raw.sqr()?.mean_all()?,
    };
    (q_mine.mean_all()? * -lambda)? + anchor
}
