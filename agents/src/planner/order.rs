//! The orders the plan serves users in: by a learned agent's scores at the share positions, by
//! a classical rule's key, or by a [`TaskScorer`]'s score of each task's features. Every sort
//! is total (ties to the lower user index or to the order given, sorts are stable), so a run
//! is deterministic.

use ntnsim_env::Env;
use ntnsim_models::world::World;

use super::{Cpu, index_inputs};
use crate::classical::index::{IndexInputs, IndexRule};

/// Which decision of the plan a task is ranked for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Stage {
    /// Who takes the UAV's subchannels first.
    Radio,
    /// Who gets the UAV's CPU first.
    UavCpu,
    /// Who gets the HAP's CPU first.
    HapCpu,
    /// How strongly each waiting user pulls its UAV (a weight, not an order: see the plan's
    /// motion).
    Steer,
}

/// Scores each pending task at each decision; the plan serves the largest first.
pub trait TaskScorer {
    /// User `m`'s pending task at `stage`, with what the index rules read of it (at the UAV's
    /// CPU for [`Stage::Radio`], [`Stage::UavCpu`] and [`Stage::Steer`], the HAP's for
    /// [`Stage::HapCpu`]).
    fn score(&self, world: &World, m: usize, stage: Stage, inputs: &IndexInputs) -> f64;
}

/// Sorts `users` (stably) by the score in `scores` at each one's task's share position for
/// `cpu`, largest first; users without a task last. `keys` is reused from slot to slot.
pub(super) fn sort_by_score(
    world: &World,
    scores: &[f32],
    cpu: Cpu,
    env: &Env,
    users: &mut [usize],
    keys: &mut Vec<f64>,
) {
    let layout = env.layout();
    let tasks_per_user = world.config().tasks.tasks_per_user;
    keys.clear();
    keys.resize(world.users().len(), f64::NEG_INFINITY);
    for &m in users.iter() {
        if let Some(t) = world.users()[m].task.as_ref() {
            let s = t.id().share_index(tasks_per_user);
            let at = match cpu {
                Cpu::Uav => layout.uav_share(m, s),
                Cpu::Hap => layout.hap_share(m, s),
            };
            // A NaN score (a diverged network) ranks last, never first.
            keys[m] = scores.get(at).map_or(f64::NEG_INFINITY, |&x| {
                if x.is_nan() {
                    f64::NEG_INFINITY
                } else {
                    f64::from(x)
                }
            });
        }
    }
    let keys = &*keys;
    users.sort_by(|&x, &y| keys[y].total_cmp(&keys[x]));
}

/// Sorts `users` by `rule`'s key for `cpu`, largest first; users without a task last; ties
/// to the lower index (so the order is total and the run deterministic). Each key is computed
/// once, into `keys` (indexed by user, reused from slot to slot).
pub(super) fn sort_by_index(
    world: &World,
    rule: IndexRule,
    cpu: Cpu,
    users: &mut [usize],
    keys: &mut Vec<Option<[f64; 3]>>,
) {
    keys.clear();
    keys.resize(world.users().len(), None);
    for &m in users.iter() {
        keys[m] = index_inputs(world, m, cpu).map(|i| rule.key(&i));
    }
    let keys = &*keys;
    users.sort_by(|&x, &y| match (keys[x], keys[y]) {
        (Some(kx), Some(ky)) => ky
            .iter()
            .zip(&kx)
            .map(|(b, a)| b.total_cmp(a))
            .find(|o| o.is_ne())
            .unwrap_or(std::cmp::Ordering::Equal)
            .then(x.cmp(&y)),
        (Some(_), None) => std::cmp::Ordering::Less,
        (None, Some(_)) => std::cmp::Ordering::Greater,
        (None, None) => x.cmp(&y),
    });
}

/// Sorts `users` (stably) by `scorer`'s score of each one's task at `stage`, largest first;
/// users without a task, and NaN scores, last.
pub(super) fn sort_by_scorer(
    world: &World,
    scorer: &dyn TaskScorer,
    stage: Stage,
    users: &mut [usize],
    keys: &mut Vec<f64>,
) {
    let cpu = match stage {
        Stage::Radio | Stage::UavCpu | Stage::Steer => Cpu::Uav,
        Stage::HapCpu => Cpu::Hap,
    };
    keys.clear();
    keys.resize(world.users().len(), f64::NEG_INFINITY);
    for &m in users.iter() {
        if let Some(inputs) = index_inputs(world, m, cpu) {
            let x = scorer.score(world, m, stage, &inputs);
            keys[m] = if x.is_nan() { f64::NEG_INFINITY } else { x };
        }
    }
    let keys = &*keys;
    users.sort_by(|&x, &y| keys[y].total_cmp(&keys[x]));
}
