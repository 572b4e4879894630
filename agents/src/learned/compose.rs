//! What turns actors' outputs into the actions played, where that is not the identity: the
//! [`GuideMode::Priority`](super::config::GuideMode::Priority) composition with greedy or the optimiser ([`PriorityComposer`]) or the
//! [`Decoding::Ranked`] plan served in the actors' order. Both need the world (tasks, gains,
//! the bits the CPUs will see), so neither is a tensor operation: the critics judge the
//! actors' raw outputs, and the composition is part of the environment they learn.

use ntnsim_env::Env;

use super::config::{Decoding, GuideConfig};
use super::priority::PriorityComposer;
use crate::planner::{Planner, Ranking};

/// A composition of outputs into actions.
#[derive(Debug, Clone)]
pub(crate) enum Composer {
    /// The demonstrator (greedy or the optimiser) with its order shifted by the outputs.
    Priority(PriorityComposer),
    /// The shared plan in the order of the outputs' share positions.
    Ranked(Box<Planner>),
}

impl Composer {
    /// The composer a configuration needs, if any.
    pub fn of(guide: Option<&GuideConfig>, decoding: Decoding) -> Option<Composer> {
        match decoding {
            Decoding::Ranked => Some(Composer::Ranked(Box::default())),
            Decoding::Direct => PriorityComposer::of(guide).map(Composer::Priority),
        }
    }

    /// Called at the start of each episode.
    pub fn reset(&mut self, seed: u64) {
        if let Composer::Priority(p) = self {
            p.reset(seed);
        }
    }

    /// Tells the composer's demonstrator its powers will be played at the maximum.
    pub fn fix_full_power(&mut self) {
        if let Composer::Priority(p) = self {
            p.fix_full_power();
        }
    }

    /// The demonstrator's solve counts, if it solves.
    pub fn solve_counts(&self) -> Option<crate::optimiser::SolveCounts> {
        match self {
            Composer::Priority(p) => p.solve_counts(),
            Composer::Ranked(_) => None,
        }
    }

    /// Writes into `out` the actions played for the actors' `outputs` (one per agent).
    pub fn compose(&mut self, env: &Env, outputs: &[Vec<f32>], out: &mut [Vec<f32>]) {
        match self {
            Composer::Priority(p) => p.compose(env, outputs, out),
            Composer::Ranked(planner) => planner.plan(env, Ranking::Scores(outputs), out),
        }
    }
}
