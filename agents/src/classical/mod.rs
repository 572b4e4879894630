//! The classical AoI schedulers (MaxAge, MaxWeight, Whittle, age drop per cycle): the
//! yardstick a learned policy is held to, beside MODEL.md's greedy.
//!
//! Each is the shared plan of [`crate::planner`] with users served in the order of an
//! [`index::IndexRule`] at every decision — subchannels, UAV CPU, HAP CPU — and greedy's
//! radio details (orthogonal first, best subchannel, full power) and trajectories, of which the
//! AoI literature says nothing. The rules and their derivations are in [`index`].

pub mod index;

use ntnsim_env::{Decision, Env};

use crate::Policy;
use crate::planner::{Planner, Ranking};
use index::IndexRule;

/// A classical scheduler: the shared plan, ranked by one rule.
#[derive(Debug, Clone)]
pub struct IndexPolicy {
    rule: IndexRule,
    planner: Planner,
}

impl IndexPolicy {
    /// The scheduler of `rule`.
    pub fn new(rule: IndexRule) -> IndexPolicy {
        IndexPolicy {
            rule,
            planner: Planner::default(),
        }
    }

    /// Its rule.
    pub fn rule(&self) -> IndexRule {
        self.rule
    }
}

impl Policy for IndexPolicy {
    fn name(&self) -> &str {
        self.rule.name()
    }

    fn act(&mut self, env: &Env, actions: &mut [Vec<f32>]) {
        self.planner.plan(env, Ranking::Index(self.rule), actions);
    }

    fn decide(&mut self, env: &Env, decision: &mut Decision) -> bool {
        self.planner
            .decide(env, Ranking::Index(self.rule), decision);
        true
    }
}
