//! The played actions of [`GuideMode::Priority`] actors: the greedy heuristic with its CPU
//! order shifted by the actors' share outputs, its other values corrected as a residual.
//!
//! The composition needs the world (each task's generation slot, the bits the CPUs will see),
//! so, unlike [`GuideMode::Residual`]'s, it is no tensor operation: the critics judge the
//! actors' raw corrections, and this composition is part of the environment they learn.

use ntnsim_env::Env;

use super::config::{Demonstrator, GuideConfig, GuideMode};
use super::guide::residual_value;
use crate::Policy;
use crate::baselines::{GreedyPolicy, PriorityOffsets};

/// Turns the actors' corrections into the actions played in the environment.
#[derive(Debug, Clone)]
pub struct PriorityComposer {
    greedy: GreedyPolicy,
    residual_scale: f64,
    priority_slots: f64,
}

impl PriorityComposer {
    /// The composer of `guide`, if its mode is [`GuideMode::Priority`].
    pub fn of(guide: Option<&GuideConfig>) -> Option<PriorityComposer> {
        let g = guide.filter(|g| g.mode == GuideMode::Priority)?;
        // `GuideConfig::check` refuses a priority guide over any other demonstrator.
        let greedy = match g.demonstrator {
            Demonstrator::Greedy | Demonstrator::Optimiser => GreedyPolicy::default(),
        };
        Some(PriorityComposer {
            greedy,
            residual_scale: g.residual_scale,
            priority_slots: g.priority_slots,
        })
    }

    /// Called at the start of each episode.
    pub fn reset(&mut self, seed: u64) {
        self.greedy.reset(seed);
    }

    /// Writes into `out` the actions played for the actors' `corrections` (one vector per
    /// agent, laid out as its action): at the share positions the greedy CPU order shifted by
    /// the corrections; elsewhere greedy's values moved by them as [`residual_value`] says.
    pub fn compose(&mut self, env: &Env, corrections: &[Vec<f32>], out: &mut [Vec<f32>]) {
        let priorities = PriorityOffsets {
            offsets: corrections,
            slots: self.priority_slots,
        };
        self.greedy.act_with_priorities(env, priorities, out);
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
