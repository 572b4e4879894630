//! Baseline policies (MODEL.md, "Agents").

use ntnsim_engine::{RandomStreams, StreamRng};
use ntnsim_env::{Decision, Env};
use rand::RngExt;
use rand_distr::{Distribution, StandardNormal};

use crate::Policy;
pub use crate::planner::PriorityOffsets;
use crate::planner::{Planner, Ranking};

/// The `"policy"` stream of the episode's seed, from which the trivial baselines draw every
/// action value independently.
#[derive(Debug, Clone)]
struct ValueStream(StreamRng);

impl Default for ValueStream {
    fn default() -> Self {
        ValueStream(RandomStreams::new(0).stream("policy"))
    }
}

impl ValueStream {
    fn reset(&mut self, seed: u64) {
        self.0 = RandomStreams::new(seed).stream("policy");
    }

    /// Every value of every action drawn by `draw`, in agent then position order.
    fn fill(&mut self, actions: &mut [Vec<f32>], mut draw: impl FnMut(&mut StreamRng) -> f32) {
        for v in actions.iter_mut().flatten() {
            *v = draw(&mut self.0);
        }
    }
}

/// Every action value uniform in `[-1, 1]`, from the `"policy"` stream of the episode's seed.
#[derive(Debug, Clone, Default)]
pub struct RandomPolicy {
    stream: ValueStream,
}

impl RandomPolicy {
    /// Its name in reports, scenarios' `--policy` and the registry.
    pub const NAME: &'static str = "random";
}

impl Policy for RandomPolicy {
    fn name(&self) -> &str {
        Self::NAME
    }

    fn reset(&mut self, seed: u64) {
        self.stream.reset(seed);
    }

    fn act(&mut self, _env: &Env, actions: &mut [Vec<f32>]) {
        self.stream
            .fill(actions, |rng| rng.random::<f32>() * 2.0 - 1.0);
    }
}

/// The centroid rule's flight over another policy: every UAV flies as the shared plan flies
/// it (toward the AoI-weighted centroid of its waiting users, and down; MODEL.md, the greedy
/// heuristic's step 8), every other decision is the inner policy's. Played beside the inner
/// policy on paired seeds it measures what that policy's own flight is worth: the paper's
/// trajectory claim on any policy that flies by its own decision.
#[derive(Debug, Clone)]
pub struct CentroidFlight<P> {
    /// The policy whose other decisions are kept.
    pub inner: P,
    name: String,
    planner: Planner,
    plan: Decision,
}

/// The prefix that composes the centroid rule's flight over a policy: `centroid+NAME`.
pub const CENTROID_PREFIX: &str = "centroid+";

impl<P: Policy> CentroidFlight<P> {
    /// The centroid rule's flight over `inner`, named `centroid+<inner>`.
    pub fn new(inner: P) -> CentroidFlight<P> {
        let name = format!("{CENTROID_PREFIX}{}", inner.name());
        CentroidFlight {
            inner,
            name,
            planner: Planner::default(),
            plan: Decision::default(),
        }
    }

    /// The centroid rule's velocities for this slot, into `self.plan`.
    fn plan_flight(&mut self, env: &Env) {
        self.planner
            .decide(env, Ranking::Greedy(None), &mut self.plan);
    }
}

impl<P: Policy> Policy for CentroidFlight<P> {
    fn name(&self) -> &str {
        &self.name
    }

    fn reset(&mut self, seed: u64) {
        self.inner.reset(seed);
    }

    fn act(&mut self, env: &Env, actions: &mut [Vec<f32>]) {
        self.inner.act(env, actions);
        self.plan_flight(env);
        let layout = env.layout();
        for (a, v) in actions.iter_mut().zip(&self.plan.velocity) {
            for (axis, &value) in v.iter().enumerate() {
                a[layout.velocity(axis)] = value;
            }
        }
    }

    fn decide(&mut self, env: &Env, decision: &mut Decision) -> bool {
        if !self.inner.decide(env, decision) {
            return false;
        }
        self.plan_flight(env);
        decision.velocity.clone_from(&self.plan.velocity);
        true
    }

    fn fix_full_power(&mut self) {
        self.inner.fix_full_power();
    }

    fn solve_counts(&self) -> Option<crate::optimiser::SolveCounts> {
        self.inner.solve_counts()
    }

    fn actors(&mut self) -> Option<&mut dyn crate::Actors> {
        self.inner.actors()
    }
}

/// Every action value 0, the middle of its range: every link of a served user chosen at half
/// power, half of each task's bits to each CPU, the UAVs hovering, the backhaul at half power.
/// The "zero action" of the trivial baselines a learned result stands beside.
#[derive(Debug, Clone, Copy, Default)]
pub struct ZeroPolicy;

impl ZeroPolicy {
    /// Its name in reports, scenarios' `--policy` and the registry.
    pub const NAME: &'static str = "zero";
}

impl Policy for ZeroPolicy {
    fn name(&self) -> &str {
        Self::NAME
    }

    fn reset(&mut self, _seed: u64) {}

    fn act(&mut self, _env: &Env, actions: &mut [Vec<f32>]) {
        actions.iter_mut().for_each(|a| a.fill(0.0));
    }
}

/// Every action value `N(0, σ²)` with `σ` = [`NoisePolicy::STD`], clipped to `[-1, 1]`, from
/// the `"policy"` stream of the episode's seed: what an untrained actor with small outputs
/// plays, the "small noise" trivial baseline.
#[derive(Debug, Clone, Default)]
pub struct NoisePolicy {
    stream: ValueStream,
}

impl NoisePolicy {
    /// Its name in reports, scenarios' `--policy` and the registry.
    pub const NAME: &'static str = "noise";
    /// The noise's standard deviation, in action units.
    pub const STD: f32 = 0.1;
}

impl Policy for NoisePolicy {
    fn name(&self) -> &str {
        Self::NAME
    }

    fn reset(&mut self, seed: u64) {
        self.stream.reset(seed);
    }

    fn act(&mut self, _env: &Env, actions: &mut [Vec<f32>]) {
        self.stream.fill(actions, |rng| {
            let n: f32 = StandardNormal.sample(rng);
            (Self::STD * n).clamp(-1.0, 1.0)
        });
    }
}

/// The prefix that composes Baseline 1 over a policy: `full_power+NAME`.
pub const FULL_POWER_PREFIX: &str = "full_power+";

/// Baseline 1's own name: full power over random decisions, the paper's.
pub const BASELINE_ONE_NAME: &str = "full_power";

/// The name of Baseline 1 over the policy named `inner`: `full_power+NAME`, and over random
/// (the paper's Baseline 1 itself) [`BASELINE_ONE_NAME`].
pub fn full_power_name(inner: &str) -> String {
    if inner == RandomPolicy::NAME {
        BASELINE_ONE_NAME.to_owned()
    } else {
        format!("{FULL_POWER_PREFIX}{inner}")
    }
}

/// The paper's Baseline 1: full transmit power for users and UAVs, everything else as the
/// inner policy chooses (the paper's: random; any policy composes, e.g. MaxAge at full power).
#[derive(Debug, Clone)]
pub struct FullPower<P> {
    /// The policy whose other decisions are kept.
    pub inner: P,
    name: String,
}

impl<P: Policy> FullPower<P> {
    /// Baseline 1 over `inner`: named `full_power` over random (the paper's), else
    /// `full_power+<inner>`.
    pub fn new(mut inner: P) -> FullPower<P> {
        inner.fix_full_power();
        let name = full_power_name(inner.name());
        FullPower { inner, name }
    }
}

impl Default for FullPower<RandomPolicy> {
    fn default() -> Self {
        FullPower::new(RandomPolicy::default())
    }
}

impl<P: Policy> Policy for FullPower<P> {
    fn name(&self) -> &str {
        &self.name
    }

    fn reset(&mut self, seed: u64) {
        self.inner.reset(seed);
    }

    fn act(&mut self, env: &Env, actions: &mut [Vec<f32>]) {
        self.inner.act(env, actions);
        let layout = env.layout();
        let cfg = env.config();
        let uavs = cfg.uavs.count;
        for a in actions.iter_mut().take(uavs) {
            for m in 0..cfg.users.count {
                for n in 0..cfg.radio.subchannels {
                    a[layout.power(m, n)] = 1.0;
                }
            }
        }
        for u in 0..uavs {
            actions[uavs][layout.backhaul_power(u)] = 1.0;
        }
    }

    fn decide(&mut self, env: &Env, decision: &mut Decision) -> bool {
        if !self.inner.decide(env, decision) {
            return false;
        }
        decision.links.iter_mut().for_each(|l| l.power = 1.0);
        decision.backhaul_power.fill(1.0);
        true
    }

    fn solve_counts(&self) -> Option<crate::optimiser::SolveCounts> {
        self.inner.solve_counts()
    }

    fn actors(&mut self) -> Option<&mut dyn crate::Actors> {
        self.inner.actors()
    }
}

/// MODEL.md's age-aware heuristic, the paper-era bar a learned policy must clear: the shared
/// plan of [`crate::planner`] with users ranked as MODEL.md says —
/// - the users with the largest AoI are served first on the radio (then the oldest task);
/// - UAV and HAP CPU go to the oldest task first (earliest generation), each as far as its
///   expected bits fill the capacity, rather than in proportion;
/// - full power; each UAV flies toward the AoI-weighted centroid of its waiting users and
///   descends toward its lowest altitude.
///
/// [`GreedyPolicy::act_with_priorities`] plays the same heuristic with its CPU order shifted
/// by given offsets: the residual actors of [`crate::learned::config::GuideMode::Priority`]
/// learn those.
#[derive(Debug, Clone, Default)]
pub struct GreedyPolicy {
    planner: Planner,
}

impl GreedyPolicy {
    /// Its name in reports, scenarios' `--policy` and the registry.
    pub const NAME: &'static str = "greedy";

    /// The heuristic with its UAV and HAP CPU orders shifted by `priorities` (see
    /// [`PriorityOffsets`]); every other decision is the plain heuristic's. Whatever the
    /// offsets, each CPU is filled as the plain heuristic fills it, only in another order.
    pub fn act_with_priorities(
        &mut self,
        env: &Env,
        priorities: PriorityOffsets<'_>,
        actions: &mut [Vec<f32>],
    ) {
        self.planner
            .plan(env, Ranking::Greedy(Some(priorities)), actions);
    }
}

impl Policy for GreedyPolicy {
    fn name(&self) -> &str {
        Self::NAME
    }

    fn act(&mut self, env: &Env, actions: &mut [Vec<f32>]) {
        self.planner.plan(env, Ranking::Greedy(None), actions);
    }

    fn decide(&mut self, env: &Env, decision: &mut Decision) -> bool {
        self.planner.decide(env, Ranking::Greedy(None), decision);
        true
    }
}
