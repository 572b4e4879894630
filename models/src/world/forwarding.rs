//! The backhaul (MODEL.md step 5, `(rateU2U)`, C4): each UAV forwards the bits buffered in
//! earlier slots to the HAP, oldest task first, within what its link carries in a slot at the
//! power the HAP chose (whole tasks only in Fixed mode). The link budget itself is
//! `backhaul`'s. In event timing each task's part arrives at its own instant (`flows`).

use super::setup::Setup;
use super::state::oldest_first_into;
use super::{UavState, UserState, WorldError};
use crate::compute::TransmissionMode;
use crate::counters::{Constraint, ConstraintCounters};
use crate::ids::UavId;

/// Step 5: a UAV's forwards, and their scratch.
#[derive(Debug, Clone, Default)]
pub(super) struct Forwarding {
    /// Users with bits buffered at the UAV, oldest task first.
    order: Vec<usize>,
    /// The UAV's forwards this slot, `(user, bits)`.
    plan: Vec<(usize, u64)>,
}

impl Forwarding {
    /// Step 5 at `uav` (id `id`): forwards earlier slots' buffered bits at backhaul power
    /// `power_w`, oldest task first (C4), and books them.
    pub(super) fn run(
        &mut self,
        setup: &Setup,
        users: &mut [UserState],
        uav: &mut UavState,
        id: UavId,
        power_w: f64,
        counters: &mut ConstraintCounters,
    ) -> Result<(), WorldError> {
        self.plan(setup, users, uav, id, power_w, counters);
        let mut forwarded = 0;
        for &(m, bits) in &self.plan {
            if let Some(task) = users[m].task.as_mut() {
                task.forward(setup.cfg.mode, id, bits)?;
                forwarded += bits;
            }
        }
        uav.forwarded_bits = forwarded;
        Ok(())
    }

    /// What `uav` (id `id`) forwards this slot at backhaul power `power_w`, oldest task first
    /// within the backhaul's per-slot budget (whole tasks only in Fixed mode), as
    /// `(user, bits)`; sets its backhaul rate.
    pub(super) fn plan(
        &mut self,
        setup: &Setup,
        users: &[UserState],
        uav: &mut UavState,
        id: UavId,
        power_w: f64,
        counters: &mut ConstraintCounters,
    ) -> &[(usize, u64)] {
        let u = id.index();
        let rate = setup
            .derived
            .backhaul
            .rate_bps(power_w, &uav.position, &setup.derived.hap);
        uav.backhaul_rate_bps = rate;
        let mut budget = (rate * setup.cfg.slot_s).floor() as u64;
        let mode = setup.cfg.mode;
        oldest_first_into(users, |t| t.buffered_bits()[u] > 0, &mut self.order);
        self.plan.clear();
        for &m in &self.order {
            if budget == 0 {
                break;
            }
            let Some(task) = users[m].task.as_ref() else {
                continue;
            };
            let held = task.buffered_bits()[u];
            let Some(bits) = within_budget(mode, held, budget) else {
                counters.record(Constraint::FixedMode);
                continue;
            };
            budget -= bits;
            self.plan.push((m, bits));
        }
        &self.plan
    }
}

/// How much of `held` bits a budget of `budget` moves: as much as fits (Elastic), or all of
/// them only if they all fit (Fixed: a task moves whole).
pub(super) fn within_budget(mode: TransmissionMode, held: u64, budget: u64) -> Option<u64> {
    match mode {
        TransmissionMode::Elastic => Some(held.min(budget)),
        TransmissionMode::Fixed => (held <= budget).then_some(held),
    }
}
