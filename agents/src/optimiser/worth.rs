//! The objective's worth of a bit (MODEL.md "The slot's allocation problem", objective):
//! `v_m` per user, what every stage of the solve weighs a user's bits by, and its shifts by a
//! learned policy's offsets (the full-action learners' `Priority` guide, docs/full-action.md).

use ntnsim_env::Env;
use ntnsim_models::world::World;

use super::Optimiser;
use crate::Policy;
use crate::classical::index::IndexInputs;
use crate::planner::{Cpu, PriorityOffsets, index_inputs};

impl Optimiser {
    /// `v_m` of every user's pending task (0 without one), shifted by `shifts` where set.
    pub(super) fn rate_worth(&mut self, world: &World) {
        self.worth.clear();
        self.worth.extend((0..world.users().len()).map(|m| {
            let size = world.users()[m].task.as_ref().map_or(1, |t| t.size_bits());
            index_inputs(world, m, Cpu::Uav).map_or(0.0, |i| worth_per_bit(&i, size))
        }));
        self.hap_worth.clone_from(&self.worth);
        for (m, &(at_uav, at_hap)) in self.shifts.iter().enumerate() {
            if self.worth[m] > 0.0 {
                self.worth[m] = (self.worth[m] + at_uav).max(MIN_SHIFTED_WORTH);
                self.hap_worth[m] = (self.hap_worth[m] + at_hap).max(MIN_SHIFTED_WORTH);
            }
        }
    }

    /// The optimiser's action with every user's worth shifted by learned offsets (the
    /// actors of a `Priority` guide over the optimiser): user `m`'s bits are worth
    /// `v_m + slots · o` at its UAV — `o` its serving UAV's output at the share position of
    /// `m`'s task — and `v_m + slots · o'` at the HAP (`o'` the HAP's output there), at least
    /// [`MIN_SHIFTED_WORTH`]; every stage then solves for those worths. Offsets of 0 give
    /// [`Policy::act`]'s action.
    pub fn act_with_offsets(
        &mut self,
        env: &Env,
        offsets: PriorityOffsets<'_>,
        actions: &mut [Vec<f32>],
    ) {
        let world = env.world();
        let (layout, uavs) = (env.layout(), world.uavs().len());
        let tasks_per_user = world.config().tasks.tasks_per_user;
        let read = |agent: usize, k: usize| {
            let o = offsets.offsets.get(agent).and_then(|a| a.get(k)).copied();
            offsets.slots * f64::from(o.unwrap_or(0.0))
        };
        self.shifts.clear();
        self.shifts
            .extend(world.users().iter().enumerate().map(|(m, user)| {
                let Some(task) = user.task.as_ref() else {
                    return (0.0, 0.0);
                };
                let s = task.id().share_index(tasks_per_user);
                let at_uav = user
                    .serving
                    .map_or(0.0, |u| read(u.index(), layout.uav_share(m, s)));
                (at_uav, read(uavs, layout.hap_share(m, s)))
            }));
        self.act(env, actions);
        self.shifts.clear();
    }
}

/// `v_m`, the worth of one of a task's bits: its user's age `h + 1` (an older user's bits
/// first, MaxAge's order, the best classical rule on the paper's scenario), then among users
/// of equal age the drop `d` a completion buys and fewer bits left: `h + 1 + d/(2(h+2)) −
/// r/(4α)` (`α` the task's size), whose two small terms lie in `[0, ½)` and `(−¼, 0]`, so they only break ties of
/// the integer age.
pub(super) fn worth_per_bit(i: &IndexInputs, task_bits: u64) -> f64 {
    let h1 = i.age_slots as f64 + 1.0;
    let size = task_bits.max(1) as f64;
    h1 + i.age_drop_slots() / (2.0 * (h1 + 1.0)) - i.remaining_bits as f64 / (4.0 * size)
}

/// The least worth a learned shift leaves a user's bits: shifts reorder the users, they
/// never make a bit worthless (a CPU or a link the solve would then leave idle).
pub const MIN_SHIFTED_WORTH: f64 = 0.01;
