//! The played actions of [`GuideMode::Priority`] actors: the demonstrator's plan with its
//! order shifted by the actors' share outputs — greedy's CPU order, or the resource
//! optimiser's worths (radio, powers, both CPUs and flight solved for the shifted worths) —
//! its other values corrected as a residual.
//!
//! The composition needs the world (each task's generation slot, the bits the CPUs will see),
//! so, unlike [`GuideMode::Residual`]'s, it is no tensor operation: the critics judge the
//! actors' raw corrections, and this composition is part of the environment they learn.

use ntnsim_env::Env;

use super::config::{Demonstrator, GuideConfig, GuideMode};
use super::guide::residual_value;
use crate::Policy;
use crate::baselines::{GreedyPolicy, PriorityOffsets};
use crate::optimiser::{Optimiser, SolveCounts};

/// Turns the actors' corrections into the actions played in the environment.
#[derive(Debug, Clone)]
pub struct PriorityComposer {
    base: Base,
    residual_scale: f64,
    priority_slots: f64,
}

/// The plan whose order the offsets shift.
#[derive(Debug, Clone)]
enum Base {
    Greedy(Box<GreedyPolicy>),
    Optimiser(Box<Optimiser>),
}

impl PriorityComposer {
    /// The composer of `guide`, if its mode is [`GuideMode::Priority`].
    pub fn of(guide: Option<&GuideConfig>) -> Option<PriorityComposer> {
        let g = guide.filter(|g| g.mode == GuideMode::Priority)?;
        Some(PriorityComposer::new(
            g.demonstrator,
            g.residual_scale,
            g.priority_slots,
        ))
    }

    /// The composer over `demonstrator`, its corrections moving values by up to
    /// `residual_scale` and its offsets worth `priority_slots` slots of age per unit.
    pub fn new(
        demonstrator: Demonstrator,
        residual_scale: f64,
        priority_slots: f64,
    ) -> PriorityComposer {
        let base = match demonstrator {
            Demonstrator::Greedy => Base::Greedy(Box::default()),
            Demonstrator::Optimiser => Base::Optimiser(Box::default()),
        };
        PriorityComposer {
            base,
            residual_scale,
            priority_slots,
        }
    }

    /// Called at the start of each episode.
    pub fn reset(&mut self, seed: u64) {
        match &mut self.base {
            Base::Greedy(g) => g.reset(seed),
            Base::Optimiser(o) => o.reset(seed),
        }
    }

    /// Tells the demonstrator its powers will be played at the maximum (Baseline 1 over the
    /// trained policy).
    pub fn fix_full_power(&mut self) {
        if let Base::Optimiser(o) = &mut self.base {
            o.fix_full_power();
        }
    }

    /// The optimiser's solve counts, over the optimiser.
    pub fn solve_counts(&self) -> Option<SolveCounts> {
        match &self.base {
            Base::Optimiser(o) => o.solve_counts(),
            Base::Greedy(_) => None,
        }
    }

    /// Writes into `out` the actions played for the actors' `corrections` (one vector per
    /// agent, laid out as its action): at the share positions the demonstrator's order shifted
    /// by the corrections; elsewhere its values moved by them as [`residual_value`] says.
    pub fn compose(&mut self, env: &Env, corrections: &[Vec<f32>], out: &mut [Vec<f32>]) {
        let priorities = PriorityOffsets {
            offsets: corrections,
            slots: self.priority_slots,
        };
        match &mut self.base {
            Base::Greedy(g) => g.act_with_priorities(env, priorities, out),
            Base::Optimiser(o) => o.act_with_offsets(env, priorities, out),
        }
        let layout = env.layout();
        let uavs = env.config().uavs.count;
        for (i, (played, correction)) in out.iter_mut().zip(corrections).enumerate() {
            let shares = if i < uavs {
                layout.uav_shares()
            } else {
                layout.hap_shares()
            };
            for (k, (p, &c)) in played.iter_mut().zip(correction).enumerate() {
                if !shares.contains(&k) {
                    *p = residual_value(*p, self.residual_scale, c);
                }
            }
        }
    }
}
