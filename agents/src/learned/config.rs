//! The learners' configuration: the algorithm, its hyperparameters (defaults: the paper's),
//! and the optional guidance by a demonstrator (beyond the paper). A scenario's `learn: (...)`
//! section is a [`LearnConfig`].

use ntnsim_models::validate::{Checker, Issue, readable};
use serde::{Deserialize, Serialize};

use super::architecture::Architecture;

/// The learning algorithm.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Algorithm {
    /// Centralised critics, decentralised actors.
    Maddpg,
    /// MADDPG with peer-to-peer averaging of the actors every `T_FL` updates.
    Vfrl,
    /// Evolution strategies over the actors' weights (beyond the paper; [`SearchConfig`]):
    /// the reference that separates what a network can express from what a gradient
    /// method finds, and a trainer in its own right. No critics.
    Search,
}

impl Algorithm {
    /// The name the paper gives it.
    pub fn label(&self) -> &'static str {
        match self {
            Algorithm::Maddpg => "MADDPG",
            Algorithm::Vfrl => "P2P-VFRL",
            Algorithm::Search => "ES",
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
    /// The actors' and critics' networks (the paper's MLP by default).
    pub architecture: Architecture,
    /// How the actors' outputs become actions.
    pub decoding: Decoding,
    /// The evolution strategies' settings ([`Algorithm::Search`] only).
    pub search: SearchConfig,
}

/// How an actor's outputs become the actions played.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
pub enum Decoding {
    /// The outputs are the actions (the paper's).
    #[default]
    Direct,
    /// The outputs at the share positions (`θ`, `η`) are priorities, and the age-aware plan
    /// that greedy and the classical schedulers share (`planner`) serves the tasks in that
    /// order, largest first, on the radio and on each CPU: each CPU filled as far as the
    /// tasks' bits go, full power, flying toward the waiting users. The network learns the
    /// order (an index policy) and no decoded action can leave a CPU idle or over-subscribe
    /// it (C5/C6's proportional scaling, a sharing that loses). The other outputs
    /// are not played. Beyond the paper.
    Ranked,
}

/// Evolution strategies (Salimans et al. 2017): each generation draws `population` antithetic
/// pairs of Gaussian perturbations of the actors' weights, plays every candidate on the same
/// `episodes` seeds (common random numbers), ranks the candidates' mean slot AoI, and moves
/// the weights along the rank-weighted perturbations with Adam.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SearchConfig {
    /// Antithetic pairs per generation.
    pub population: usize,
    /// Perturbation standard deviation, in weight units.
    pub sigma: f64,
    /// Adam's learning rate on the estimated gradient.
    pub learning_rate: f64,
    /// Episodes each candidate plays per generation (the same seeds for all).
    pub episodes: u64,
    /// L2 weight decay per generation.
    pub weight_decay: f64,
}

impl Default for SearchConfig {
    fn default() -> Self {
        SearchConfig {
            population: 16,
            sigma: 0.05,
            learning_rate: 0.02,
            episodes: 1,
            weight_decay: 0.005,
        }
    }
}

/// The baseline whose actions guide the actors.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Demonstrator {
    /// The greedy age-aware heuristic.
    Greedy,
    /// The resource optimiser (`crate::optimiser`): each slot's powers, subchannels, CPU
    /// shares, backhaul powers and flight, solved. A [`GuideMode::Residual`] or
    /// [`GuideMode::Priority`] actor over it with `residual_scale` above 1/2 can change every
    /// one of the paper's decisions, binary choices included (the full-action learners,
    /// docs/full-action.md).
    Optimiser,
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
    /// Residual learning of the demonstrator's order (beyond the paper): the actor's outputs
    /// at the share positions (`θ`, `η`) are not shares but offsets of its priorities
    /// ([`crate::baselines::PriorityOffsets`], `priority_slots` slots of age per unit) — over
    /// greedy, of its CPU order; over the optimiser, of the worth of each user's bits at its
    /// UAV (the UAV's output) and at the HAP (the HAP's), for which the optimiser then solves
    /// the radio, the powers, both CPUs and the flight — and its other outputs correct the
    /// demonstrator's values as in [`GuideMode::Residual`]. The CPUs are then always filled
    /// as the demonstrator fills them, only in the learned order: a per-task share correction cannot avoid leaving a CPU idle or
    /// over-subscribed (which C5/C6 then scale down in proportion, the sharing that loses),
    /// and the order is where the heuristic leaves AoI on the table. Since this composition
    /// is not differentiable, the critics judge the actors' raw outputs (the corrections), and
    /// the composition is part of the environment they learn. The loss is Residual's.
    Priority,
}

impl GuideMode {
    /// Whether the actors learn a correction of the demonstrator (and so start at zero
    /// output), rather than actions of their own.
    pub(crate) fn corrects(self) -> bool {
        matches!(self, GuideMode::Residual | GuideMode::Priority)
    }

    /// Whether the replay buffer keeps the demonstrator's actions beside the agents' (the
    /// actor loss or the played action needs them); a priority correction is composed in the
    /// environment instead.
    pub(crate) fn stores_demonstrations(self) -> bool {
        matches!(self, GuideMode::Clone | GuideMode::Residual)
    }
}

impl Demonstrator {
    /// The demonstrator as a policy.
    pub fn policy(&self) -> Box<dyn crate::Policy> {
        match self {
            Demonstrator::Greedy => Box::new(crate::baselines::GreedyPolicy::default()),
            Demonstrator::Optimiser => Box::new(crate::optimiser::Optimiser::default()),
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
/// heuristic's level (README, "Where learning stands", gives the figures).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct GuideConfig {
    /// Whose actions are demonstrated.
    pub demonstrator: Demonstrator,
    /// How they shape the actors.
    pub mode: GuideMode,
    /// The largest correction in [`GuideMode::Residual`]: the fraction of the way to 0 or 1
    /// an actor's output of ±1 moves a demonstrated share, in `[0, 1]`.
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
            architecture: Architecture::Mlp,
            decoding: Decoding::Direct,
            search: SearchConfig::default(),
        }
    }
}

/// The most weights between two hidden layers (`2^26`).
pub(crate) const MAX_LAYER_WEIGHTS: usize = 1 << 26;
/// The largest replay buffer, in joint transitions.
pub(crate) const MAX_BUFFER: usize = 1_000_000;

impl LearnConfig {
    /// The hidden layers: each of 1 to 65536 units, two consecutive ones at most
    /// [`MAX_LAYER_WEIGHTS`] weights.
    fn check_networks(&self, bad: &mut impl FnMut(&str, String)) {
        let l = self;
        for (name, sizes) in [
            ("actor_hidden", &l.actor_hidden),
            ("critic_hidden", &l.critic_hidden),
        ] {
            if sizes.iter().any(|&n| n == 0 || n > 65_536) {
                bad(
                    name,
                    format!("every layer needs 1 to 65536 units, got {sizes:?}"),
                );
            }
            // Two hidden layers' weights: 2^26 of them is 256 MiB, four copies of each net
            // (with targets and Adam's moments) a GiB.
            if let Some(w) = sizes.windows(2).map(|w| w[0].saturating_mul(w[1])).max()
                && w > MAX_LAYER_WEIGHTS
            {
                bad(
                    name,
                    format!(
                        "two consecutive layers may hold at most {MAX_LAYER_WEIGHTS} weights \
                         (256 MiB), got {w} in {sizes:?}"
                    ),
                );
            }
        }
    }

    /// A shared network's width; a ranked decoding, which plays no demonstrator, unguided.
    fn check_architecture(&self, bad: &mut impl FnMut(&str, String)) {
        if let Architecture::Shared(c) = &self.architecture
            && !(1..=1024).contains(&c.hidden)
        {
            bad(
                "architecture.hidden",
                format!("must be 1 to 1024 units, got {}", c.hidden),
            );
        }
        if self.decoding == Decoding::Ranked && self.guide.is_some() {
            bad(
                "decoding",
                "Ranked plays the actors' order with no demonstrator; remove learn.guide \
                 or use decoding: Direct"
                    .to_owned(),
            );
        }
    }

    /// Every value out of its range, each with its path (relative to `learn`) and the allowed
    /// range; empty if the configuration can train.
    pub fn validate(&self) -> Vec<Issue> {
        let l = self;
        let mut c = Checker::default();
        let mut bad = |path: &str, message: String| c.push(path, message);
        l.check_networks(&mut bad);
        for (name, v) in [
            ("target_every", l.target_every),
            ("actor_every", l.actor_every),
            ("fl_every", l.fl_every),
        ] {
            if v == 0 {
                bad(name, "must be at least 1 (updates), got 0".to_owned());
            }
        }
        if l.buffer > MAX_BUFFER {
            bad(
                "buffer",
                format!(
                    "must be at most {MAX_BUFFER} transitions (the paper's is 50000), got {}",
                    l.buffer
                ),
            );
        }
        if l.batch == 0 || l.buffer < l.batch {
            bad(
                "batch",
                format!(
                    "must be at least 1 and at most buffer ({}), got {}",
                    l.buffer, l.batch
                ),
            );
        }
        l.check_rates(&mut bad);
        l.search.check(&mut bad);
        l.check_architecture(&mut bad);
        if let Some(g) = &l.guide {
            g.check(&mut bad);
        }
        c.issues
    }

    /// The learning rates, the reward scale, the discount, the soft update, the noise and the
    /// gradient clip: each bounded where it stops meaning anything.
    fn check_rates(&self, bad: &mut impl FnMut(&str, String)) {
        let l = self;
        // A learning rate above 1 steps past every weight's scale, a reward scaled by more
        // than 10⁶ overflows the critic's f32 targets.
        for (name, v, max) in [
            ("actor_lr", l.actor_lr, 1.0),
            ("critic_lr", l.critic_lr, 1.0),
            ("reward_scale", l.reward_scale, 1e6),
        ] {
            if !(v.is_finite() && v > 0.0 && v <= max) {
                bad(
                    name,
                    format!("must lie in (0, {}], got {}", readable(max), readable(v)),
                );
            }
        }
        if !(0.0..=1.0).contains(&l.gamma) {
            bad("gamma", format!("must lie in [0, 1], got {}", l.gamma));
        }
        if !(l.tau > 0.0 && l.tau <= 1.0) {
            bad("tau", format!("must lie in (0, 1], got {}", l.tau));
        }
        // The noise is added to actions in [-1, 1]; its decay is a factor per episode.
        for (name, v, max) in [
            ("noise_std", l.noise_std, 100.0),
            ("noise_min", l.noise_min, 100.0),
            ("noise_decay", l.noise_decay, 1.0),
        ] {
            if !(v.is_finite() && (0.0..=max).contains(&v)) {
                bad(
                    name,
                    format!("must lie in [0, {}], got {}", readable(max), readable(v)),
                );
            }
        }
        if let Some(g) = l.max_grad_norm
            && !(g.is_finite() && g > 0.0 && g <= 1e12)
        {
            bad(
                "max_grad_norm",
                format!("must lie in (0, 1e12] (or None), got {}", readable(g)),
            );
        }
    }
}

impl GuideConfig {
    fn check(&self, bad: &mut impl FnMut(&str, String)) {
        if !(self.q_weight.is_finite() && (0.0..=1e6).contains(&self.q_weight)) {
            bad(
                "guide.q_weight",
                format!("must lie in [0, 1e6], got {}", readable(self.q_weight)),
            );
        }
        // A correction moves a share at most all the way to 0 or 1.
        if !(self.residual_scale.is_finite() && (0.0..=1.0).contains(&self.residual_scale)) {
            bad(
                "guide.residual_scale",
                format!("must lie in [0, 1], got {}", readable(self.residual_scale)),
            );
        }
    }
}

impl SearchConfig {
    fn check(&self, bad: &mut impl FnMut(&str, String)) {
        if !(1..=4096).contains(&self.population) {
            bad(
                "search.population",
                format!("must be 1 to 4096 pairs, got {}", self.population),
            );
        }
        if !(1..=1000).contains(&self.episodes) {
            bad(
                "search.episodes",
                format!("must be 1 to 1000 episodes, got {}", self.episodes),
            );
        }
        // Perturbations and steps of the weights themselves, which start within ±1; the
        // gradient estimate divides by σ, in f32, so it must stay well above f32's least.
        for (name, v, min) in [
            ("search.sigma", self.sigma, 1e-6),
            (
                "search.learning_rate",
                self.learning_rate,
                f64::MIN_POSITIVE,
            ),
        ] {
            if !(v.is_finite() && v >= min && v <= 100.0) {
                let low = if min > f64::MIN_POSITIVE {
                    format!("[{}", readable(min))
                } else {
                    "(0".to_owned()
                };
                bad(
                    name,
                    format!("must lie in {low}, 100], got {}", readable(v)),
                );
            }
        }
        if !(self.weight_decay.is_finite() && (0.0..1.0).contains(&self.weight_decay)) {
            bad(
                "search.weight_decay",
                format!("must lie in [0, 1), got {}", self.weight_decay),
            );
        }
    }
}
