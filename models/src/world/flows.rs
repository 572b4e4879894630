//! Event timing: each user's uplink is a fluid flow (MODEL.md, "Time", event mode).
//!
//! Within a slot the allocations hold, but a user stops transmitting the instant its task's
//! last bit is sent: its flow's end is an event at `t0 + remaining_bits / rate` (rounded up
//! to the nanosecond). Its interference then vanishes, so the rates of the flows that are
//! still running are recomputed (the same NOMA solver, the same coordinate-addressed channel
//! draws) and their ends rescheduled. At the slot's end every flow is cut and what it sent
//! is delivered (in Fixed mode an unfinished task is a transmission failure instead).
//!
//! The HAP's CPU is a fluid too: from the decision epoch, each task queued at the HAP is
//! computed at `η_k C_HAP / c_HAP` bits per slot (shares scaled to sum to at most one, as in
//! C6); the instant its last bit is computed the task completes — its AoI drops then, not at
//! the slot's end — and the CPU share it held goes to the other tasks in proportion to their
//! shares, whose ends are rescheduled. In Fixed mode the whole CPU goes to one task.
//!
//! The backhaul is a fluid as well: from the decision epoch each UAV sends the bits buffered in
//! earlier slots, oldest task first, at its rate (within the slot's budget, as in the slotted
//! timing), and each task's part joins the HAP's queue the instant it has crossed
//! ([`WorldEvent::ForwardEnd`]); the HAP's shares are then recomputed.
//!
//! The UAVs compute their share of a slot's arrivals at the slot's end, as in the slotted
//! timing.

use ntnsim_engine::{EventHandle, Rounding, Scheduler, SimDuration, SimTime};

use super::{World, WorldError, WorldEvent};
use crate::compute::{TransmissionMode, scale_hap_shares};
use crate::counters::Constraint;
use crate::ids::{UavId, UserId};
use crate::noma::LinkRequest;

/// One running uplink.
#[derive(Debug, Clone, Copy)]
pub(super) struct Flow {
    user: UserId,
    uav: UavId,
    rate_bps: f64,
    last: SimTime,
    /// Bits sent but not yet delivered (Fixed mode delivers a task whole).
    pending_bits: u64,
    handle: Option<EventHandle>,
}

/// One task being computed at the HAP.
#[derive(Debug, Clone, Copy)]
pub(super) struct HapFlow {
    user: UserId,
    rate_bps: f64,
    last: SimTime,
    handle: Option<EventHandle>,
}

/// The flows of the current slot.
#[derive(Debug, Clone, Default)]
pub(super) struct FlowState {
    flows: Vec<Flow>,
    finished: Vec<bool>,
    hap: Vec<HapFlow>,
    /// The tasks holding a share of the HAP's CPU this slot, with their shares.
    hap_candidates: Vec<(UserId, f64)>,
    /// The fraction of the HAP's CPU the shares use (at most one).
    hap_used: f64,
    /// Backhaul transfers under way: `(uav, user, bits)`.
    forwards: Vec<(UavId, UserId, u64)>,
    /// Per user, this slot's [`LinkSum`] (rebuilt after every rate computation).
    sums: Vec<LinkSum>,
    /// The requests of the users still sending (reused at every flow's end).
    remaining: Vec<LinkRequest>,
    /// The users with a link this slot, in link order (reused).
    senders: Vec<UserId>,
    /// The HAP's candidates with bits to compute, and their shares (reused).
    active: Vec<(UserId, f64)>,
}

impl FlowState {
    /// The state of a new world's ([`FlowState::default`]), on this one's buffers.
    pub(super) fn emptied(mut self) -> FlowState {
        self.flows.clear();
        self.finished.clear();
        self.hap.clear();
        self.hap_candidates.clear();
        self.hap_used = 0.0;
        self.forwards.clear();
        self.sums.clear();
        self.remaining.clear();
        self.senders.clear();
        self.active.clear();
        self
    }
}

/// One user's links of the slot, summed.
#[derive(Debug, Clone, Copy, Default)]
struct LinkSum {
    /// The summed rate of its links not in outage, bit/s (added in link order).
    rate_bps: f64,
    /// Its UAV, if it has a link.
    uav: Option<UavId>,
    /// Its links in outage.
    outages: u64,
}

impl World {
    /// Every user's [`LinkSum`], in one pass over the links (a pass per user was quadratic
    /// in the links, at every flow's end).
    fn sum_links(&mut self) {
        let sums = &mut self.flows.sums;
        sums.clear();
        sums.resize(self.users.len(), LinkSum::default());
        for l in &self.plan.links {
            let sum = &mut sums[l.user.index()];
            sum.uav = Some(l.uav);
            if l.outage {
                sum.outages += 1;
            } else {
                sum.rate_bps += l.rate_bps;
            }
        }
    }

    pub(super) fn start_flows(
        &mut self,
        sched: &mut Scheduler<'_, WorldEvent>,
    ) -> Result<(), WorldError> {
        let now = sched.now();
        self.flows.flows.clear();
        self.flows.finished.clear();
        self.flows.finished.resize(self.users.len(), false);
        let mut users = std::mem::take(&mut self.flows.senders);
        users.clear();
        users.extend(self.plan.links.iter().map(|l| l.user));
        users.dedup();
        self.sum_links();
        for &user in &users {
            let LinkSum {
                rate_bps: rate,
                uav,
                outages,
            } = self.flows.sums[user.index()];
            if outages > 0 {
                self.stats.outages += outages;
                self.users[user.index()].outage = true;
            }
            if let Some(uav) = uav
                && rate > 0.0
            {
                self.flows.flows.push(Flow {
                    user,
                    uav,
                    rate_bps: rate,
                    last: now,
                    pending_bits: 0,
                    handle: None,
                });
            }
        }
        self.flows.senders = users;
        self.reschedule_flows(sched)?;
        self.start_hap_flows(sched)?;
        let end = self.slot_end_time(self.slot)?;
        self.schedule_slot_tail(sched, end)
    }

    /// The HAP's CPU, in bits per second.
    fn hap_bits_per_second(&self) -> f64 {
        self.cfg.hap.cpu.bits_per_slot() / self.cfg.slot_s
    }

    /// At the decision epoch: the backhaul's FIFO transfers and the HAP's shares.
    fn start_hap_flows(&mut self, sched: &mut Scheduler<'_, WorldEvent>) -> Result<(), WorldError> {
        let now = sched.now();
        self.flows.forwards.clear();
        for u in 0..self.uavs.len() {
            let uav = UavId::at(u);
            self.uavs[u].forwarded_bits = 0;
            let plan = self.forward_plan(uav);
            let scheduled = self.schedule_forwards(uav, &plan, now, sched);
            self.scratch.forwards = plan;
            scheduled?;
        }
        // Who holds a share of the HAP's CPU this slot, oldest task first.
        let mut order = std::mem::take(&mut self.scratch.order);
        let shares = &self.plan.hap_share;
        self.oldest_first_into(|_| true, &mut order);
        order.retain(|&m| shares[m] > 0.0);
        let fixed = self.cfg.mode == TransmissionMode::Fixed;
        if fixed && order.len() > 1 {
            // All of the CPU to the first task with a share of one.
            for _ in 1..order.len() {
                self.counters.record(Constraint::HapCpu);
            }
            order.truncate(1);
        }
        self.flows.hap_used = if fixed {
            1.0
        } else {
            let total: f64 = order.iter().map(|&m| self.plan.hap_share[m]).sum();
            scale_hap_shares(total, &mut self.counters).used
        };
        self.flows.hap_candidates.clear();
        self.flows.hap_candidates.extend(
            order
                .iter()
                .map(|&m| (UserId::at(m), self.plan.hap_share[m])),
        );
        self.scratch.order = order;
        self.flows.hap.clear();
        self.refresh_hap(sched)
    }

    /// The end of each of `uav`'s forwards (`plan`, in order), one after the other at its
    /// backhaul rate from `now`: a task's bits join the HAP's queue the instant its last bit
    /// has crossed.
    fn schedule_forwards(
        &mut self,
        uav: UavId,
        plan: &[(usize, u64)],
        now: SimTime,
        sched: &mut Scheduler<'_, WorldEvent>,
    ) -> Result<(), WorldError> {
        let rate = self.uavs[uav.index()].backhaul_rate_bps;
        let mut sent = 0u64;
        for &(m, bits) in plan {
            sent += bits;
            // The budget is the rate times the slot: rounding up never leaves the slot.
            let end = self.slot_end_time(self.slot)?;
            let at = SimDuration::from_secs(sent as f64 / rate, Rounding::Up)
                .ok()
                .and_then(|d| now.checked_add(d).ok())
                .ok_or(WorldError::Time(self.slot))?
                .min(end);
            let user = UserId::at(m);
            self.flows.forwards.push((uav, user, bits));
            sched.at(at, WorldEvent::ForwardEnd { uav, user })?;
        }
        Ok(())
    }

    /// Settles the HAP's flows to now, then gives the used CPU to the candidates that have
    /// bits queued, in proportion to their shares, and reschedules their ends.
    fn refresh_hap(&mut self, sched: &mut Scheduler<'_, WorldEvent>) -> Result<(), WorldError> {
        let now = sched.now();
        self.settle_hap_flows(now, false)?;
        for f in &self.flows.hap {
            if let Some(h) = f.handle {
                sched.cancel(h);
            }
        }
        self.flows.hap.clear();
        let users = &self.users;
        let mut active = std::mem::take(&mut self.flows.active);
        active.clear();
        active.extend(self.flows.hap_candidates.iter().copied().filter(|(u, _)| {
            users[u.index()]
                .task
                .as_ref()
                .is_some_and(|t| t.at_hap_bits() > 0)
        }));
        let scheduled = self.schedule_hap_flows(&active, sched);
        self.flows.active = active;
        scheduled
    }

    /// The HAP's flows of `active` (users and shares) from now: each task's rate its share
    /// of the used CPU, its end an event where it falls within the slot.
    fn schedule_hap_flows(
        &mut self,
        active: &[(UserId, f64)],
        sched: &mut Scheduler<'_, WorldEvent>,
    ) -> Result<(), WorldError> {
        let now = sched.now();
        let weights: f64 = active.iter().map(|a| a.1).sum();
        let capacity = self.hap_bits_per_second() * self.flows.hap_used;
        let end = self.slot_end_time(self.slot)?;
        for &(user, share) in active {
            let rate_bps = capacity * share / weights.max(f64::MIN_POSITIVE);
            let left = self.users[user.index()]
                .task
                .as_ref()
                .map_or(0, |t| t.at_hap_bits());
            let at = SimDuration::from_secs(left as f64 / rate_bps, Rounding::Up)
                .ok()
                .and_then(|d| now.checked_add(d).ok());
            let handle = match at {
                Some(at) if at < end && rate_bps > 0.0 => {
                    Some(sched.at(at, WorldEvent::HapTaskDone { user })?)
                }
                _ => None,
            };
            self.flows.hap.push(HapFlow {
                user,
                rate_bps,
                last: now,
                handle,
            });
        }
        Ok(())
    }

    /// Computes every HAP flow forward to `now`; at the slot's end (`stop`) the flows end.
    pub(super) fn settle_hap_flows(&mut self, now: SimTime, stop: bool) -> Result<(), WorldError> {
        for i in 0..self.flows.hap.len() {
            let f = self.flows.hap[i];
            let elapsed = now
                .duration_since(f.last)
                .map_or(0.0, SimDuration::as_secs_f64);
            self.flows.hap[i].last = now;
            if let Some(task) = self.users[f.user.index()].task.as_mut() {
                let bits = ((f.rate_bps * elapsed).floor() as u64).min(task.at_hap_bits());
                task.compute_at_hap(bits)?;
            }
        }
        if stop {
            self.flows.hap.clear();
            self.flows.hap_candidates.clear();
        }
        Ok(())
    }

    /// A task's last queued bit at the HAP: computed now (and the task complete, if that was
    /// its last bit anywhere); its CPU share goes to the others.
    pub(super) fn hap_task_done(
        &mut self,
        user: UserId,
        sched: &mut Scheduler<'_, WorldEvent>,
    ) -> Result<(), WorldError> {
        let now = sched.now();
        self.settle_hap_flows(now, false)?;
        if let Some(task) = self.users[user.index()].task.as_mut() {
            let rest = task.at_hap_bits();
            task.compute_at_hap(rest)?;
            task.mark_if_complete(now);
        }
        self.refresh_hap(sched)
    }

    /// A UAV's transfer of one task's bits reached the HAP: they join its queue.
    pub(super) fn forward_end(
        &mut self,
        uav: UavId,
        user: UserId,
        sched: &mut Scheduler<'_, WorldEvent>,
    ) -> Result<(), WorldError> {
        let Some(i) = self
            .flows
            .forwards
            .iter()
            .position(|f| f.0 == uav && f.1 == user)
        else {
            return Ok(());
        };
        let (_, _, bits) = self.flows.forwards.swap_remove(i);
        self.settle_hap_flows(sched.now(), false)?;
        let mode = self.cfg.mode;
        if let Some(task) = self.users[user.index()].task.as_mut() {
            task.forward(mode, uav, bits)?;
            self.uavs[uav.index()].forwarded_bits += bits;
        }
        self.refresh_hap(sched)
    }

    /// Schedules (again) the end of every running flow that finishes within the slot.
    fn reschedule_flows(
        &mut self,
        sched: &mut Scheduler<'_, WorldEvent>,
    ) -> Result<(), WorldError> {
        let now = sched.now();
        let end = self.slot_end_time(self.slot)?;
        for i in 0..self.flows.flows.len() {
            let f = self.flows.flows[i];
            if let Some(h) = f.handle {
                sched.cancel(h);
            }
            let left = self.users[f.user.index()]
                .task
                .as_ref()
                .map_or(0, |t| t.at_user_bits())
                - f.pending_bits.min(
                    self.users[f.user.index()]
                        .task
                        .as_ref()
                        .map_or(0, |t| t.at_user_bits()),
                );
            let secs = left as f64 / f.rate_bps;
            let at = SimDuration::from_secs(secs, Rounding::Up)
                .ok()
                .and_then(|d| now.checked_add(d).ok());
            self.flows.flows[i].handle = match at {
                Some(at) if at < end => Some(sched.at(
                    at,
                    WorldEvent::TransmissionEnd {
                        user: f.user,
                        uav: f.uav,
                    },
                )?),
                _ => None,
            };
        }
        Ok(())
    }

    /// Moves every flow forward to `now` at its current rate.
    pub(super) fn settle_flows(&mut self, now: SimTime) {
        let mode = self.cfg.mode;
        let mut flows = std::mem::take(&mut self.flows.flows);
        for f in &mut flows {
            let elapsed = now
                .duration_since(f.last)
                .map_or(0.0, SimDuration::as_secs_f64);
            f.last = now;
            let m = f.user.index();
            let at_user = self.users[m].task.as_ref().map_or(0, |t| t.at_user_bits());
            let sent =
                ((f.rate_bps * elapsed).floor() as u64).min(at_user - f.pending_bits.min(at_user));
            match mode {
                TransmissionMode::Elastic => {
                    // Delivery cannot fail here: the bits were bounded by what the user holds.
                    let _ = self.deliver(m, f.uav, sent);
                }
                TransmissionMode::Fixed => f.pending_bits += sent,
            }
        }
        self.flows.flows = flows;
    }

    /// A flow ended at `now`: deliver its last bits, then recompute the others' rates.
    pub(super) fn flow_end(
        &mut self,
        user: UserId,
        uav: UavId,
        sched: &mut Scheduler<'_, WorldEvent>,
    ) -> Result<(), WorldError> {
        let now = sched.now();
        self.settle_flows(now);
        let m = user.index();
        let at_user = self.users[m].task.as_ref().map_or(0, |t| t.at_user_bits());
        self.deliver(m, uav, at_user)?;
        self.flows.flows.retain(|f| f.user != user);
        self.flows.finished[m] = true;
        // The finished user no longer interferes: recompute the rates of the rest.
        let finished = &self.flows.finished;
        let mut remaining = std::mem::take(&mut self.flows.remaining);
        remaining.clear();
        remaining.extend(
            self.plan
                .requests
                .iter()
                .filter(|r| !finished[r.user.index()]),
        );
        self.compute_rates(&remaining, self.slot, false);
        self.flows.remaining = remaining;
        self.sum_links();
        for f in &mut self.flows.flows {
            f.rate_bps = self.flows.sums[f.user.index()].rate_bps;
        }
        self.flows.flows.retain(|f| f.rate_bps > 0.0);
        self.reschedule_flows(sched)
    }

    /// At the slot's end: cut every flow. It runs at every UAV's compute event, before the
    /// UAV computes; the first cuts every flow, the later ones find none left.
    pub(super) fn cut_flows(&mut self, now: SimTime) {
        self.settle_flows(now);
        if self.cfg.mode == TransmissionMode::Fixed {
            // A task that did not go whole within the slot: a transmission failure each.
            for _ in 0..self.flows.flows.len() {
                self.stats.fixed_failures += 1;
                self.counters.record(Constraint::FixedMode);
            }
        }
        self.flows.flows.clear();
    }
}
