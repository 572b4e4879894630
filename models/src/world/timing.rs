//! When the stages of a slot run (MODEL.md, "Time"): the [`SlotTiming`] trait, which turns a
//! slot's plan into the kernel's events, and its slotted implementation (the paper's: steps
//! 3–8 at the slot's last instant). The event timing's is `flows`'s [`super::flows::EventFlows`].
//!
//! The world hands each event to its stage; where the two timings differ — how a slot's
//! transmissions start and end, what runs before a UAV computes, how the HAP computes, and
//! the event timing's own events — it asks its timing, so no stage forks on the timing.

use std::fmt::Debug;

use ntnsim_engine::{Scheduler, SimTime};

use super::setup::Setup;
use super::state::State;
use super::uplink::deliver_slot;
use super::{Stages, WorldError, WorldEvent};
use crate::ids::{UavId, UserId};

/// What a timing works on: the world's setup, its state and its stages.
pub(super) struct Cx<'a> {
    pub(super) setup: &'a Setup,
    pub(super) state: &'a mut State,
    pub(super) stages: &'a mut Stages,
}

/// A timing: which events a slot's plan becomes, and what the timing-specific ones do.
pub(super) trait SlotTiming: Debug + Send + Sync {
    /// At the decision epoch, the uplink's rates known: schedules the slot's transmissions
    /// and its tail (the CPUs, the backhaul, the slot's end).
    fn start(
        &mut self,
        cx: &mut Cx<'_>,
        sched: &mut Scheduler<'_, WorldEvent>,
    ) -> Result<(), WorldError>;

    /// `TransmissionEnd`: a user's uplink delivers its bits.
    fn transmission_end(
        &mut self,
        cx: &mut Cx<'_>,
        user: UserId,
        uav: UavId,
        sched: &mut Scheduler<'_, WorldEvent>,
    ) -> Result<(), WorldError>;

    /// Before each UAV computes, at the slot's end.
    fn before_uav_compute(&mut self, cx: &mut Cx<'_>, now: SimTime);

    /// `HapCompute`: the HAP's CPU at the slot's end.
    fn hap_compute(&mut self, cx: &mut Cx<'_>, now: SimTime) -> Result<(), WorldError>;

    /// `HapTaskDone`: the HAP computed a task's last queued bit (scheduled by the event
    /// timing only).
    fn hap_task_done(
        &mut self,
        cx: &mut Cx<'_>,
        user: UserId,
        sched: &mut Scheduler<'_, WorldEvent>,
    ) -> Result<(), WorldError>;

    /// `ForwardEnd`: one task's forwarded bits reached the HAP (event timing only).
    fn forward_end(
        &mut self,
        cx: &mut Cx<'_>,
        uav: UavId,
        user: UserId,
        sched: &mut Scheduler<'_, WorldEvent>,
    ) -> Result<(), WorldError>;

    /// This timing as a new world's, on the same buffers (the next episode's world).
    fn emptied(self: Box<Self>) -> Box<dyn SlotTiming>;
}

/// The slot's tail at `end`: each UAV computes (and, with `forwards`, forwards), the HAP
/// computes, the slot ends.
pub(super) fn schedule_slot_tail(
    uavs: usize,
    slot: u64,
    end: SimTime,
    forwards: bool,
    sched: &mut Scheduler<'_, WorldEvent>,
) -> Result<(), WorldError> {
    for u in 0..uavs {
        let uav = UavId::at(u);
        sched.at(end, WorldEvent::UavCompute { uav })?;
        if forwards {
            sched.at(end, WorldEvent::Forward { uav })?;
        }
    }
    sched.at(end, WorldEvent::HapCompute)?;
    sched.at(end, WorldEvent::SlotEnd { slot })?;
    Ok(())
}

/// The paper's timing: every uplink ends, and the slot's tail runs, at the slot's end.
#[derive(Debug, Clone, Copy, Default)]
pub(super) struct Slotted;

impl SlotTiming for Slotted {
    fn start(
        &mut self,
        cx: &mut Cx<'_>,
        sched: &mut Scheduler<'_, WorldEvent>,
    ) -> Result<(), WorldError> {
        let slot = cx.state.slot;
        let end = cx.setup.slot_end_time(slot)?;
        let mut last_user = None;
        for link in &cx.state.plan.links {
            if last_user != Some(link.user) {
                let (user, uav) = (link.user, link.uav);
                sched.at(end, WorldEvent::TransmissionEnd { user, uav })?;
                last_user = Some(link.user);
            }
        }
        schedule_slot_tail(cx.state.uavs.len(), slot, end, true, sched)
    }

    fn transmission_end(
        &mut self,
        cx: &mut Cx<'_>,
        user: UserId,
        _: UavId,
        _: &mut Scheduler<'_, WorldEvent>,
    ) -> Result<(), WorldError> {
        let s = &mut *cx.state;
        let links = &s.plan.links;
        deliver_slot(
            cx.setup,
            &mut s.users,
            &mut s.uavs,
            links,
            &mut s.stats,
            &mut s.counters,
            user,
        )
    }

    fn before_uav_compute(&mut self, _: &mut Cx<'_>, _: SimTime) {}

    fn hap_compute(&mut self, cx: &mut Cx<'_>, _: SimTime) -> Result<(), WorldError> {
        let s = &mut *cx.state;
        let shares = &s.plan.hap_share;
        cx.stages
            .hap_cpu
            .run(cx.setup, &mut s.users, shares, &mut s.counters)
    }

    fn hap_task_done(
        &mut self,
        _: &mut Cx<'_>,
        _: UserId,
        _: &mut Scheduler<'_, WorldEvent>,
    ) -> Result<(), WorldError> {
        Ok(())
    }

    fn forward_end(
        &mut self,
        _: &mut Cx<'_>,
        _: UavId,
        _: UserId,
        _: &mut Scheduler<'_, WorldEvent>,
    ) -> Result<(), WorldError> {
        Ok(())
    }

    fn emptied(self: Box<Self>) -> Box<dyn SlotTiming> {
        self
    }
}
