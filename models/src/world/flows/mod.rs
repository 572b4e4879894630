//! Event timing ([`EventFlows`]): each user's uplink is a fluid flow (MODEL.md, "Time",
//! event mode).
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

mod hap;

use ntnsim_engine::{EventHandle, Rounding, Scheduler, SimDuration, SimTime};

use super::timing::{Cx, SlotTiming, schedule_slot_tail};
use super::uplink::{Pass, deliver};
use super::{ScheduledLink, WorldError, WorldEvent};
use crate::compute::TransmissionMode;
use crate::counters::Constraint;
use crate::ids::{UavId, UserId};
use crate::noma::LinkRequest;

/// One running uplink.
#[derive(Debug, Clone, Copy)]
struct Flow {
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
struct HapFlow {
    user: UserId,
    rate_bps: f64,
    last: SimTime,
    handle: Option<EventHandle>,
}

/// The event timing: the flows of the current slot.
#[derive(Debug, Clone, Default)]
pub(super) struct EventFlows {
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
    /// Users in the order the HAP serves them (reused).
    order: Vec<usize>,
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

impl EventFlows {
    /// Every user's [`LinkSum`] of `links`, in one pass (a pass per user was quadratic in the
    /// links, at every flow's end).
    fn sum_links(&mut self, users: usize, links: &[ScheduledLink]) {
        self.sums.clear();
        self.sums.resize(users, LinkSum::default());
        for l in links {
            let sum = &mut self.sums[l.user.index()];
            sum.uav = Some(l.uav);
            if l.outage {
                sum.outages += 1;
            } else {
                sum.rate_bps += l.rate_bps;
            }
        }
    }

    /// At the decision epoch: a flow per user with a link carrying bits.
    fn start_uplinks(&mut self, cx: &mut Cx<'_>, now: SimTime) {
        let s = &mut *cx.state;
        self.flows.clear();
        self.finished.clear();
        self.finished.resize(s.users.len(), false);
        self.senders.clear();
        self.senders.extend(s.plan.links.iter().map(|l| l.user));
        self.senders.dedup();
        self.sum_links(s.users.len(), &s.plan.links);
        for &user in &self.senders {
            let LinkSum {
                rate_bps: rate,
                uav,
                outages,
            } = self.sums[user.index()];
            if outages > 0 {
                s.stats.outages += outages;
                s.users[user.index()].outage = true;
            }
            if let Some(uav) = uav
                && rate > 0.0
            {
                self.flows.push(Flow {
                    user,
                    uav,
                    rate_bps: rate,
                    last: now,
                    pending_bits: 0,
                    handle: None,
                });
            }
        }
    }

    /// Schedules (again) the end of every running flow that finishes within the slot.
    fn reschedule_flows(
        &mut self,
        cx: &Cx<'_>,
        sched: &mut Scheduler<'_, WorldEvent>,
    ) -> Result<(), WorldError> {
        let now = sched.now();
        let end = cx.setup.slot_end_time(cx.state.slot)?;
        for f in &mut self.flows {
            if let Some(h) = f.handle {
                sched.cancel(h);
            }
            let at_user = cx.state.users[f.user.index()]
                .task
                .as_ref()
                .map_or(0, |t| t.at_user_bits());
            let left = at_user - f.pending_bits.min(at_user);
            let secs = left as f64 / f.rate_bps;
            let at = SimDuration::from_secs(secs, Rounding::Up)
                .ok()
                .and_then(|d| now.checked_add(d).ok());
            f.handle = match at {
                Some(at) if at < end => {
                    let (user, uav) = (f.user, f.uav);
                    Some(sched.at(at, WorldEvent::TransmissionEnd { user, uav })?)
                }
                _ => None,
            };
        }
        Ok(())
    }

    /// Moves every flow forward to `now` at its current rate.
    fn settle_flows(&mut self, cx: &mut Cx<'_>, now: SimTime) {
        let mode = cx.setup.cfg.mode;
        let s = &mut *cx.state;
        for f in &mut self.flows {
            let elapsed = now
                .duration_since(f.last)
                .map_or(0.0, SimDuration::as_secs_f64);
            f.last = now;
            let m = f.user.index();
            let at_user = s.users[m].task.as_ref().map_or(0, |t| t.at_user_bits());
            let sent =
                ((f.rate_bps * elapsed).floor() as u64).min(at_user - f.pending_bits.min(at_user));
            match mode {
                TransmissionMode::Elastic => {
                    // Delivery cannot fail here: the bits were bounded by what the user holds.
                    let _ = deliver(mode, &mut s.users, &mut s.uavs, m, f.uav, sent);
                }
                TransmissionMode::Fixed => f.pending_bits += sent,
            }
        }
    }

    /// After a flow ended: the rates of the users still sending, without the finished ones'
    /// interference.
    fn recompute_rates(&mut self, cx: &mut Cx<'_>) {
        let s = &mut *cx.state;
        let finished = &self.finished;
        self.remaining.clear();
        self.remaining
            .extend(s.plan.requests.iter().filter(|r| !finished[r.user.index()]));
        cx.stages.uplink.compute_rates(
            cx.setup,
            &mut s.users,
            &s.uavs,
            &self.remaining,
            &mut s.plan.links,
            Pass::Recompute,
        );
        self.sum_links(s.users.len(), &s.plan.links);
        for f in &mut self.flows {
            f.rate_bps = self.sums[f.user.index()].rate_bps;
        }
        self.flows.retain(|f| f.rate_bps > 0.0);
    }
}

impl SlotTiming for EventFlows {
    fn start(
        &mut self,
        cx: &mut Cx<'_>,
        sched: &mut Scheduler<'_, WorldEvent>,
    ) -> Result<(), WorldError> {
        self.start_uplinks(cx, sched.now());
        self.reschedule_flows(cx, sched)?;
        self.start_hap_flows(cx, sched)?;
        let slot = cx.state.slot;
        let end = cx.setup.slot_end_time(slot)?;
        schedule_slot_tail(cx.state.uavs.len(), slot, end, false, sched)
    }

    /// A flow ended at `now`: deliver its last bits, then recompute the others' rates.
    fn transmission_end(
        &mut self,
        cx: &mut Cx<'_>,
        user: UserId,
        uav: UavId,
        sched: &mut Scheduler<'_, WorldEvent>,
    ) -> Result<(), WorldError> {
        self.settle_flows(cx, sched.now());
        let m = user.index();
        let s = &mut *cx.state;
        let at_user = s.users[m].task.as_ref().map_or(0, |t| t.at_user_bits());
        deliver(
            cx.setup.cfg.mode,
            &mut s.users,
            &mut s.uavs,
            m,
            uav,
            at_user,
        )?;
        self.flows.retain(|f| f.user != user);
        self.finished[m] = true;
        self.recompute_rates(cx);
        self.reschedule_flows(cx, sched)
    }

    /// At the slot's end, every flow is cut: the first UAV's compute event cuts them all, the
    /// later ones find none left.
    fn before_uav_compute(&mut self, cx: &mut Cx<'_>, now: SimTime) {
        self.settle_flows(cx, now);
        if cx.setup.cfg.mode == TransmissionMode::Fixed {
            // A task that did not go whole within the slot: a transmission failure each.
            for _ in 0..self.flows.len() {
                cx.state.stats.fixed_failures += 1;
                cx.state.counters.record(Constraint::FixedMode);
            }
        }
        self.flows.clear();
    }

    fn hap_compute(&mut self, cx: &mut Cx<'_>, now: SimTime) -> Result<(), WorldError> {
        self.settle_hap_flows(&mut cx.state.users, now, true)
    }

    /// A task's last queued bit at the HAP: computed now (and the task complete, if that was
    /// its last bit anywhere); its CPU share goes to the others.
    fn hap_task_done(
        &mut self,
        cx: &mut Cx<'_>,
        user: UserId,
        sched: &mut Scheduler<'_, WorldEvent>,
    ) -> Result<(), WorldError> {
        let now = sched.now();
        self.settle_hap_flows(&mut cx.state.users, now, false)?;
        if let Some(task) = cx.state.users[user.index()].task.as_mut() {
            let rest = task.at_hap_bits();
            task.compute_at_hap(rest)?;
            task.mark_if_complete(now);
        }
        self.refresh_hap(cx, sched)
    }

    /// A UAV's transfer of one task's bits reached the HAP: they join its queue.
    fn forward_end(
        &mut self,
        cx: &mut Cx<'_>,
        uav: UavId,
        user: UserId,
        sched: &mut Scheduler<'_, WorldEvent>,
    ) -> Result<(), WorldError> {
        let Some(i) = self.forwards.iter().position(|f| f.0 == uav && f.1 == user) else {
            return Ok(());
        };
        let (_, _, bits) = self.forwards.swap_remove(i);
        self.settle_hap_flows(&mut cx.state.users, sched.now(), false)?;
        let mode = cx.setup.cfg.mode;
        if let Some(task) = cx.state.users[user.index()].task.as_mut() {
            task.forward(mode, uav, bits)?;
            cx.state.uavs[uav.index()].forwarded_bits += bits;
        }
        self.refresh_hap(cx, sched)
    }

    fn emptied(mut self: Box<Self>) -> Box<dyn SlotTiming> {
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
        self.order.clear();
        self
    }
}
