//! The CPUs (MODEL.md steps 4 and 6, C5 and C6): each UAV computes its share of the bits
//! that arrived this slot (and, as an option beyond the paper, of its buffer), the HAP
//! computes with its shares over its queue. The shares' projection onto the capacities is
//! `compute`'s; here each stage hands its CPU's tasks to it, oldest first, and books the bits.
//! In event timing the HAP's CPU is a fluid instead (the `flows` module).

use super::forwarding::within_budget;
use super::setup::Setup;
use super::state::oldest_first_into;
use super::{UavState, UserState, WorldError};
use crate::compute;
use crate::counters::ConstraintCounters;
use crate::ids::UavId;

/// One CPU's tasks of a slot: the bits each may compute, its decoded share, and the bits it
/// computed.
#[derive(Debug, Clone, Default)]
struct CpuTasks {
    bits: Vec<u64>,
    shares: Vec<f64>,
    computed: Vec<u64>,
}

impl CpuTasks {
    /// Starts a CPU's slot: no tasks.
    fn clear(&mut self) {
        self.bits.clear();
        self.shares.clear();
        self.computed.clear();
    }

    /// Adds a task of `bits` at share `share`.
    fn push(&mut self, bits: u64, share: f64) {
        self.bits.push(bits);
        self.shares.push(share);
        self.computed.push(0);
    }
}

/// Step 4: a UAV's CPU, and its scratch.
#[derive(Debug, Clone, Default)]
pub(super) struct UavCpu {
    tasks: CpuTasks,
    /// Users with bits buffered at the UAV, oldest task first.
    order: Vec<usize>,
}

impl UavCpu {
    /// Step 4 at `uav` (id `id`): computes its share of this slot's arrivals (C5), at the
    /// shares `uav_share` (per user), and with `compute_buffered` its buffer; empties its
    /// arrivals and sets the cycles it used.
    pub(super) fn run(
        &mut self,
        setup: &Setup,
        users: &mut [UserState],
        uav: &mut UavState,
        id: UavId,
        uav_share: &[f64],
        counters: &mut ConstraintCounters,
    ) -> Result<(), WorldError> {
        let mode = setup.cfg.mode;
        let cpu = &setup.cfg.uavs.cpu;
        uav.arrivals.sort_by_key(|a| {
            users[a.0.index()]
                .task
                .as_ref()
                .map(|t| (t.generated_at(), a.0))
        });
        self.tasks.clear();
        for &(user, bits) in &uav.arrivals {
            self.tasks.push(bits, uav_share[user.index()]);
        }
        let t = &mut self.tasks;
        compute::uav_compute(cpu, mode, &t.bits, &t.shares, &mut t.computed, counters);
        let mut cycles = 0.0;
        for (&(user, _), &bits) in uav.arrivals.iter().zip(&self.tasks.computed) {
            if let Some(task) = users[user.index()].task.as_mut() {
                task.compute_fresh_at_uav(mode, id, bits)?;
            }
            cycles += bits as f64 * cpu.cycles_per_bit;
        }
        if setup.cfg.uavs.compute_buffered {
            cycles += self.compute_buffered(setup, users, id, cycles)?;
        }
        uav.cycles_used = cycles;
        uav.arrivals.clear();
        Ok(())
    }

    /// The option beyond the paper: cycles a UAV has left after this slot's arrivals (`used`)
    /// go to its buffered bits of earlier slots, oldest task first (whole tasks only in Fixed
    /// mode). Returns the cycles spent.
    fn compute_buffered(
        &mut self,
        setup: &Setup,
        users: &mut [UserState],
        uav: UavId,
        used: f64,
    ) -> Result<f64, WorldError> {
        let u = uav.index();
        let cpu = setup.cfg.uavs.cpu;
        let mut left_bits = ((cpu.cycles_per_slot - used) / cpu.cycles_per_bit)
            .floor()
            .max(0.0) as u64;
        oldest_first_into(users, |t| t.buffered_bits()[u] > 0, &mut self.order);
        let mut spent = 0u64;
        for &m in &self.order {
            let Some(task) = users[m].task.as_mut() else {
                continue;
            };
            let held = task.buffered_bits()[u];
            let bits = within_budget(setup.cfg.mode, held, left_bits).unwrap_or(0);
            if bits > 0 {
                task.compute_buffered_at_uav(uav, bits)?;
                left_bits -= bits;
                spent += bits;
            }
        }
        Ok(spent as f64 * cpu.cycles_per_bit)
    }
}

/// Step 6: the HAP's CPU in slotted timing, and its scratch.
#[derive(Debug, Clone, Default)]
pub(super) struct HapCpu {
    tasks: CpuTasks,
    /// Users with bits queued at the HAP, oldest task first.
    order: Vec<usize>,
}

impl HapCpu {
    /// Step 6: the HAP computes with its shares `hap_share` (per user) over its queue (C6).
    pub(super) fn run(
        &mut self,
        setup: &Setup,
        users: &mut [UserState],
        hap_share: &[f64],
        counters: &mut ConstraintCounters,
    ) -> Result<(), WorldError> {
        let mode = setup.cfg.mode;
        oldest_first_into(users, |t| t.at_hap_bits() > 0, &mut self.order);
        self.tasks.clear();
        for &m in &self.order {
            let bits = users[m].task.as_ref().map_or(0, |t| t.at_hap_bits());
            self.tasks.push(bits, hap_share[m]);
        }
        let t = &mut self.tasks;
        compute::hap_compute(
            &setup.cfg.hap.cpu,
            mode,
            &t.bits,
            &t.shares,
            &mut t.computed,
            counters,
        );
        for (&m, &bits) in self.order.iter().zip(&self.tasks.computed) {
            if let Some(task) = users[m].task.as_mut() {
                task.compute_at_hap(bits)?;
            }
        }
        Ok(())
    }
}
