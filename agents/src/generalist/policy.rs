//! The learned index as a policy: the shared plan of [`crate::planner`] (greedy's radio
//! details, CPU fills, trajectories) with every decision's order set by the network's score
//! of each task's features. It is the classical schedulers' family with a learned key, so it
//! runs the sparse path (no observation vectors) at any network size.

use ntnsim_env::{Decision, Env};
use ntnsim_models::world::World;

use super::features::{SlotContext, WorldContext, task_inputs};
use super::net::IndexNet;
use crate::Policy;
use crate::classical::index::IndexInputs;
use crate::planner::{Planner, Ranking, Stage, TaskScorer};

/// A policy ranking every decision by an [`IndexNet`].
#[derive(Debug, Clone)]
pub struct LearnedIndexPolicy {
    name: String,
    net: IndexNet,
    planner: Planner,
}

/// One slot's scorer: the network and the slot's context.
struct Scoring<'a> {
    net: &'a IndexNet,
    slot: SlotContext,
}

impl<'a> Scoring<'a> {
    /// The scorer of `net` at `world`'s current slot.
    fn of(net: &'a IndexNet, world: &World) -> Scoring<'a> {
        Scoring {
            net,
            slot: SlotContext::of(world, WorldContext::of(world.config())),
        }
    }
}

impl TaskScorer for Scoring<'_> {
    fn score(&self, world: &World, m: usize, stage: Stage, inputs: &IndexInputs) -> f64 {
        self.net
            .score(&task_inputs(world, m, stage, inputs, &self.slot), stage)
    }
}

impl LearnedIndexPolicy {
    /// The policy of `net`, reported as `name`.
    pub fn new(name: impl Into<String>, net: IndexNet) -> LearnedIndexPolicy {
        LearnedIndexPolicy {
            name: name.into(),
            net,
            planner: Planner::default(),
        }
    }

    /// Its network.
    pub fn net(&self) -> &IndexNet {
        &self.net
    }
}

impl Policy for LearnedIndexPolicy {
    fn name(&self) -> &str {
        &self.name
    }

    fn act(&mut self, env: &Env, actions: &mut [Vec<f32>]) {
        let scoring = Scoring::of(&self.net, env.world());
        self.planner.plan(env, Ranking::Scorer(&scoring), actions);
    }

    fn decide(&mut self, env: &Env, decision: &mut Decision) -> bool {
        let scoring = Scoring::of(&self.net, env.world());
        self.planner
            .decide(env, Ranking::Scorer(&scoring), decision);
        true
    }
}
