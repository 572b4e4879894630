//! Event timing: each user's uplink is a fluid flow (MODEL.md, "Time", event mode).
//!
//! Within a slot the allocations hold, but a user stops transmitting the instant its task's
//! last bit is sent: its flow's end is an event at `t0 + remaining_bits / rate` (rounded up
//! to the nanosecond). Its interference then vanishes, so the rates of the flows that are
//! still running are recomputed (the same NOMA solver, the same coordinate-addressed channel
//! draws) and their ends rescheduled. At the slot's end every flow is cut and what it sent
//! is delivered (in Fixed mode an unfinished task is a transmission failure instead).
//!
//! The UAV computing, the backhaul and the HAP keep their per-slot amounts at the slot's
//! end, as in the slotted timing.

use ntnsim_engine::{EventHandle, Rounding, Scheduler, SimDuration, SimTime};

use super::{World, WorldError, WorldEvent};
use crate::compute::TransmissionMode;
use crate::counters::Constraint;
use crate::ids::{UavId, UserId};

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

/// The flows of the current slot.
#[derive(Debug, Clone, Default)]
pub(super) struct FlowState {
    flows: Vec<Flow>,
    finished: Vec<bool>,
}

impl World {
    /// The summed rate of `user`'s links that are not in outage.
    fn user_rate(&self, user: UserId) -> (f64, Option<UavId>) {
        let mut rate = 0.0;
        let mut uav = None;
        for l in self.plan.links.iter().filter(|l| l.user == user) {
            uav = Some(l.uav);
            if !l.outage {
                rate += l.rate_bps;
            }
        }
        (rate, uav)
    }

    pub(super) fn start_flows(
        &mut self,
        sched: &mut Scheduler<'_, WorldEvent>,
    ) -> Result<(), WorldError> {
        let now = sched.now();
        self.event.flows.clear();
        self.event.finished.clear();
        self.event.finished.resize(self.users.len(), false);
        let mut users: Vec<UserId> = self.plan.links.iter().map(|l| l.user).collect();
        users.dedup();
        for user in users {
            let (rate, uav) = self.user_rate(user);
            if self.plan.links.iter().any(|l| l.user == user && l.outage) {
                self.stats.outages += self
                    .plan
                    .links
                    .iter()
                    .filter(|l| l.user == user && l.outage)
                    .count() as u64;
                self.users[user.index()].outage = true;
            }
            if let Some(uav) = uav
                && rate > 0.0
            {
                self.event.flows.push(Flow {
                    user,
                    uav,
                    rate_bps: rate,
                    last: now,
                    pending_bits: 0,
                    handle: None,
                });
            }
        }
        self.reschedule_flows(sched)?;
        let end = self.slot_end_time(self.slot)?;
        self.schedule_slot_tail(sched, end)
    }

    /// Schedules (again) the end of every running flow that finishes within the slot.
    fn reschedule_flows(
        &mut self,
        sched: &mut Scheduler<'_, WorldEvent>,
    ) -> Result<(), WorldError> {
        let now = sched.now();
        let end = self.slot_end_time(self.slot)?;
        for i in 0..self.event.flows.len() {
            let f = self.event.flows[i];
            if let Some(h) = f.handle {
                sched.cancel(h);
            }
            let left = self.users[f.user.index()]
                .task
                .as_ref()
                .map_or(0, |t| t.at_user_bits)
                - f.pending_bits.min(
                    self.users[f.user.index()]
                        .task
                        .as_ref()
                        .map_or(0, |t| t.at_user_bits),
                );
            let secs = left as f64 / f.rate_bps;
            let at = SimDuration::from_secs(secs, Rounding::Up)
                .ok()
                .and_then(|d| now.checked_add(d).ok());
            self.event.flows[i].handle = match at {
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
        let flows = std::mem::take(&mut self.event.flows);
        let mut kept = Vec::with_capacity(flows.len());
        for mut f in flows {
            let elapsed = now
                .duration_since(f.last)
                .map_or(0.0, SimDuration::as_secs_f64);
            f.last = now;
            let m = f.user.index();
            let at_user = self.users[m].task.as_ref().map_or(0, |t| t.at_user_bits);
            let sent =
                ((f.rate_bps * elapsed).floor() as u64).min(at_user - f.pending_bits.min(at_user));
            match mode {
                TransmissionMode::Elastic => {
                    // Delivery cannot fail here: the bits were bounded by what the user holds.
                    let _ = self.deliver(m, f.uav, sent);
                }
                TransmissionMode::Fixed => f.pending_bits += sent,
            }
            kept.push(f);
        }
        self.event.flows = kept;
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
        let at_user = self.users[m].task.as_ref().map_or(0, |t| t.at_user_bits);
        self.deliver(m, uav, at_user)?;
        self.event.flows.retain(|f| f.user != user);
        self.event.finished[m] = true;
        // The finished user no longer interferes: recompute the rates of the rest.
        let finished = &self.event.finished;
        let remaining: Vec<_> = self
            .plan
            .requests
            .iter()
            .copied()
            .filter(|r| !finished[r.user.index()])
            .collect();
        self.compute_rates(&remaining, self.slot, false)?;
        for i in 0..self.event.flows.len() {
            let (rate, _) = self.user_rate(self.event.flows[i].user);
            self.event.flows[i].rate_bps = rate;
        }
        self.event.flows.retain(|f| f.rate_bps > 0.0);
        self.reschedule_flows(sched)
    }

    /// At the slot's end: cut every flow (called once, before the UAVs compute).
    pub(super) fn cut_flows(&mut self, now: SimTime) {
        self.settle_flows(now);
        if self.cfg.mode == TransmissionMode::Fixed {
            // A task that did not go whole within the slot: a transmission failure each.
            for _ in 0..self.event.flows.len() {
                self.stats.fixed_failures += 1;
                self.counters.record(Constraint::FixedMode);
            }
        }
        self.event.flows.clear();
    }
}
