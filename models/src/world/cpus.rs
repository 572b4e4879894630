//! The CPUs (MODEL.md steps 4 and 6, C5 and C6): each UAV computes its share of the bits
//! that arrived this slot (and, as an option beyond the paper, of its buffer), the HAP
//! computes with its shares over its queue. The shares' projection onto the capacities is
//! `compute`'s; here the world hands it each CPU's tasks, oldest first, and books the bits.
//! In event timing the HAP's CPU is a fluid instead (the `flows` module).

use super::forwarding::within_budget;
use super::{World, WorldError};
use crate::compute;
use crate::ids::UavId;

impl World {
    /// Step 4 at one UAV: compute its share of this slot's arrivals (C5).
    pub(super) fn uav_compute(&mut self, uav: UavId) -> Result<(), WorldError> {
        let u = uav.index();
        let mode = self.cfg.mode;
        let mut arrivals = std::mem::take(&mut self.uavs[u].arrivals);
        arrivals.sort_by_key(|a| {
            self.users[a.0.index()]
                .task
                .as_ref()
                .map(|t| (t.generated_at(), a.0))
        });
        let s = &mut self.scratch;
        s.bits.clear();
        s.shares.clear();
        s.bits.extend(arrivals.iter().map(|a| a.1));
        s.shares
            .extend(arrivals.iter().map(|a| self.plan.uav_share[a.0.index()]));
        s.computed.clear();
        s.computed.resize(arrivals.len(), 0);
        compute::uav_compute(
            &self.cfg.uavs.cpu,
            mode,
            &s.bits,
            &s.shares,
            &mut s.computed,
            &mut self.counters,
        );
        let mut cycles = 0.0;
        for (i, (user, _)) in arrivals.iter().enumerate() {
            let bits = self.scratch.computed[i];
            if let Some(task) = self.users[user.index()].task.as_mut() {
                task.compute_fresh_at_uav(mode, uav, bits)?;
            }
            cycles += bits as f64 * self.cfg.uavs.cpu.cycles_per_bit;
        }
        if self.cfg.uavs.compute_buffered {
            cycles += self.compute_buffered(uav, cycles)?;
        }
        self.uavs[u].cycles_used = cycles;
        arrivals.clear();
        self.uavs[u].arrivals = arrivals;
        Ok(())
    }

    /// The option beyond the paper: cycles a UAV has left after this slot's arrivals go to
    /// its buffered bits of earlier slots, oldest task first (whole tasks only in Fixed mode).
    /// Returns the cycles spent.
    fn compute_buffered(&mut self, uav: UavId, used: f64) -> Result<f64, WorldError> {
        let u = uav.index();
        let cpu = self.cfg.uavs.cpu;
        let mut left_bits = ((cpu.cycles_per_slot - used) / cpu.cycles_per_bit)
            .floor()
            .max(0.0) as u64;
        let mut order = std::mem::take(&mut self.scratch.order);
        self.oldest_first_into(|t| t.buffered_bits()[u] > 0, &mut order);
        let mut spent = 0u64;
        for &m in &order {
            let Some(task) = self.users[m].task.as_mut() else {
                continue;
            };
            let held = task.buffered_bits()[u];
            let bits = within_budget(self.cfg.mode, held, left_bits).unwrap_or(0);
            if bits > 0 {
                let computed = task.compute_buffered_at_uav(uav, bits);
                if let Err(e) = computed {
                    self.scratch.order = order;
                    return Err(e.into());
                }
                left_bits -= bits;
                spent += bits;
            }
        }
        self.scratch.order = order;
        Ok(spent as f64 * cpu.cycles_per_bit)
    }

    /// Step 6: the HAP computes with its shares over its queue (C6).
    pub(super) fn hap_compute(&mut self) -> Result<(), WorldError> {
        let mode = self.cfg.mode;
        let mut order = std::mem::take(&mut self.scratch.order);
        self.oldest_first_into(|t| t.at_hap_bits() > 0, &mut order);
        self.scratch.order = order;
        let users = &self.users;
        let s = &mut self.scratch;
        s.bits.clear();
        s.shares.clear();
        for &m in &s.order {
            s.bits
                .push(users[m].task.as_ref().map_or(0, |t| t.at_hap_bits()));
            s.shares.push(self.plan.hap_share[m]);
        }
        s.computed.clear();
        s.computed.resize(s.order.len(), 0);
        compute::hap_compute(
            &self.cfg.hap.cpu,
            mode,
            &s.bits,
            &s.shares,
            &mut s.computed,
            &mut self.counters,
        );
        for i in 0..self.scratch.order.len() {
            let m = self.scratch.order[i];
            let bits = self.scratch.computed[i];
            if let Some(task) = self.users[m].task.as_mut() {
                task.compute_at_hap(bits)?;
            }
        }
        Ok(())
    }
}
