//! The backhaul (MODEL.md step 5, `(rateU2U)`, C4): each UAV forwards the bits buffered in
//! earlier slots to the HAP, oldest task first, within what its link carries in a slot at the
//! power the HAP chose (whole tasks only in Fixed mode). The link budget itself is
//! `backhaul`'s. In event timing each task's part arrives at its own instant (`flows`).

use super::{World, WorldError};
use crate::compute::TransmissionMode;
use crate::counters::Constraint;
use crate::ids::UavId;

impl World {
    /// Step 5 at one UAV: forward earlier slots' buffered bits, oldest task first (C4).
    pub(super) fn forward(&mut self, uav: UavId) -> Result<(), WorldError> {
        let mode = self.cfg.mode;
        let mut forwarded = 0;
        let plan = self.forward_plan(uav);
        for &(m, bits) in &plan {
            if let Some(task) = self.users[m].task.as_mut() {
                task.forward(mode, uav, bits)?;
                forwarded += bits;
            }
        }
        self.scratch.forwards = plan;
        self.uavs[uav.index()].forwarded_bits = forwarded;
        Ok(())
    }

    /// What `uav` forwards this slot, oldest task first within the backhaul's per-slot budget
    /// (whole tasks only in Fixed mode), as `(user, bits)`; sets its backhaul rate. The plan
    /// is the world's reused buffer: hand it back (`scratch.forwards`) when done.
    pub(super) fn forward_plan(&mut self, uav: UavId) -> Vec<(usize, u64)> {
        let u = uav.index();
        let power = self.plan.backhaul_power_w[u];
        let rate = self
            .derived
            .backhaul
            .rate_bps(power, &self.uavs[u].position, &self.derived.hap);
        self.uavs[u].backhaul_rate_bps = rate;
        let mut budget = (rate * self.cfg.slot_s).floor() as u64;
        let mode = self.cfg.mode;
        let mut order = std::mem::take(&mut self.scratch.order);
        self.oldest_first_into(|t| t.buffered_bits()[u] > 0, &mut order);
        let mut plan = std::mem::take(&mut self.scratch.forwards);
        plan.clear();
        for &m in &order {
            if budget == 0 {
                break;
            }
            let Some(task) = self.users[m].task.as_ref() else {
                continue;
            };
            let held = task.buffered_bits()[u];
            let Some(bits) = within_budget(mode, held, budget) else {
                self.counters.record(Constraint::FixedMode);
                continue;
            };
            budget -= bits;
            plan.push((m, bits));
        }
        self.scratch.order = order;
        plan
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
