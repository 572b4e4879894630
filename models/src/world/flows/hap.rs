//! Event timing's backhaul and HAP (MODEL.md, "Time", event mode): from the decision epoch
//! each UAV sends its buffered bits oldest task first, each task's part joining the HAP's
//! queue the instant it has crossed; the HAP computes its queue as a fluid at its shares, a
//! task's end an event, its share going to the others when it ends.

use ntnsim_engine::{Rounding, Scheduler, SimDuration, SimTime};

use super::{EventFlows, HapFlow};
use crate::compute::{TransmissionMode, scale_hap_shares};
use crate::counters::Constraint;
use crate::ids::{UavId, UserId};
use crate::world::state::oldest_first_into;
use crate::world::timing::Cx;
use crate::world::{UserState, WorldError, WorldEvent};

/// The rest of a slot: from `now` to its `end`.
#[derive(Debug, Clone, Copy)]
struct Window {
    now: SimTime,
    end: SimTime,
    slot: u64,
}

/// The HAP's CPU, in bits per second.
fn hap_bits_per_second(cx: &Cx<'_>) -> f64 {
    cx.setup.cfg.hap.cpu.bits_per_slot() / cx.setup.cfg.slot_s
}

impl EventFlows {
    /// At the decision epoch: the backhaul's FIFO transfers and the HAP's shares.
    pub(super) fn start_hap_flows(
        &mut self,
        cx: &mut Cx<'_>,
        sched: &mut Scheduler<'_, WorldEvent>,
    ) -> Result<(), WorldError> {
        let now = sched.now();
        self.forwards.clear();
        for u in 0..cx.state.uavs.len() {
            let uav = UavId::at(u);
            let s = &mut *cx.state;
            s.uavs[u].forwarded_bits = 0;
            let power_w = s.plan.backhaul_power_w[u];
            let plan = cx.stages.forwarding.plan(
                cx.setup,
                &s.users,
                &mut s.uavs[u],
                uav,
                power_w,
                &mut s.counters,
            );
            let rate = s.uavs[u].backhaul_rate_bps;
            let window = Window {
                now,
                end: cx.setup.slot_end_time(s.slot)?,
                slot: s.slot,
            };
            self.schedule_forwards(uav, plan, rate, window, sched)?;
        }
        self.share_hap(cx);
        self.hap.clear();
        self.refresh_hap(cx, sched)
    }

    /// Who holds a share of the HAP's CPU this slot, oldest task first, and the fraction of
    /// the CPU their shares use.
    fn share_hap(&mut self, cx: &mut Cx<'_>) {
        let s = &mut *cx.state;
        let shares = &s.plan.hap_share;
        oldest_first_into(&s.users, |_| true, &mut self.order);
        self.order.retain(|&m| shares[m] > 0.0);
        let fixed = cx.setup.cfg.mode == TransmissionMode::Fixed;
        if fixed && self.order.len() > 1 {
            // All of the CPU to the first task with a share of one.
            for _ in 1..self.order.len() {
                s.counters.record(Constraint::HapCpu);
            }
            self.order.truncate(1);
        }
        self.hap_used = if fixed {
            1.0
        } else {
            let total: f64 = self.order.iter().map(|&m| shares[m]).sum();
            scale_hap_shares(total, &mut s.counters).used
        };
        self.hap_candidates.clear();
        self.hap_candidates
            .extend(self.order.iter().map(|&m| (UserId::at(m), shares[m])));
    }

    /// The end of each of `uav`'s forwards (`plan`, in order), one after the other at its
    /// backhaul rate from `now`: a task's bits join the HAP's queue the instant its last bit
    /// has crossed (by the slot's end at the latest).
    fn schedule_forwards(
        &mut self,
        uav: UavId,
        plan: &[(usize, u64)],
        rate_bps: f64,
        Window { now, end, slot }: Window,
        sched: &mut Scheduler<'_, WorldEvent>,
    ) -> Result<(), WorldError> {
        let mut sent = 0u64;
        for &(m, bits) in plan {
            sent += bits;
            // The budget is the rate times the slot: rounding up never leaves the slot.
            let at = SimDuration::from_secs(sent as f64 / rate_bps, Rounding::Up)
                .ok()
                .and_then(|d| now.checked_add(d).ok())
                .ok_or(WorldError::Time(slot))?
                .min(end);
            let user = UserId::at(m);
            self.forwards.push((uav, user, bits));
            sched.at(at, WorldEvent::ForwardEnd { uav, user })?;
        }
        Ok(())
    }

    /// Settles the HAP's flows to now, then gives the used CPU to the candidates that have
    /// bits queued, in proportion to their shares, and reschedules their ends.
    pub(super) fn refresh_hap(
        &mut self,
        cx: &mut Cx<'_>,
        sched: &mut Scheduler<'_, WorldEvent>,
    ) -> Result<(), WorldError> {
        let now = sched.now();
        self.settle_hap_flows(&mut cx.state.users, now, false)?;
        for f in &self.hap {
            if let Some(h) = f.handle {
                sched.cancel(h);
            }
        }
        self.hap.clear();
        let users = &cx.state.users;
        self.active.clear();
        self.active
            .extend(self.hap_candidates.iter().copied().filter(|(u, _)| {
                users[u.index()]
                    .task
                    .as_ref()
                    .is_some_and(|t| t.at_hap_bits() > 0)
            }));
        self.schedule_hap_flows(cx, sched)
    }

    /// The HAP's flows of the active candidates from now: each task's rate its share of the
    /// used CPU, its end an event where it falls within the slot.
    fn schedule_hap_flows(
        &mut self,
        cx: &Cx<'_>,
        sched: &mut Scheduler<'_, WorldEvent>,
    ) -> Result<(), WorldError> {
        let now = sched.now();
        let weights: f64 = self.active.iter().map(|a| a.1).sum();
        let capacity = hap_bits_per_second(cx) * self.hap_used;
        let end = cx.setup.slot_end_time(cx.state.slot)?;
        for &(user, share) in &self.active {
            let rate_bps = capacity * share / weights.max(f64::MIN_POSITIVE);
            let left = cx.state.users[user.index()]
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
            self.hap.push(HapFlow {
                user,
                rate_bps,
                last: now,
                handle,
            });
        }
        Ok(())
    }

    /// Computes every HAP flow forward to `now`; at the slot's end (`stop`) the flows end.
    pub(super) fn settle_hap_flows(
        &mut self,
        users: &mut [UserState],
        now: SimTime,
        stop: bool,
    ) -> Result<(), WorldError> {
        for f in &mut self.hap {
            let elapsed = now
                .duration_since(f.last)
                .map_or(0.0, SimDuration::as_secs_f64);
            f.last = now;
            if let Some(task) = users[f.user.index()].task.as_mut() {
                let bits = ((f.rate_bps * elapsed).floor() as u64).min(task.at_hap_bits());
                task.compute_at_hap(bits)?;
            }
        }
        if stop {
            self.hap.clear();
            self.hap_candidates.clear();
        }
        Ok(())
    }
}
