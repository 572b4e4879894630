//! The world's state: users, UAVs, the slot's plan, the counters and the run's statistics —
//! plain data, apart from the stages that change it.

use nalgebra::Vector3;
use ntnsim_engine::{ScheduleError, StreamRng};
use serde::Serialize;

use super::config::WorldConfig;
use crate::aoi::{ContinuousAge, SlotAge};
use crate::counters::ConstraintCounters;
use crate::geometry::Aerial;
use crate::ids::{SubchannelId, UavId, UserId};
use crate::mobility::MobilityState;
use crate::noma::LinkRequest;
use crate::tasks::{Task, TaskError};

/// What can go wrong inside the world (each is a bug, reported rather than hidden).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum WorldError {
    /// The kernel refused an event.
    #[error(transparent)]
    Schedule(#[from] ScheduleError),
    /// A move of bits was refused.
    #[error(transparent)]
    Task(#[from] TaskError),
    /// A time computation overflowed.
    #[error("time overflow at slot {0}")]
    Time(u64),
}

/// Everything the stages of a slot read and change, as plain data.
#[derive(Debug, Clone)]
pub(super) struct State {
    pub(super) users: Vec<UserState>,
    pub(super) uavs: Vec<UavState>,
    /// The slot being played (1-based; 0 before the first).
    pub(super) slot: u64,
    pub(super) awaiting_actions: bool,
    pub(super) done: bool,
    pub(super) plan: SlotPlan,
    pub(super) counters: ConstraintCounters,
    pub(super) stats: WorldStats,
    /// The last slot's reward `−(1/M) Σ A_m`.
    pub(super) reward: f64,
}

/// The users whose pending task satisfies `keep`, oldest task first (ties: lower id) — the
/// order in which every CPU and the backhaul serve tasks — into `order`.
pub(super) fn oldest_first_into(
    users: &[UserState],
    keep: impl Fn(&Task) -> bool,
    order: &mut Vec<usize>,
) {
    order.clear();
    order.extend((0..users.len()).filter(|&m| users[m].task.as_ref().is_some_and(&keep)));
    order.sort_by_key(|&m| (users[m].task.as_ref().map(|t| t.generated_at()), m));
}

/// One link of the current slot after projection, with its rate.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ScheduledLink {
    /// The user.
    pub user: UserId,
    /// Its UAV.
    pub uav: UavId,
    /// The subchannel.
    pub subchannel: SubchannelId,
    /// Power, W.
    pub power_w: f64,
    /// The rate it transmits at, bit/s.
    pub rate_bps: f64,
    /// Whether the true channel could not carry it.
    pub outage: bool,
}

/// The decoded, projected decisions of one slot.
#[derive(Debug, Clone, Default)]
pub struct SlotPlan {
    /// UAV velocities, m/s (before the speed clip).
    pub uav_velocity: Vec<Vector3<f64>>,
    /// Link requests after projection (kept between slots to reuse memory).
    pub requests: Vec<LinkRequest>,
    /// Scheduled links with their rates.
    pub links: Vec<ScheduledLink>,
    /// θ per user for its current task (decoded share; binary in Fixed mode).
    pub uav_share: Vec<f64>,
    /// η per user for its current task.
    pub hap_share: Vec<f64>,
    /// Backhaul power per UAV, W.
    pub backhaul_power_w: Vec<f64>,
}

impl SlotPlan {
    /// Forgets the decoded requests and shares, before a slot's decisions are decoded.
    pub(super) fn clear_decisions(&mut self) {
        self.requests.clear();
        self.uav_share.iter_mut().for_each(|s| *s = 0.0);
        self.hap_share.iter_mut().for_each(|s| *s = 0.0);
    }
}

/// One user's state.
#[derive(Debug, Clone)]
pub struct UserState {
    /// Position and motion.
    pub mobility: MobilityState,
    /// The pending task, if any.
    pub task: Option<Task>,
    /// Tasks generated so far.
    pub generated_tasks: u32,
    /// Tasks completed so far.
    pub completed_tasks: u32,
    /// The paper's slot AoI.
    pub slot_age: SlotAge,
    /// The continuous AoI.
    pub continuous_age: ContinuousAge,
    /// The UAV it is associated with this slot.
    pub serving: Option<UavId>,
    /// Estimated normalized gains `Ĝ` to the serving UAV, per subchannel (this slot).
    pub gains_est: Vec<f64>,
    /// Bits it sent this slot.
    pub sent_bits: u64,
    /// Whether one of its links was in outage this slot.
    pub outage: bool,
    /// Its last finished task, whose storage its next one reuses.
    pub(super) finished_task: Option<Task>,
    pub(super) rng_mobility: StreamRng,
    pub(super) rng_fading: StreamRng,
    /// The channel's large-scale model's own stream (LoS state, shadowing).
    pub(super) rng_large_scale: StreamRng,
    pub(super) rng_csi: StreamRng,
    pub(super) rng_tasks: StreamRng,
}

/// One UAV's state.
#[derive(Debug, Clone)]
pub struct UavState {
    /// Position.
    pub position: Aerial,
    /// Bits that arrived this slot per user (users in id order).
    pub(super) arrivals: Vec<(UserId, u64)>,
    /// Cycles its CPU used this slot.
    pub cycles_used: f64,
    /// Backhaul rate this slot, bit/s.
    pub backhaul_rate_bps: f64,
    /// Bits forwarded this slot.
    pub forwarded_bits: u64,
}

/// Run-wide statistics.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct WorldStats {
    /// Bits of every task generated.
    pub generated_bits: u64,
    /// Bits of tasks completed (all computed).
    pub completed_bits: u64,
    /// Tasks generated.
    pub tasks_generated: u64,
    /// Tasks completed.
    pub tasks_completed: u64,
    /// Link-slots in outage.
    pub outages: u64,
    /// Fixed-mode transmission failures (a task that did not fit one slot).
    pub fixed_failures: u64,
    /// Sum over slots of the mean slot AoI (for the run's average).
    pub sum_mean_slot_aoi: f64,
    /// Slots played.
    pub slots: u64,
    /// Over the user-slots that transmit, the sum of the user's power over `p_max`.
    pub user_power_fraction_sum: f64,
    /// User-slots that transmit (some power on some link).
    pub transmitting_user_slots: u64,
    /// Over the UAV-slots with bits to forward, the sum of the backhaul power over its maximum.
    pub backhaul_power_fraction_sum: f64,
    /// UAV-slots with bits to forward.
    pub forwarding_uav_slots: u64,
}

impl WorldStats {
    /// Books the slot's powers as fractions of their maxima: each transmitting user's total over
    /// its links (after projection, so within C3), and each backhaul with bits to forward.
    pub(super) fn record_powers(
        &mut self,
        cfg: &WorldConfig,
        users: &[UserState],
        plan: &SlotPlan,
    ) {
        let stats = self;
        let p_max = cfg.users.max_power_w;
        // The requests are sorted by user after projection: one run per user.
        let mut i = 0;
        while i < plan.requests.len() {
            let user = plan.requests[i].user;
            let mut power_w = 0.0;
            while i < plan.requests.len() && plan.requests[i].user == user {
                power_w += plan.requests[i].power_w;
                i += 1;
            }
            if power_w > 0.0 {
                stats.user_power_fraction_sum += power_w / p_max;
                stats.transmitting_user_slots += 1;
            }
        }
        let max_w = cfg.hap.backhaul.max_power_w;
        for (u, &power_w) in plan.backhaul_power_w.iter().enumerate() {
            let carries = users
                .iter()
                .filter_map(|m| m.task.as_ref())
                .any(|t| t.buffered_bits().get(u).is_some_and(|&b| b > 0));
            if carries && max_w > 0.0 {
                stats.backhaul_power_fraction_sum += power_w / max_w;
                stats.forwarding_uav_slots += 1;
            }
        }
    }

    /// The users' mean transmit power as a fraction of `p_max`, over the user-slots that
    /// transmit (`None` before any does).
    pub fn mean_user_power_fraction(&self) -> Option<f64> {
        (self.transmitting_user_slots > 0)
            .then(|| self.user_power_fraction_sum / self.transmitting_user_slots as f64)
    }

    /// The UAVs' mean backhaul power as a fraction of its maximum, over the UAV-slots with
    /// bits to forward (`None` before any has).
    pub fn mean_backhaul_power_fraction(&self) -> Option<f64> {
        (self.forwarding_uav_slots > 0)
            .then(|| self.backhaul_power_fraction_sum / self.forwarding_uav_slots as f64)
    }

    /// The paper's objective so far: the mean over the slots played of the mean slot AoI,
    /// in slots (0 before the first slot).
    pub fn mean_slot_aoi(&self) -> f64 {
        self.sum_mean_slot_aoi / self.slots.max(1) as f64
    }
}

/// Where every generated bit is (the conservation identity's terms).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize)]
pub struct BitsBreakdown {
    /// Bits generated.
    pub generated: u64,
    /// At the users.
    pub at_users: u64,
    /// In UAV buffers.
    pub in_uav_buffers: u64,
    /// Queued at the HAP.
    pub at_hap: u64,
    /// Computed (at UAVs or the HAP).
    pub computed: u64,
}
