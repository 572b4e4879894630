//! MADDPG (Lowe et al. 2017) and P2P-VFRL (the paper's Algorithm 1) for the NTN agents.
//!
//! Each agent `i` has an actor `μ_i(o_i)` (decentralised: its own observation) and a critic
//! `Q_i(o_1..o_N, a_1..a_N)` (centralised), with target copies. One update samples a
//! mini-batch from the shared replay buffer and, for every agent:
//! - critic: `y = r + γ (1 − d) Q'_i(o', μ'_1(o'_1), …, μ'_N(o'_N))`, loss `mean((Q_i − y)²)`;
//! - actor: loss `−mean Q_i(o, a_1, …, μ_i(o_i), …, a_N)` (the others' actions as stored);
//! - every `T_up` updates the targets move `θ' ← τθ + (1 − τ)θ'`.
//!
//! P2P-VFRL adds, every `T_FL` updates, the peer averaging of the actors: each actor becomes
//! `ω_i θ_i + Σ_{j≠i} ω'_j θ_j` with `ω_i = 1/K`, `ω' = (1 − ω_i)/(K − 1)` over the `K` agents
//! whose layer has the same shape (**Decision**, MODEL.md: UAV and HAP actors differ in their
//! outer layers, so only layers of identical shape are averaged, among the agents that share
//! that shape).
//!
//! Randomness: weights from `"init"`, mini-batches from `"replay"`, exploration noise from
//! `"exploration"`, all substreams of the run's seed, so training is bit-for-bit repeatable.

use candle_core::{Device, Result, Tensor};
use ntnsim_engine::{RandomStreams, StreamRng};
use rand::RngExt;
use rand_distr::{Distribution, StandardNormal};
use serde::{Deserialize, Serialize};

use super::adam::Adam;
use super::nets::Mlp;

/// The learning algorithm.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Algorithm {
    /// Centralised critics, decentralised actors.
    Maddpg,
    /// MADDPG with peer-to-peer averaging of the actors every `T_FL` updates.
    Vfrl,
}

impl Algorithm {
    /// The name the paper gives it.
    pub fn label(&self) -> &'static str {
        match self {
            Algorithm::Maddpg => "MADDPG",
            Algorithm::Vfrl => "P2P-VFRL",
        }
    }
}

/// Hyperparameters (defaults: the paper's).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct LearnConfig {
    /// Hidden sizes of each actor (the paper: 1024, 512).
    pub actor_hidden: Vec<usize>,
    /// Hidden sizes of each critic (the paper: 512, 256).
    pub critic_hidden: Vec<usize>,
    /// Actor learning rate (the paper: 1e-5).
    pub actor_lr: f64,
    /// Critic learning rate (the paper: 1e-4).
    pub critic_lr: f64,
    /// Discount `γ` (the paper: 0.99).
    pub gamma: f64,
    /// Soft-update rate `τ` (the paper: 5e-4).
    pub tau: f64,
    /// Updates between soft target updates `T_up`.
    pub target_every: u64,
    /// Critic updates per actor update (1: MADDPG's; TD3 uses 2).
    pub actor_every: u64,
    /// Replay buffer capacity (the paper: 50 000).
    pub buffer: usize,
    /// Mini-batch size (the paper: 8).
    pub batch: usize,
    /// Environment steps before learning starts.
    pub warmup: usize,
    /// Initial exploration noise standard deviation (in action units).
    pub noise_std: f64,
    /// Per-episode decay of the noise.
    pub noise_decay: f64,
    /// Floor of the noise.
    pub noise_min: f64,
    /// Updates between P2P averagings `T_FL` (P2P-VFRL only).
    pub fl_every: u64,
    /// Clip each network's gradient norm to this, if set.
    pub max_grad_norm: Option<f64>,
    /// Reward scale applied before learning (rewards are `−mean AoI`, tens of slots).
    pub reward_scale: f64,
    /// Learning from a demonstrator (beyond the paper; off by default): see [`GuideConfig`].
    pub guide: Option<GuideConfig>,
}

/// The baseline whose actions guide the actors.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Demonstrator {
    /// The greedy age-aware heuristic.
    Greedy,
}

/// How the demonstrator's actions enter the actors.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum GuideMode {
    /// TD3+BC (Fujimoto and Gu 2021): the actor's loss is
    /// `−λ·mean Q / mean|Q| + mean (μ(o) − a_demo)²`, cloning the demonstrator where the
    /// critic has nothing better to say.
    Clone,
    /// Residual policy learning (Silver et al. 2018; Johannink et al. 2019): the actor learns
    /// a bounded correction of the demonstrator, with the loss
    /// `−λ·mean Q / mean|Q| + mean μ(o)²` (small corrections unless the critic asks for more).
    /// The correction moves the decoded value `d = (a_demo + 1)/2` (a share, a power
    /// fraction) a fraction `r = scale·μ(o)` of the way toward 1 (`r > 0`) or toward 0
    /// (`r < 0`): `d' = d + r(1 − d)` or `d' = d(1 + r)`, played as `2d' − 1`. So a share the
    /// demonstrator gives is never taken away whole (an additive correction can zero the
    /// share of a task's last bits, and a deterministic policy then never finishes it), a
    /// share it withholds can be given, and, with `scale ≤ 1/2`, every binary choice (which
    /// the greedy demonstrator gives as ±1) stays the demonstrator's. Exploration noise
    /// is added to `μ(o)`, inside the correction. The trained policy needs the demonstrator
    /// at run time, which its checkpoint records.
    Residual,
    /// Residual learning of the demonstrator's CPU order (beyond the paper): the actor's
    /// outputs at the share positions (`θ`, `η`) are not shares but offsets of the greedy
    /// heuristic's CPU priorities ([`crate::baselines::PriorityOffsets`], `priority_slots`
    /// slots of age per unit), and its other outputs correct the demonstrator's values as in
    /// [`GuideMode::Residual`]. The CPUs are then always filled as greedy fills them, only in
    /// the learned order: a per-task share correction cannot avoid leaving a CPU idle or
    /// over-subscribed (which C5/C6 then scale down in proportion, the sharing that loses),
    /// and the order is where the heuristic leaves AoI on the table. Since this composition
    /// is not differentiable, the critics judge the actors' raw outputs (the corrections), and
    /// the composition is part of the environment they learn. The loss is Residual's.
    Priority,
}

impl GuideMode {
    /// Whether the actors learn a correction of the demonstrator (and so start at zero
    /// output), rather than actions of their own.
    pub fn corrects(self) -> bool {
        matches!(self, GuideMode::Residual | GuideMode::Priority)
    }

    /// Whether the replay buffer keeps the demonstrator's actions beside the agents' (the
    /// actor loss or the played action needs them); a priority correction is composed in the
    /// environment instead.
    pub fn stores_demonstrations(self) -> bool {
        matches!(self, GuideMode::Clone | GuideMode::Residual)
    }
}

impl Demonstrator {
    /// The demonstrator as a policy.
    pub fn policy(&self) -> Box<dyn crate::Policy> {
        match self {
            Demonstrator::Greedy => Box::new(crate::baselines::GreedyPolicy::default()),
        }
    }
}

/// Learning from demonstrations, in the manner of DDPGfD (Večerík et al. 2017): the
/// demonstrator plays the first episodes (with the exploration noise) so that the replay
/// buffer and the critics start from good behaviour, and at every step its action for the
/// visited state is stored beside the agents' own, for the actors' loss ([`GuideMode`]).
///
/// The paper trains from scratch; this is why ntnsim offers it: the paper's actions are
/// hundreds of binary and proportional decisions whose sum must fill each CPU, and an actor
/// trained from random weights with a few thousand updates does not reach the greedy
/// heuristic's level (the issue notes of `ntnsim train` give the figures).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct GuideConfig {
    /// Whose actions are demonstrated.
    pub demonstrator: Demonstrator,
    /// How they shape the actors.
    pub mode: GuideMode,
    /// The largest correction in [`GuideMode::Residual`] (action units).
    pub residual_scale: f64,
    /// Episodes the demonstrator plays before the actors do.
    pub demo_episodes: u64,
    /// Critic-only updates run once those episodes are played, before the actors learn.
    pub pretrain_updates: u64,
    /// `λ`: the weight of the critic's term against the cloning term (TD3+BC: 2.5; 0 clones
    /// only).
    pub q_weight: f64,
    /// Slots of task age that a priority offset of 1 is worth ([`GuideMode::Priority`]).
    /// Small values only reorder tasks of nearly the same age, which can gain little but
    /// cannot hold a task back for long; on the paper scenario 2 learned a gain, while
    /// 10 000 (enough to reorder anything) learned orders worse than random's (README).
    pub priority_slots: f64,
}

impl Default for GuideConfig {
    fn default() -> Self {
        GuideConfig {
            demonstrator: Demonstrator::Greedy,
            mode: GuideMode::Residual,
            residual_scale: 0.5,
            demo_episodes: 20,
            pretrain_updates: 2_000,
            q_weight: 2.5,
            priority_slots: 2.0,
        }
    }
}

impl Default for LearnConfig {
    fn default() -> Self {
        LearnConfig {
            actor_hidden: vec![1024, 512],
            critic_hidden: vec![512, 256],
            actor_lr: 1e-5,
            critic_lr: 1e-4,
            gamma: 0.99,
            tau: 5e-4,
            target_every: 1,
            actor_every: 1,
            buffer: 50_000,
            batch: 8,
            warmup: 64,
            noise_std: 0.3,
            noise_decay: 0.995,
            noise_min: 0.02,
            fl_every: 100,
            max_grad_norm: Some(10.0),
            reward_scale: 0.1,
            guide: None,
        }
    }
}

/// One agent's networks and optimisers.
pub struct Learner {
    /// The actor.
    pub actor: Mlp,
    /// The critic.
    pub critic: Mlp,
    /// The target actor.
    pub target_actor: Mlp,
    /// The target critic.
    pub target_critic: Mlp,
    /// The actor's optimiser.
    pub actor_opt: Adam,
    /// The critic's optimiser.
    pub critic_opt: Adam,
}

/// A ring buffer of joint transitions, stored flat per agent.
pub struct Replay {
    capacity: usize,
    len: usize,
    next: usize,
    obs: Vec<Vec<f32>>,
    act: Vec<Vec<f32>>,
    /// The demonstrator's actions (empty without guidance).
    guide: Vec<Vec<f32>>,
    /// The demonstrator's actions for the next observations (empty without guidance).
    next_guide: Vec<Vec<f32>>,
    next_obs: Vec<Vec<f32>>,
    reward: Vec<f32>,
    done: Vec<f32>,
    obs_sizes: Vec<usize>,
    act_sizes: Vec<usize>,
}

impl Replay {
    fn new(capacity: usize, obs_sizes: &[usize], act_sizes: &[usize], guided: bool) -> Replay {
        let demo_storage = || -> Vec<Vec<f32>> {
            let width = |a: usize| if guided { capacity * a } else { 0 };
            act_sizes.iter().map(|&a| vec![0.0; width(a)]).collect()
        };
        Replay {
            capacity,
            len: 0,
            next: 0,
            obs: obs_sizes.iter().map(|&o| vec![0.0; capacity * o]).collect(),
            act: act_sizes.iter().map(|&a| vec![0.0; capacity * a]).collect(),
            guide: demo_storage(),
            next_guide: demo_storage(),
            next_obs: obs_sizes.iter().map(|&o| vec![0.0; capacity * o]).collect(),
            reward: vec![0.0; capacity],
            done: vec![0.0; capacity],
            obs_sizes: obs_sizes.to_vec(),
            act_sizes: act_sizes.to_vec(),
        }
    }

    /// Transitions stored.
    pub fn len(&self) -> usize {
        self.len
    }

    /// Whether none is stored.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    fn push(&mut self, t: &Transition<'_>) {
        let k = self.next;
        for i in 0..t.obs.len() {
            let (o, a) = (self.obs_sizes[i], self.act_sizes[i]);
            self.obs[i][k * o..(k + 1) * o].copy_from_slice(&t.obs[i]);
            self.next_obs[i][k * o..(k + 1) * o].copy_from_slice(&t.next_obs[i]);
            self.act[i][k * a..(k + 1) * a].copy_from_slice(&t.actions[i]);
            if let (Some(g), Some(ng), false) = (t.guide, t.next_guide, self.guide[i].is_empty()) {
                self.guide[i][k * a..(k + 1) * a].copy_from_slice(&g[i]);
                self.next_guide[i][k * a..(k + 1) * a].copy_from_slice(&ng[i]);
            }
        }
        let (reward, done) = (t.reward, t.done);
        self.reward[k] = reward;
        self.done[k] = f32::from(u8::from(done));
        self.next = (k + 1) % self.capacity;
        self.len = (self.len + 1).min(self.capacity);
    }

    fn gather(data: &[f32], width: usize, idx: &[usize]) -> Result<Tensor> {
        let mut out = Vec::with_capacity(idx.len() * width);
        for &k in idx {
            out.extend_from_slice(&data[k * width..(k + 1) * width]);
        }
        Tensor::from_vec(out, (idx.len(), width), &Device::Cpu)
    }
}

/// One joint transition, as [`Maddpg::remember`] takes it.
#[derive(Debug, Clone, Copy)]
pub struct Transition<'a> {
    /// Every agent's observation.
    pub obs: &'a [Vec<f32>],
    /// Every agent's action, as played.
    pub actions: &'a [Vec<f32>],
    /// The demonstrator's actions for `obs`, when training is guided.
    pub guide: Option<&'a [Vec<f32>]>,
    /// The demonstrator's actions for `next_obs`, when training is guided.
    pub next_guide: Option<&'a [Vec<f32>]>,
    /// The shared reward (unscaled).
    pub reward: f32,
    /// Every agent's next observation.
    pub next_obs: &'a [Vec<f32>],
    /// Whether the episode ended with this step.
    pub done: bool,
}

/// The batch tensors of one update.
struct Batch {
    obs: Vec<Tensor>,
    act: Vec<Tensor>,
    guide: Option<Vec<Tensor>>,
    next_guide: Option<Vec<Tensor>>,
    next_obs: Vec<Tensor>,
    reward: Tensor,
    not_done: Tensor,
}

/// Every agent's learner, the replay buffer and the random streams of a training run.
pub struct Maddpg {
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
}

/// The losses of one update, averaged over agents.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct Losses {
    /// Critic loss.
    pub critic: f64,
    /// Actor loss.
    pub actor: f64,
}

/// A residual actor's played action (see [`GuideMode::Residual`]), into `raw`.
///
/// ```
/// use ntnsim_agents::learned::maddpg::compose_residual;
/// let mut raw = vec![0.5, -0.5, 1.0, -1.0];
/// compose_residual(&[0.0, 0.0, -1.0, 1.0], 0.5, &mut raw);
/// // Decoded 0.5 moved a quarter of the way up (0.625) and down (0.375); a withheld share
/// // given half (0.5); a full share halved (0.5).
/// assert_eq!(raw, vec![0.25, -0.25, 0.0, 0.0]);
/// ```
pub fn compose_residual(demo: &[f32], scale: f64, raw: &mut [f32]) {
    for (r, &d) in raw.iter_mut().zip(demo) {
        *r = residual_value(d, scale, *r);
    }
}

/// One value of [`compose_residual`]: the demonstrator's action value `demo` corrected by the
/// actor's output `raw`.
pub fn residual_value(demo: f32, scale: f64, raw: f32) -> f32 {
    let share = ((demo + 1.0) / 2.0).clamp(0.0, 1.0);
    let toward = scale as f32 * raw;
    let moved = if toward >= 0.0 {
        share + toward * (1.0 - share)
    } else {
        share * (1.0 + toward)
    };
    (2.0 * moved - 1.0).clamp(-1.0, 1.0)
}

/// The critic's target `y = r + γ (1 − d) Q'` (detached: no gradient flows into it).
pub fn td_target(
    reward: &Tensor,
    q_next: &Tensor,
    not_done: &Tensor,
    gamma: f64,
) -> Result<Tensor> {
    Ok((reward + (q_next * gamma)?.mul(not_done)?)?.detach())
}

fn sizes(input: usize, hidden: &[usize], output: usize) -> Vec<usize> {
    let mut s = vec![input];
    s.extend_from_slice(hidden);
    s.push(output);
    s
}

impl Maddpg {
    /// Learners for agents with the given observation and action sizes, seeded with `seed`.
    pub fn new(
        algorithm: Algorithm,
        config: LearnConfig,
        obs_sizes: &[usize],
        act_sizes: &[usize],
        seed: u64,
    ) -> Result<Maddpg> {
        let streams = RandomStreams::new(seed);
        let mut init = streams.stream("init");
        let joint = obs_sizes.iter().sum::<usize>() + act_sizes.iter().sum::<usize>();
        let mut learners = Vec::with_capacity(obs_sizes.len());
        for (&o, &a) in obs_sizes.iter().zip(act_sizes) {
            let actor = Mlp::new(&sizes(o, &config.actor_hidden, a), true, &mut init)?;
            if config.guide.as_ref().is_some_and(|g| g.mode.corrects()) {
                // A residual actor starts with no correction: it plays the demonstrator.
                actor.zero_output_layer()?;
            }
            let critic = Mlp::new(&sizes(joint, &config.critic_hidden, 1), false, &mut init)?;
            let mut actor_opt = Adam::new(config.actor_lr);
            let mut critic_opt = Adam::new(config.critic_lr);
            actor_opt.max_grad_norm = config.max_grad_norm;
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
        Ok(Maddpg {
            algorithm,
            replay: Replay::new(
                config.buffer.max(1),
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
        })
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

    /// The played action tensor of agent `i` for actor outputs `raw` (a batch).
    fn played(&self, raw: &Tensor, demo: Option<&Tensor>) -> Result<Tensor> {
        match (self.residual_scale(), demo) {
            (Some(scale), Some(d)) => {
                let share = d.affine(0.5, 0.5)?.clamp(0f32, 1f32)?;
                let toward = raw.affine(scale, 0.0)?;
                let up = toward.relu()?.mul(&share.affine(-1.0, 1.0)?)?;
                let down = toward.neg()?.relu()?.mul(&share)?;
                ((share + up)? - down)?
                    .affine(2.0, -1.0)?
                    .clamp(-1f32, 1f32)
            }
            _ => Ok(raw.clone()),
        }
    }

    /// Stores one transition (the reward is the shared one, scaled here).
    pub fn remember(&mut self, t: &Transition<'_>) {
        let reward = t.reward * self.config.reward_scale as f32;
        self.replay.push(&Transition { reward, ..*t });
    }

    /// Adds the exploration noise to `actions` in place, clipped to `[-1, 1]`.
    pub fn add_noise(&mut self, actions: &mut [Vec<f32>]) {
        let std = self.noise_std as f32;
        for a in actions.iter_mut() {
            for v in a.iter_mut() {
                let n: f32 = StandardNormal.sample(&mut self.noise_rng);
                *v = (*v + std * n).clamp(-1.0, 1.0);
            }
        }
    }

    /// Decays the exploration noise (once per episode).
    pub fn end_episode(&mut self) {
        self.noise_std = (self.noise_std * self.config.noise_decay).max(self.config.noise_min);
    }

    fn sample(&mut self) -> Result<Batch> {
        let b = self.config.batch;
        let idx: Vec<usize> = (0..b)
            .map(|_| self.replay_rng.random_range(0..self.replay.len))
            .collect();
        let r = &self.replay;
        let obs = (0..self.obs_sizes.len())
            .map(|i| Replay::gather(&r.obs[i], r.obs_sizes[i], &idx))
            .collect::<Result<_>>()?;
        let next_obs = (0..self.obs_sizes.len())
            .map(|i| Replay::gather(&r.next_obs[i], r.obs_sizes[i], &idx))
            .collect::<Result<_>>()?;
        let act = (0..self.act_sizes.len())
            .map(|i| Replay::gather(&r.act[i], r.act_sizes[i], &idx))
            .collect::<Result<_>>()?;
        let demo = |data: &[Vec<f32>]| -> Result<Option<Vec<Tensor>>> {
            match data.first() {
                Some(g) if !g.is_empty() => Ok(Some(
                    (0..self.act_sizes.len())
                        .map(|i| Replay::gather(&data[i], r.act_sizes[i], &idx))
                        .collect::<Result<_>>()?,
                )),
                _ => Ok(None),
            }
        };
        let guide = demo(&r.guide)?;
        let next_guide = demo(&r.next_guide)?;
        let reward = Replay::gather(&r.reward, 1, &idx)?;
        let not_done = Replay::gather(&r.done, 1, &idx)?.affine(-1.0, 1.0)?;
        Ok(Batch {
            obs,
            act,
            guide,
            next_guide,
            next_obs,
            reward,
            not_done,
        })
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
        let next_joint = Tensor::cat(&next_joint, 1)?;
        let mut joint: Vec<&Tensor> = batch.obs.iter().collect();
        joint.extend(batch.act.iter());
        let joint = Tensor::cat(&joint, 1)?;
        let mut losses = Losses::default();
        let n = self.learners.len();
        let gamma = self.config.gamma;
        for i in 0..n {
            // Critic.
            let demo = batch.guide.as_ref().map(|g| &g[i]);
            let mine_raw = self.learners[i].actor.forward(&batch.obs[i])?;
            let mine = self.played(&mine_raw, demo)?;
            let l = &mut self.learners[i];
            let q_next = l.target_critic.forward(&next_joint)?.detach();
            let y = td_target(&batch.reward, &q_next, &batch.not_done, gamma)?;
            let q = l.critic.forward(&joint)?;
            let critic_loss = (q - y)?.sqr()?.mean_all()?;
            let grads = critic_loss.backward()?;
            l.critic_opt.step(&l.critic.vars(), &grads)?;
            losses.critic += f64::from(critic_loss.to_scalar::<f32>()?) / n as f64;
            // Actor, through the updated critic (every `actor_every` updates: TD3's delayed
            // policy updates, so the critic settles between the actor's steps).
            if !actors || !self.updates.is_multiple_of(self.config.actor_every.max(1)) {
                continue;
            }
            let mut parts: Vec<&Tensor> = batch.obs.iter().collect();
            for (j, a) in batch.act.iter().enumerate() {
                parts.push(if j == i { &mine } else { a });
            }
            let x = Tensor::cat(&parts, 1)?;
            let q_mine = l.critic.forward(&x)?;
            let actor_loss = match &self.config.guide {
                Some(g) => {
                    // TD3+BC: λ / mean|Q| makes the critic's term scale-free.
                    let q_abs = f64::from(q_mine.abs()?.mean_all()?.to_scalar::<f32>()?);
                    let lambda = g.q_weight / q_abs.max(1e-6);
                    let anchor = match (g.mode, &batch.guide) {
                        (GuideMode::Clone, Some(demo)) => (&mine - &demo[i])?.sqr()?.mean_all()?,
                        // A correction: small unless the critic asks for more.
                        _ => mine_raw.sqr()?.mean_all()?,
                    };
                    ((q_mine.mean_all()? * -lambda)? + anchor)?
                }
                None => q_mine.mean_all()?.neg()?,
            };
            let grads = actor_loss.backward()?;
            l.actor_opt.step(&l.actor.vars(), &grads)?;
            losses.actor += f64::from(actor_loss.to_scalar::<f32>()?) / n as f64;
        }
        self.updates += 1;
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
        Ok(Some(losses))
    }

    /// P2P-VFRL: every actor variable becomes the average over the agents whose variable at
    /// the same position has the same shape (weights `1/K` each for a group of `K`).
    pub fn average_actors(&self) -> Result<()> {
        let vars: Vec<Vec<&candle_core::Var>> =
            self.learners.iter().map(|l| l.actor.vars()).collect();
        let positions = vars.iter().map(Vec::len).max().unwrap_or(0);
        for p in 0..positions {
            let mut done = vec![false; vars.len()];
            for i in 0..vars.len() {
                if done[i] || p >= vars[i].len() {
                    continue;
                }
                let shape = vars[i][p].as_tensor().dims().to_vec();
                let group: Vec<usize> = (0..vars.len())
                    .filter(|&j| {
                        p < vars[j].len() && vars[j][p].as_tensor().dims() == shape.as_slice()
                    })
                    .collect();
                for &j in &group {
                    done[j] = true;
                }
                if group.len() < 2 {
                    continue;
                }
                // Summed in agent order, so the average is the same bits on every run.
                let mut sum = vars[group[0]][p].as_tensor().copy()?;
                for &j in &group[1..] {
                    sum = (sum + vars[j][p].as_tensor())?;
                }
                let mean = (sum / group.len() as f64)?;
                for &j in &group {
                    vars[j][p].set(&mean)?;
                }
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn t(v: &[f32]) -> Tensor {
        Tensor::from_vec(v.to_vec(), (v.len(), 1), &Device::Cpu).unwrap()
    }

    #[test]
    fn the_batched_residual_equals_the_per_step_one() {
        let config = LearnConfig {
            actor_hidden: vec![4],
            critic_hidden: vec![4],
            guide: Some(GuideConfig::default()),
            ..LearnConfig::default()
        };
        let m = Maddpg::new(Algorithm::Maddpg, config, &[2], &[3], 1).unwrap();
        let mut rng = RandomStreams::new(2).stream("values");
        let mut draw =
            |n: usize| -> Vec<f32> { (0..n).map(|_| rng.random::<f32>() * 2.0 - 1.0).collect() };
        let (raw, demo) = (draw(30), draw(30));
        let played = m
            .played(
                &Tensor::from_vec(raw.clone(), (10, 3), &Device::Cpu).unwrap(),
                Some(&Tensor::from_vec(demo.clone(), (10, 3), &Device::Cpu).unwrap()),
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
        let mut m = Maddpg::new(Algorithm::Maddpg, config, &[2], &[3], 1).unwrap();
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
        let actor = |m: &Maddpg| m.learners[0].actor.flat_values().unwrap();
        let critic = |m: &Maddpg| m.learners[0].critic.flat_values().unwrap();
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
        let y = td_target(&t(&[1.0, -2.0]), &t(&[4.0, 10.0]), &t(&[1.0, 0.0]), 0.5).unwrap();
        assert_eq!(
            y.flatten_all().unwrap().to_vec1::<f32>().unwrap(),
            vec![3.0, -2.0]
        );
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
        let m = Maddpg::new(Algorithm::Vfrl, config, &[4, 4, 6], &[2, 2, 3], 3).unwrap();
        // Every actor's variables, each flattened.
        let values = |m: &Maddpg| -> Vec<Vec<Vec<f32>>> {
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
        let w =
            candle_core::Var::from_tensor(&Tensor::new(&[1.0f32], &Device::Cpu).unwrap()).unwrap();
        let loss = (w.as_tensor() * 2.0).unwrap().sum_all().unwrap();
        let grads = loss.backward().unwrap();
        let mut adam = Adam::new(0.1);
        adam.step(&[&w], &grads).unwrap();
        let v = w.as_tensor().to_vec1::<f32>().unwrap()[0];
        assert!((v - 0.9).abs() < 1e-6, "{v}");
    }
}
