//! # ntnsim-agents: policies
//!
//! One [`Policy`] trait: given the environment at a decision epoch, write one action vector per
//! agent — or, for the policies that read the world and not the observations, the slot's
//! [`Decision`] by id ([`Policy::decide`], the sparse path runs take). Baselines live in [`baselines`]: [`baselines::RandomPolicy`],
//! [`baselines::GreedyPolicy`] (MODEL.md's age-aware heuristic) and
//! [`baselines::FullPower`] (the paper's Baseline 1, wrapping any policy). The paper's Baseline
//! 2 (the Fixed transmission mode) is a world setting, usable with any policy. The classical
//! AoI schedulers (MaxAge, MaxWeight, Whittle, age drop per cycle) are in [`classical`]; they
//! and greedy share one plan ([`planner`]) and differ in the order they serve users in. The
//! resource optimiser ([`optimiser`]) solves each slot's allocation instead. The
//! learned agents (MADDPG, P2P-VFRL, evolution strategies) are in [`learned`]; [`registry`]
//! names, parses and builds every policy ([`PolicySpec`]); [`episode`] plays one in an
//! environment; [`interface`] turns an outside learner's structured actions into the paper's.

#![warn(missing_docs)]

pub mod baselines;
pub mod classical;
pub mod episode;
pub mod generalist;
pub mod interface;
pub mod learned;
pub mod lockstep;
pub mod optimiser;
pub mod planner;
pub mod registry;

pub use registry::{BUILT_INS, BuiltIn, PolicySpec, Registry, Role, UnknownPolicy};

use ntnsim_env::{Decision, Env};

/// A policy for every agent of an environment. `Send`, so that an environment holding one (the
/// Python package's) can move between threads.
pub trait Policy: Send {
    /// A short name for reports (`"greedy"`).
    fn name(&self) -> &str;

    /// Called at the start of each episode with the episode's seed.
    fn reset(&mut self, seed: u64) {
        let _ = seed;
    }

    /// Writes one action vector per agent into `actions` (sized by [`action_buffers`]).
    fn act(&mut self, env: &Env, actions: &mut [Vec<f32>]);

    /// The sparse path: writes the slot's [`Decision`] (what [`Policy::act`] would write,
    /// addressed by id) and returns `true`; or returns `false`, changing nothing, for a
    /// policy that has only the dense path (the default). A policy that decides must not
    /// read the observations: runs play it with them off ([`Env::set_observing`]), and
    /// [`Env::step_decision`] must reach the same bytes as [`Env::step`] with its `act`.
    fn decide(&mut self, env: &Env, decision: &mut Decision) -> bool {
        let _ = (env, decision);
        false
    }

    /// Told by Baseline 1 ([`baselines::FullPower`]) that every power it chooses will be
    /// played at its maximum: a policy that plans around its powers (the resource optimiser)
    /// plans for those instead. The default ignores it.
    fn fix_full_power(&mut self) {}

    /// What the policy's solver did since the episode began, for a policy that solves a
    /// problem each slot (the resource optimiser); `None` for the others.
    fn solve_counts(&self) -> Option<optimiser::SolveCounts> {
        None
    }

    /// The actor networks the policy acts through, for batched evaluation
    /// ([`lockstep::Lockstep`]: one forward pass a slot over many worlds); `None` (the
    /// default) for a policy without any.
    fn actors(&mut self) -> Option<&mut dyn Actors> {
        None
    }
}

/// The actor networks of a learned policy, which batched evaluation runs once for many worlds
/// ([`lockstep::Lockstep`]) and hands each world's outputs back.
pub trait Actors {
    /// One network per agent, in the environment's agent order; each reads that agent's
    /// observation.
    fn nets(&self) -> &[learned::architecture::Net];

    /// Agent `agent`'s network outputs for the next [`Policy::act`], computed elsewhere from
    /// this slot's observation (bit for bit what its own forward pass gives): that act uses
    /// them instead of its forward pass, once.
    fn set_outputs(&mut self, agent: usize, outputs: &[f32]);
}

impl<P: Policy + ?Sized> Policy for Box<P> {
    fn name(&self) -> &str {
        (**self).name()
    }

    fn reset(&mut self, seed: u64) {
        (**self).reset(seed);
    }

    fn act(&mut self, env: &Env, actions: &mut [Vec<f32>]) {
        (**self).act(env, actions);
    }

    fn decide(&mut self, env: &Env, decision: &mut Decision) -> bool {
        (**self).decide(env, decision)
    }

    fn fix_full_power(&mut self) {
        (**self).fix_full_power();
    }

    fn solve_counts(&self) -> Option<optimiser::SolveCounts> {
        (**self).solve_counts()
    }

    fn actors(&mut self) -> Option<&mut dyn Actors> {
        (**self).actors()
    }
}

/// Action vectors of the right sizes for `env`'s agents, filled with zeros.
pub fn action_buffers(env: &Env) -> Vec<Vec<f32>> {
    env.agents()
        .iter()
        .map(|a| vec![0.0; a.action_size])
        .collect()
}
