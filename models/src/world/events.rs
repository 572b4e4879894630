//! The world's events, and the ranks that order those falling on one instant.
//!
//! [`EVENT_TABLE`] is the one place the ranks are written: at one instant the kernel delivers
//! lower ranks first, so the events of a slot come out in MODEL.md's "Order of one slot".
//! In [`super::Timing::Slotted`] steps 3–8 all fall on the slot's last instant; in
//! [`super::Timing::Event`] uplinks, forwards and the HAP's tasks end at their own instants
//! (see the `flows` module), and the rank only breaks ties.

use ntnsim_engine::{Event, FieldValue, FieldVisitor, Rank};

use crate::ids::{UavId, UserId};

/// One kind of world event: its name in traces and fingerprints, its rank, its MODEL.md step.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct EventRow {
    /// The kind's name (traces, fingerprints).
    pub kind: &'static str,
    /// Its rank at one instant (lower first).
    pub rank: u16,
    /// The step of MODEL.md's slot it performs.
    pub step: &'static str,
}

/// Every kind of [`WorldEvent`], in the order they come at one instant.
pub const EVENT_TABLE: [EventRow; 10] = [
    EventRow {
        kind: "transmission_end",
        rank: 0,
        step: "3: a user's uplink bits reach its UAV",
    },
    EventRow {
        kind: "uav_compute",
        rank: 1,
        step: "4: the UAV computes its share of this slot's arrivals",
    },
    EventRow {
        kind: "forward",
        rank: 2,
        step: "5: the UAV forwards earlier slots' bits to the HAP",
    },
    EventRow {
        kind: "forward_end",
        rank: 2,
        step: "5 (event timing): one task's bits reach the HAP",
    },
    EventRow {
        kind: "hap_task_done",
        rank: 3,
        step: "6 (event timing): the HAP finished a task",
    },
    EventRow {
        kind: "hap_compute",
        rank: 4,
        step: "6: the HAP computes with its shares",
    },
    EventRow {
        kind: "slot_end",
        rank: 5,
        step: "7-8: AoI and reward; UAVs and users move",
    },
    EventRow {
        kind: "task_arrival",
        rank: 6,
        step: "1: a new task appears",
    },
    EventRow {
        kind: "slot_start",
        rank: 7,
        step: "1: association, channel draws; the agents observe",
    },
    EventRow {
        kind: "decide",
        rank: 8,
        step: "2: the agents' actions, decoded and projected, take effect",
    },
];

/// The world's events; [`EVENT_TABLE`] gives their ranks.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum WorldEvent {
    /// A user's uplink delivers its bits to its UAV (in event timing: its flow ends).
    TransmissionEnd {
        /// The user.
        user: UserId,
        /// Its serving UAV.
        uav: UavId,
    },
    /// A UAV computes its share of this slot's arrivals.
    UavCompute {
        /// The UAV.
        uav: UavId,
    },
    /// A UAV forwards buffered bits to the HAP.
    Forward {
        /// The UAV.
        uav: UavId,
    },
    /// In event timing: a UAV finished forwarding its part of a user's task to the HAP.
    ForwardEnd {
        /// The UAV.
        uav: UavId,
        /// The user.
        user: UserId,
    },
    /// In event timing: the HAP computed the last bit of a user's task.
    HapTaskDone {
        /// The user.
        user: UserId,
    },
    /// The HAP computes (in event timing: its flows are settled at the slot's end).
    HapCompute,
    /// The slot ends: AoI, reward, motion.
    SlotEnd {
        /// The slot (1-based).
        slot: u64,
    },
    /// A task appears at a user.
    TaskArrival {
        /// The user.
        user: UserId,
    },
    /// A slot starts: the decision epoch.
    SlotStart {
        /// The slot (1-based).
        slot: u64,
    },
    /// The agents' decoded actions take effect.
    Decide {
        /// The slot (1-based).
        slot: u64,
    },
}

impl WorldEvent {
    /// This event's row of [`EVENT_TABLE`].
    fn row(&self) -> &'static EventRow {
        let i = match self {
            WorldEvent::TransmissionEnd { .. } => 0,
            WorldEvent::UavCompute { .. } => 1,
            WorldEvent::Forward { .. } => 2,
            WorldEvent::ForwardEnd { .. } => 3,
            WorldEvent::HapTaskDone { .. } => 4,
            WorldEvent::HapCompute => 5,
            WorldEvent::SlotEnd { .. } => 6,
            WorldEvent::TaskArrival { .. } => 7,
            WorldEvent::SlotStart { .. } => 8,
            WorldEvent::Decide { .. } => 9,
        };
        &EVENT_TABLE[i]
    }
}

impl Event for WorldEvent {
    fn rank(&self) -> Rank {
        Rank(self.row().rank)
    }

    fn kind(&self) -> &'static str {
        self.row().kind
    }

    fn visit_fields(&self, v: &mut dyn FieldVisitor) {
        match *self {
            WorldEvent::TransmissionEnd { user, uav } | WorldEvent::ForwardEnd { uav, user } => {
                v.field("user", FieldValue::U64(u64::from(user.0)));
                v.field("uav", FieldValue::U64(u64::from(uav.0)));
            }
            WorldEvent::UavCompute { uav } | WorldEvent::Forward { uav } => {
                v.field("uav", FieldValue::U64(u64::from(uav.0)))
            }
            WorldEvent::HapCompute => {}
            WorldEvent::SlotEnd { slot }
            | WorldEvent::SlotStart { slot }
            | WorldEvent::Decide { slot } => v.field("slot", FieldValue::U64(slot)),
            WorldEvent::TaskArrival { user } | WorldEvent::HapTaskDone { user } => {
                v.field("user", FieldValue::U64(u64::from(user.0)))
            }
        }
    }
}
