//! The NTN world as a kernel model, and the multi-agent environment around it.
//!
//! [`World`] turns MODEL.md's "Order of one slot" into events of the kernel, ranked so that at
//! one instant they come out in the model's order:
//!
//! | rank | event | MODEL.md step |
//! |---|---|---|
//! | 0 | [`WorldEvent::TransmissionEnd`] | 3: a user's uplink bits reach its UAV |
//! | 1 | [`WorldEvent::UavCompute`] | 4: the UAV computes its share of this slot's arrivals |
//! | 2 | [`WorldEvent::Forward`] | 5: the UAV forwards earlier slots' bits to the HAP |
//! | 2 | [`WorldEvent::ForwardEnd`] | 5 (event timing): one task's bits reach the HAP |
//! | 3 | [`WorldEvent::HapTaskDone`] | 6 (event timing): the HAP finished a task |
//! | 4 | [`WorldEvent::HapCompute`] | 6: the HAP computes with its shares |
//! | 5 | [`WorldEvent::SlotEnd`] | 7–8: AoI and reward; UAVs and users move |
//! | 6 | [`WorldEvent::TaskArrival`] | 1: a new task appears |
//! | 7 | [`WorldEvent::SlotStart`] | 1: association, channel draws; the agents observe |
//! | 8 | [`WorldEvent::Decide`] | 2: the agents' actions, decoded and projected, take effect |
//!
//! In [`Timing::Slotted`] the events of steps 3–8 all fall on the slot's last instant. In
//! [`Timing::Event`] each uplink and each task's computation at the HAP is a fluid flow whose
//! end is an event at its exact instant, and the flows that shared the subchannels or the CPU
//! get new rates when one ends (see the `event` module).
//!
//! Randomness is addressed by coordinates: the channel draws of user `m` towards UAV `u` in
//! slot `t` come from user `m`'s own substream, sought to the block of `(t, u)`, so a draw
//! does not depend on which other draws were made — the same fading realizations face every
//! policy (common random numbers), whatever the association or the thread.

pub mod config;
mod env;
mod event;
mod observe;

use nalgebra::Vector3;
use ntnsim_engine::{
    Event, FieldValue, FieldVisitor, Model, RandomStreams, Rank, Rounding, ScheduleError,
    Scheduler, SimDuration, SimTime, StreamRng,
};
use rand::RngExt;
use serde::Serialize;

pub use config::{
    ConfigIssue, HapConfig, RadioConfig, TaskConfig, Timing, UavConfig, UserConfig, WorldConfig,
};
pub use env::{ActionError, AgentSpec, Env, EnvError, StepInfo, StepResult};
pub use observe::{ActionLayout, AgentSizes};

use crate::aoi::{ContinuousAge, SlotAge};
use crate::channel::ChannelModel;
use crate::compute::{TransmissionMode, hap_compute, uav_compute};
use crate::counters::{Constraint, ConstraintCounters};
use crate::csi::CsiModel;
use crate::geometry::{Aerial, BoundingBox, Ground};
use crate::ids::{SubchannelId, TaskId, UavId, UserId};
use crate::mobility::{MobilityState, UserMobility};
use crate::noma::{
    LinkRequest, NomaCaps, NomaGrid, NomaParams, NomaSolver, Transmission, project_requests,
};
use crate::tasks::{Task, TaskError};
use crate::units::noise_power_w;

/// Words of a user's fading substream reserved for one `(slot, UAV)` block.
const DRAW_BLOCK_WORDS: u128 = 1 << 12;

/// The world's events. See the module documentation for their ranks.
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

impl Event for WorldEvent {
    fn rank(&self) -> Rank {
        Rank(match self {
            WorldEvent::TransmissionEnd { .. } => 0,
            WorldEvent::UavCompute { .. } => 1,
            WorldEvent::Forward { .. } => 2,
            WorldEvent::ForwardEnd { .. } => 2,
            WorldEvent::HapTaskDone { .. } => 3,
            WorldEvent::HapCompute => 4,
            WorldEvent::SlotEnd { .. } => 5,
            WorldEvent::TaskArrival { .. } => 6,
            WorldEvent::SlotStart { .. } => 7,
            WorldEvent::Decide { .. } => 8,
        })
    }

    fn kind(&self) -> &'static str {
        match self {
            WorldEvent::TransmissionEnd { .. } => "transmission_end",
            WorldEvent::UavCompute { .. } => "uav_compute",
            WorldEvent::Forward { .. } => "forward",
            WorldEvent::ForwardEnd { .. } => "forward_end",
            WorldEvent::HapTaskDone { .. } => "hap_task_done",
            WorldEvent::HapCompute => "hap_compute",
            WorldEvent::SlotEnd { .. } => "slot_end",
            WorldEvent::TaskArrival { .. } => "task_arrival",
            WorldEvent::SlotStart { .. } => "slot_start",
            WorldEvent::Decide { .. } => "decide",
        }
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
    rng_mobility: StreamRng,
    rng_fading: StreamRng,
    rng_csi: StreamRng,
    rng_tasks: StreamRng,
}

/// One UAV's state.
#[derive(Debug, Clone)]
pub struct UavState {
    /// Position.
    pub position: Aerial,
    /// Bits that arrived this slot per user (users in id order).
    arrivals: Vec<(UserId, u64)>,
    /// Cycles used this slot, per user of `arrivals`.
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

/// Quantities derived once from the configuration.
#[derive(Debug, Clone, Copy)]
struct Derived {
    subchannel_bandwidth_hz: f64,
    noise_w: f64,
    robust_factor: f64,
    slot: SimDuration,
    hap: Aerial,
}

/// The NTN world: users, UAVs, the HAP, and the events between them.
pub struct World {
    cfg: WorldConfig,
    d: Derived,
    mobility: Box<dyn UserMobility>,
    channel: Box<dyn ChannelModel>,
    users: Vec<UserState>,
    uavs: Vec<UavState>,
    slot: u64,
    awaiting_actions: bool,
    done: bool,
    plan: SlotPlan,
    grid: NomaGrid,
    solver: NomaSolver,
    counters: ConstraintCounters,
    stats: WorldStats,
    reward: f64,
    event: event::FlowState,
    scratch: Scratch,
}

#[derive(Debug, Clone, Default)]
struct Scratch {
    arrived: Vec<u64>,
    shares: Vec<f64>,
    computed: Vec<u64>,
    order: Vec<usize>,
    ranked: Vec<(f64, usize)>,
    /// Estimated gains of one user to each other UAV on every subchannel (`[v][n]`), drawn
    /// once per user and slot however many of its links need them.
    cross: Vec<Vec<f64>>,
    pairs: Vec<(f64, f64)>,
}

impl World {
    /// A world from a configuration that [`WorldConfig::validate`] accepts, seeded with
    /// `seed`: the initial positions, and every later draw, come from its streams.
    pub fn new(cfg: WorldConfig, seed: u64) -> Result<World, Vec<ConfigIssue>> {
        let issues = cfg.validate();
        if !issues.is_empty() {
            return Err(issues);
        }
        let streams = RandomStreams::new(seed);
        let n = cfg.radio.subchannels;
        let subchannel_bandwidth_hz = cfg.radio.bandwidth_hz / n as f64;
        let slot = SimDuration::from_secs(cfg.slot_s, Rounding::Nearest).map_err(|e| {
            vec![ConfigIssue {
                path: "slot_s".into(),
                message: format!("cannot be represented in nanoseconds: {e}"),
            }]
        })?;
        if slot.as_nanos() == 0 {
            return Err(vec![ConfigIssue {
                path: "slot_s".into(),
                message: "must be at least 1 ns".into(),
            }]);
        }
        let d = Derived {
            subchannel_bandwidth_hz,
            noise_w: noise_power_w(cfg.radio.noise_density, subchannel_bandwidth_hz),
            robust_factor: cfg.csi.robust_factor(),
            slot,
            hap: Aerial::new(
                cfg.hap.position_m[0],
                cfg.hap.position_m[1],
                cfg.hap.position_m[2],
            ),
        };
        let mut init = streams.stream("init");
        let area = cfg.area;
        let place = |given: Option<&Vec<[f64; 2]>>, i: usize, rng: &mut StreamRng| match given {
            Some(ps) => Ground::new(ps[i][0], ps[i][1]),
            None => Ground::new(
                rng.random::<f64>() * area.width_m,
                rng.random::<f64>() * area.height_m,
            ),
        };
        let users: Vec<UserState> = (0..cfg.users.count)
            .map(|i| {
                let position = place(cfg.users.initial_positions_m.as_ref(), i, &mut init);
                UserState {
                    mobility: MobilityState::at(position),
                    task: None,
                    generated_tasks: 0,
                    completed_tasks: 0,
                    slot_age: SlotAge::default(),
                    continuous_age: ContinuousAge::default(),
                    serving: None,
                    gains_est: vec![0.0; n],
                    sent_bits: 0,
                    outage: false,
                    rng_mobility: streams.substream("mobility", i as u64),
                    rng_fading: streams.substream("fading", i as u64),
                    rng_csi: streams.substream("csi", i as u64),
                    rng_tasks: streams.substream("tasks", i as u64),
                }
            })
            .collect();
        let uavs: Vec<UavState> = (0..cfg.uavs.count)
            .map(|i| {
                let g = place(cfg.uavs.initial_positions_m.as_ref(), i, &mut init);
                UavState {
                    position: Aerial::new(g.x, g.y, cfg.uavs.initial_altitude_m),
                    arrivals: Vec::new(),
                    cycles_used: 0.0,
                    backhaul_rate_bps: 0.0,
                    forwarded_bits: 0,
                }
            })
            .collect();
        let grid =
            NomaGrid::new(cfg.uavs.count, n, cfg.radio.max_users_per_subchannel).map_err(|e| {
                vec![ConfigIssue {
                    path: "radio.max_users_per_subchannel".into(),
                    message: e.to_string(),
                }]
            })?;
        let plan = SlotPlan {
            uav_velocity: vec![Vector3::zeros(); cfg.uavs.count],
            requests: Vec::new(),
            links: Vec::new(),
            uav_share: vec![0.0; cfg.users.count],
            hap_share: vec![0.0; cfg.users.count],
            backhaul_power_w: vec![0.0; cfg.uavs.count],
        };
        Ok(World {
            mobility: cfg.users.mobility.build(),
            channel: cfg.channel.build(),
            d,
            users,
            uavs,
            slot: 0,
            awaiting_actions: false,
            done: false,
            plan,
            grid,
            solver: NomaSolver::new(),
            counters: ConstraintCounters::default(),
            stats: WorldStats::default(),
            reward: 0.0,
            event: event::FlowState::default(),
            scratch: Scratch::default(),
            cfg,
        })
    }

    /// The configuration.
    pub fn config(&self) -> &WorldConfig {
        &self.cfg
    }

    /// The slot being played (1-based; 0 before the first).
    pub fn slot(&self) -> u64 {
        self.slot
    }

    /// The users.
    pub fn users(&self) -> &[UserState] {
        &self.users
    }

    /// The UAVs.
    pub fn uavs(&self) -> &[UavState] {
        &self.uavs
    }

    /// The HAP's position.
    pub fn hap_position(&self) -> Aerial {
        self.d.hap
    }

    /// The current slot's plan (after actions were applied).
    pub fn plan(&self) -> &SlotPlan {
        &self.plan
    }

    /// Constraint projections so far.
    pub fn counters(&self) -> &ConstraintCounters {
        &self.counters
    }

    /// Run-wide statistics.
    pub fn stats(&self) -> &WorldStats {
        &self.stats
    }

    /// The last slot's reward `−(1/M) Σ A_m`.
    pub fn reward(&self) -> f64 {
        self.reward
    }

    /// Whether the episode is over.
    pub fn is_done(&self) -> bool {
        self.done
    }

    /// Whether every user has completed all its tasks.
    pub fn all_tasks_completed(&self) -> bool {
        self.users
            .iter()
            .all(|u| u.completed_tasks >= self.cfg.tasks.tasks_per_user)
    }

    /// Whether the world waits for the agents' actions (at a decision epoch).
    pub fn awaiting_actions(&self) -> bool {
        self.awaiting_actions
    }

    /// The robust-rate factor `G_ε / Ĝ` of the CSI model.
    pub fn robust_factor(&self) -> f64 {
        self.d.robust_factor
    }

    /// The bandwidth of one subchannel, Hz.
    pub fn subchannel_bandwidth_hz(&self) -> f64 {
        self.d.subchannel_bandwidth_hz
    }

    /// The slot length.
    pub fn slot_duration(&self) -> SimDuration {
        self.d.slot
    }

    /// Where every generated bit is now.
    pub fn bits_breakdown(&self) -> BitsBreakdown {
        let mut b = BitsBreakdown {
            generated: self.stats.generated_bits,
            computed: self.stats.completed_bits,
            ..Default::default()
        };
        for t in self.users.iter().filter_map(|u| u.task.as_ref()) {
            b.at_users += t.at_user_bits;
            b.in_uav_buffers += t.buffered_total_bits();
            b.at_hap += t.at_hap_bits;
            b.computed += t.computed_bits();
        }
        b
    }

    /// The users whose pending task satisfies `keep`, oldest task first (ties: lower id) —
    /// the order in which every CPU and the backhaul serve tasks.
    fn oldest_first(&self, keep: impl Fn(&Task) -> bool) -> Vec<usize> {
        let mut order = Vec::new();
        self.oldest_first_into(keep, &mut order);
        order
    }

    /// [`World::oldest_first`] into a reused buffer.
    fn oldest_first_into(&self, keep: impl Fn(&Task) -> bool, order: &mut Vec<usize>) {
        order.clear();
        order.extend(
            (0..self.users.len()).filter(|&m| self.users[m].task.as_ref().is_some_and(&keep)),
        );
        order.sort_by_key(|&m| (self.users[m].task.as_ref().map(|t| t.generated_at), m));
    }

    fn slot_start_time(&self, slot: u64) -> Result<SimTime, WorldError> {
        let offset = self
            .d
            .slot
            .checked_mul(slot.saturating_sub(1))
            .map_err(|_| WorldError::Time(slot))?;
        SimTime::ZERO
            .checked_add(offset)
            .map_err(|_| WorldError::Time(slot))
    }

    fn slot_end_time(&self, slot: u64) -> Result<SimTime, WorldError> {
        self.slot_start_time(slot + 1)
    }

    /// The normalized estimated gain `Ĝ` of `user` towards `uav` on every subchannel in slot
    /// `slot`, drawn at its coordinates, into `out`.
    fn draw_estimates(&mut self, user: usize, uav: usize, slot: u64, out: Option<&mut Vec<f64>>) {
        let u = &mut self.users[user];
        let block = (u128::from(slot) * self.uavs.len() as u128 + uav as u128) * DRAW_BLOCK_WORDS;
        u.rng_fading.set_word_pos(block);
        let ground = u.mobility.position;
        let aerial = self.uavs[uav].position;
        let noise = self.d.noise_w;
        let gains = match out {
            Some(v) => v,
            None => &mut u.gains_est,
        };
        gains.clear();
        for _ in 0..self.cfg.radio.subchannels {
            gains.push(
                self.channel
                    .sample_gain(&ground, &aerial, &mut u.rng_fading)
                    / noise,
            );
        }
    }

    /// The true gain around `estimate` for `(slot, user, uav, subchannel)`.
    fn draw_true(
        &mut self,
        csi: &CsiModel,
        user: usize,
        uav: usize,
        subchannel: usize,
        slot: u64,
        estimate: f64,
    ) -> f64 {
        if csi.is_perfect() {
            return estimate;
        }
        let u = &mut self.users[user];
        let cell = (u128::from(slot) * self.uavs.len() as u128 + uav as u128)
            * self.cfg.radio.subchannels as u128
            + subchannel as u128;
        // A truncated normal by rejection needs two normals at most in nearly every case.
        u.rng_csi.set_word_pos(cell * 64);
        csi.draw_true_gain(estimate, &mut u.rng_csi)
    }

    /// Step 1–2: associate users with tasks and draw their channel estimates.
    fn start_slot(&mut self, slot: u64) {
        self.slot = slot;
        let users = self.users.len();
        let uavs = self.uavs.len();
        // Association by the large-scale gain, best first; ties to the lower UAV id.
        let mut load = vec![0usize; uavs];
        let cap = self.cfg.uavs.max_users.unwrap_or(usize::MAX);
        self.scratch.order.clear();
        self.scratch.order.extend((0..users).filter(|&m| {
            self.users[m]
                .task
                .as_ref()
                .is_some_and(|t| t.at_user_bits > 0)
        }));
        for user in &mut self.users {
            user.serving = None;
        }
        let order = std::mem::take(&mut self.scratch.order);
        let mut ranked = std::mem::take(&mut self.scratch.ranked);
        for &m in &order {
            let ground = self.users[m].mobility.position;
            let mut best: Option<(f64, usize)> = None;
            ranked.clear();
            ranked.extend(
                (0..uavs).map(|u| (self.channel.mean_gain(&ground, &self.uavs[u].position), u)),
            );
            ranked.sort_by(|a, b| b.0.total_cmp(&a.0).then(a.1.cmp(&b.1)));
            for (rank, &(g, u)) in ranked.iter().enumerate() {
                if load[u] < cap {
                    if rank > 0 {
                        self.counters.record(Constraint::UsersPerUav);
                    }
                    best = Some((g, u));
                    break;
                }
            }
            if let Some((_, u)) = best {
                load[u] += 1;
                self.users[m].serving = UavId::from_index(u);
                self.draw_estimates(m, u, slot, None);
            }
        }
        self.scratch.order = order;
        self.scratch.ranked = ranked;
        self.awaiting_actions = true;
    }

    /// Applies a decoded plan: projects link requests, computes the NOMA rates, and for the
    /// slotted timing schedules the slot's events at its end.
    fn apply_plan(&mut self, sched: &mut Scheduler<'_, WorldEvent>) -> Result<(), WorldError> {
        let slot = self.slot;
        let caps = NomaCaps {
            max_subchannels_per_user: self.cfg.radio.max_subchannels_per_user,
            max_users_per_subchannel: self.cfg.radio.max_users_per_subchannel,
            max_power_w: self.cfg.users.max_power_w,
        };
        for user in &mut self.users {
            user.sent_bits = 0;
            user.outage = false;
        }
        let mut requests = std::mem::take(&mut self.plan.requests);
        project_requests(&mut requests, &caps, &mut self.counters);
        self.compute_rates(&requests, slot, true)?;
        self.plan.requests = requests;
        match self.cfg.timing {
            Timing::Slotted => self.schedule_slotted(sched),
            Timing::Event => self.start_flows(sched),
        }
    }

    /// NOMA rates of the projected requests: fills `plan.links`. `count` is false when the
    /// rates are recomputed within a slot (the projections were counted the first time).
    fn compute_rates(
        &mut self,
        requests: &[LinkRequest],
        slot: u64,
        count: bool,
    ) -> Result<(), WorldError> {
        let csi = self.cfg.csi;
        let q = self.d.robust_factor;
        let min_rate = self.cfg.radio.min_rate_bps;
        let b_n = self.d.subchannel_bandwidth_hz;
        let inter = self.cfg.radio.inter_cell_interference && self.uavs.len() > 1;
        self.grid.clear();
        self.plan.links.clear();
        let mut cross = std::mem::take(&mut self.scratch.cross);
        cross.resize(self.uavs.len(), Vec::new());
        let mut pairs = std::mem::take(&mut self.scratch.pairs);
        let mut cross_of = None;
        for r in requests {
            let (m, u, n) = (r.user.index(), r.uav.index(), r.subchannel.index());
            if self.users[m].serving != Some(r.uav) || r.power_w <= 0.0 {
                continue;
            }
            let est = self.users[m].gains_est[n];
            if b_n * (1.0 + q * est * r.power_w).log2() < min_rate {
                if count {
                    self.counters.record(Constraint::MinRate);
                }
                continue;
            }
            let tru = self.draw_true(&csi, m, u, n, slot, est);
            // Gains of this user to the other UAVs on subchannel n: drawn at their own
            // coordinates, so they are the same whoever else transmits.
            pairs.clear();
            if inter {
                if cross_of != Some(m) {
                    for (v, gains) in cross.iter_mut().enumerate() {
                        if v != u {
                            self.draw_estimates(m, v, slot, Some(gains));
                        }
                    }
                    cross_of = Some(m);
                }
                for (v, gains) in cross.iter().enumerate() {
                    if v == u {
                        pairs.push((0.0, 0.0));
                        continue;
                    }
                    let e = gains[n];
                    let t = self.draw_true(&csi, m, v, n, slot, e);
                    pairs.push((e, t));
                }
            }
            let tx = Transmission {
                user: r.user,
                power_w: r.power_w,
                gain_est: est,
                gain_plan: q * est,
                gain_true: tru,
            };
            let pushed = self.grid.push(r.uav, r.subchannel, tx, |v| {
                pairs.get(v.index()).copied().unwrap_or((0.0, 0.0))
            });
            if pushed.is_err() {
                // The projection keeps every cell within its cap; a refusal is counted, not fatal.
                self.counters.record(Constraint::UsersPerSubchannel);
                continue;
            }
            self.plan.links.push(ScheduledLink {
                user: r.user,
                uav: r.uav,
                subchannel: r.subchannel,
                power_w: r.power_w,
                rate_bps: 0.0,
                outage: false,
            });
        }
        self.scratch.cross = cross;
        self.scratch.pairs = pairs;
        let params = NomaParams {
            subchannel_bandwidth_hz: b_n,
            order: self.cfg.radio.sic_order,
            inter_cell_interference: self.cfg.radio.inter_cell_interference,
        };
        let rates = self.solver.solve(&self.grid, &params);
        for (link, rate) in self.plan.links.iter_mut().zip(rates) {
            link.rate_bps = rate.rate_bps;
            link.outage = rate.outage;
        }
        Ok(())
    }

    fn schedule_slotted(
        &mut self,
        sched: &mut Scheduler<'_, WorldEvent>,
    ) -> Result<(), WorldError> {
        let end = self.slot_end_time(self.slot)?;
        let mut last_user = None;
        for link in &self.plan.links {
            if last_user != Some(link.user) {
                sched.at(
                    end,
                    WorldEvent::TransmissionEnd {
                        user: link.user,
                        uav: link.uav,
                    },
                )?;
                last_user = Some(link.user);
            }
        }
        self.schedule_slot_tail(sched, end)
    }

    fn schedule_slot_tail(
        &mut self,
        sched: &mut Scheduler<'_, WorldEvent>,
        end: SimTime,
    ) -> Result<(), WorldError> {
        for u in 0..self.uavs.len() {
            let uav = UavId(u as u16);
            sched.at(end, WorldEvent::UavCompute { uav })?;
            if self.cfg.timing == Timing::Slotted {
                sched.at(end, WorldEvent::Forward { uav })?;
            }
        }
        sched.at(end, WorldEvent::HapCompute)?;
        sched.at(end, WorldEvent::SlotEnd { slot: self.slot })?;
        Ok(())
    }

    /// Delivers `bits` of `user`'s task to `uav` (step 3).
    fn deliver(&mut self, user: usize, uav: UavId, bits: u64) -> Result<(), WorldError> {
        let mode = self.cfg.mode;
        let Some(task) = self.users[user].task.as_mut() else {
            return Ok(());
        };
        let bits = bits.min(task.at_user_bits);
        if bits == 0 {
            return Ok(());
        }
        task.upload(mode, uav, bits, 0)?;
        self.users[user].sent_bits += bits;
        let arrivals = &mut self.uavs[uav.index()].arrivals;
        match arrivals.iter_mut().find(|(u, _)| u.index() == user) {
            Some(a) => a.1 += bits,
            None => arrivals.push((UserId(user as u32), bits)),
        }
        Ok(())
    }

    /// Slotted step 3 for one user: the bits its links carried this slot.
    fn transmission_end_slotted(&mut self, user: UserId) -> Result<(), WorldError> {
        let m = user.index();
        let slot_s = self.cfg.slot_s;
        let mut bits = 0u64;
        let mut uav = None;
        let mut outage = false;
        for l in self.plan.links.iter().filter(|l| l.user == user) {
            uav = Some(l.uav);
            if l.outage {
                outage = true;
                self.stats.outages += 1;
            } else {
                bits += (l.rate_bps * slot_s).floor() as u64;
            }
        }
        self.users[m].outage = outage;
        let Some(uav) = uav else { return Ok(()) };
        let Some(task) = self.users[m].task.as_ref() else {
            return Ok(());
        };
        if self.cfg.mode == TransmissionMode::Fixed {
            if bits < task.at_user_bits {
                // The whole task must go in one slot: a transmission failure.
                self.stats.fixed_failures += 1;
                self.counters.record(Constraint::FixedMode);
                return Ok(());
            }
            bits = task.at_user_bits;
        }
        self.deliver(m, uav, bits)
    }

    /// Step 4 at one UAV: compute its share of this slot's arrivals (C5).
    fn uav_compute(&mut self, uav: UavId) -> Result<(), WorldError> {
        let u = uav.index();
        let mode = self.cfg.mode;
        let mut arrivals = std::mem::take(&mut self.uavs[u].arrivals);
        arrivals.sort_by_key(|a| {
            self.users[a.0.index()]
                .task
                .as_ref()
                .map(|t| (t.generated_at, a.0))
        });
        let s = &mut self.scratch;
        s.arrived.clear();
        s.shares.clear();
        s.arrived.extend(arrivals.iter().map(|a| a.1));
        s.shares
            .extend(arrivals.iter().map(|a| self.plan.uav_share[a.0.index()]));
        s.computed.clear();
        s.computed.resize(arrivals.len(), 0);
        uav_compute(
            &self.cfg.uavs.cpu,
            mode,
            &s.arrived,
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
        let order = self.oldest_first(|t| t.buffered_bits[u] > 0);
        let mut spent = 0u64;
        for m in order {
            let Some(task) = self.users[m].task.as_mut() else {
                continue;
            };
            let held = task.buffered_bits[u];
            let bits = within_budget(self.cfg.mode, held, left_bits).unwrap_or(0);
            if bits > 0 {
                task.compute_buffered_at_uav(uav, bits)?;
                left_bits -= bits;
                spent += bits;
            }
        }
        Ok(spent as f64 * cpu.cycles_per_bit)
    }

    /// Step 5 at one UAV: forward earlier slots' buffered bits, oldest task first (C4).
    fn forward(&mut self, uav: UavId) -> Result<(), WorldError> {
        let mode = self.cfg.mode;
        let mut forwarded = 0;
        for (m, bits) in self.forward_plan(uav) {
            if let Some(task) = self.users[m].task.as_mut() {
                task.forward(mode, uav, bits)?;
                forwarded += bits;
            }
        }
        self.uavs[uav.index()].forwarded_bits = forwarded;
        Ok(())
    }

    /// What `uav` forwards this slot, oldest task first within the backhaul's per-slot budget
    /// (whole tasks only in Fixed mode), as `(user, bits)`; sets its backhaul rate.
    fn forward_plan(&mut self, uav: UavId) -> Vec<(usize, u64)> {
        let u = uav.index();
        let power = self.plan.backhaul_power_w[u];
        let rate = self
            .cfg
            .hap
            .backhaul
            .rate_bps(power, &self.uavs[u].position, &self.d.hap);
        self.uavs[u].backhaul_rate_bps = rate;
        let mut budget = (rate * self.cfg.slot_s).floor() as u64;
        let mode = self.cfg.mode;
        let order = self.oldest_first(|t| t.buffered_bits[u] > 0);
        let mut plan = Vec::new();
        for m in order {
            if budget == 0 {
                break;
            }
            let Some(task) = self.users[m].task.as_ref() else {
                continue;
            };
            let held = task.buffered_bits[u];
            let Some(bits) = within_budget(mode, held, budget) else {
                self.counters.record(Constraint::FixedMode);
                continue;
            };
            budget -= bits;
            plan.push((m, bits));
        }
        plan
    }

    /// Step 6: the HAP computes with its shares over its queue (C6).
    fn hap_compute(&mut self) -> Result<(), WorldError> {
        let mode = self.cfg.mode;
        let mut order = std::mem::take(&mut self.scratch.order);
        self.oldest_first_into(|t| t.at_hap_bits > 0, &mut order);
        self.scratch.order = order;
        let users = &self.users;
        let s = &mut self.scratch;
        s.arrived.clear();
        s.shares.clear();
        for &m in &s.order {
            s.arrived
                .push(users[m].task.as_ref().map_or(0, |t| t.at_hap_bits));
            s.shares.push(self.plan.hap_share[m]);
        }
        s.computed.clear();
        s.computed.resize(s.order.len(), 0);
        hap_compute(
            &self.cfg.hap.cpu,
            mode,
            &s.arrived,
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

    /// Steps 7–8: completions, AoI, reward, motion; then the next slot's tasks and start.
    fn end_slot(
        &mut self,
        slot: u64,
        sched: &mut Scheduler<'_, WorldEvent>,
    ) -> Result<(), WorldError> {
        let now = sched.now();
        let mut sum_age = 0u64;
        for user in &mut self.users {
            let mut newest = None;
            if let Some(task) = user.task.as_mut() {
                task.settle();
                // In event timing the HAP may have finished the task earlier in the slot.
                task.mark_if_complete(now);
                if let Some(at) = task.completed_at {
                    newest = Some(task.generated_slot);
                    user.continuous_age.complete(at, task.generated_at);
                    user.completed_tasks += 1;
                    self.stats.tasks_completed += 1;
                    self.stats.completed_bits += task.size_bits;
                    user.task = None;
                }
            }
            user.slot_age.end_slot(slot, newest);
            user.continuous_age.advance(now);
            sum_age += user.slot_age.get();
        }
        let mean_age = sum_age as f64 / self.users.len() as f64;
        self.reward = -mean_age;
        self.stats.sum_mean_slot_aoi += mean_age;
        self.stats.slots += 1;
        self.move_entities();
        self.done = self.all_tasks_completed() || slot >= self.cfg.horizon_slots;
        if self.done {
            return Ok(());
        }
        let tasks = self.cfg.tasks;
        for (m, user) in self.users.iter_mut().enumerate() {
            if user.task.is_none() && user.generated_tasks < tasks.tasks_per_user {
                user.rng_tasks.set_word_pos(u128::from(slot) * 16);
                if user.rng_tasks.random::<f64>() < tasks.generation_probability {
                    sched.at(
                        now,
                        WorldEvent::TaskArrival {
                            user: UserId(m as u32),
                        },
                    )?;
                }
            }
        }
        sched.at(now, WorldEvent::SlotStart { slot: slot + 1 })?;
        Ok(())
    }

    /// Step 8: UAVs by their velocities under C1/C2 and the limits; users by their mobility.
    fn move_entities(&mut self) {
        let dt = self.cfg.slot_s;
        let area = self.cfg.area;
        for user in &mut self.users {
            self.mobility
                .step(&mut user.mobility, &area, dt, &mut user.rng_mobility);
        }
        let bbox = BoundingBox::of(self.users.iter().map(|u| &u.mobility.position));
        let mut positions: Vec<Aerial> = self.uavs.iter().map(|u| u.position).collect();
        self.cfg.uavs.kinematics.step(
            &mut positions,
            &self.plan.uav_velocity,
            dt,
            bbox.as_ref(),
            &mut self.counters,
        );
        for (u, p) in self.uavs.iter_mut().zip(positions) {
            u.position = p;
        }
    }
}

/// How much of `held` bits a budget of `budget` moves: as much as fits (Elastic), or all of
/// them only if they all fit (Fixed: a task moves whole).
fn within_budget(mode: TransmissionMode, held: u64, budget: u64) -> Option<u64> {
    match mode {
        TransmissionMode::Elastic => Some(held.min(budget)),
        TransmissionMode::Fixed => (held <= budget).then_some(held),
    }
}

impl Model for World {
    type Event = WorldEvent;
    type Error = WorldError;

    fn handle(
        &mut self,
        event: WorldEvent,
        sched: &mut Scheduler<'_, WorldEvent>,
    ) -> Result<(), WorldError> {
        match event {
            WorldEvent::TaskArrival { user } => {
                let now = sched.now();
                self.new_task_at_start(user, now);
            }
            WorldEvent::SlotStart { slot } => self.start_slot(slot),
            WorldEvent::Decide { .. } => self.apply_plan(sched)?,
            WorldEvent::TransmissionEnd { user, uav } => match self.cfg.timing {
                Timing::Slotted => self.transmission_end_slotted(user)?,
                Timing::Event => self.flow_end(user, uav, sched)?,
            },
            WorldEvent::UavCompute { uav } => {
                if self.cfg.timing == Timing::Event {
                    self.cut_flows(sched.now());
                }
                self.uav_compute(uav)?
            }
            WorldEvent::Forward { uav } => self.forward(uav)?,
            WorldEvent::HapCompute => match self.cfg.timing {
                Timing::Slotted => self.hap_compute()?,
                Timing::Event => self.settle_hap_flows(sched.now(), true)?,
            },
            WorldEvent::HapTaskDone { user } => self.hap_task_done(user, sched)?,
            WorldEvent::ForwardEnd { uav, user } => self.forward_end(uav, user, sched)?,
            WorldEvent::SlotEnd { slot } => self.end_slot(slot, sched)?,
        }
        Ok(())
    }
}

impl World {
    fn new_task_at_start(&mut self, user: UserId, now: SimTime) {
        // Events at a slot boundary: TaskArrival (rank 5) comes before SlotStart (rank 6) of
        // the slot it opens, so the generation slot is the one just ended.
        let generated_slot = self.slot;
        let u = &mut self.users[user.index()];
        if u.task.is_some() {
            return;
        }
        let size = self.cfg.tasks.size_bits;
        u.task = Some(Task::new(
            TaskId {
                user,
                index: u.generated_tasks,
            },
            size,
            now,
            generated_slot,
            self.uavs.len(),
        ));
        u.generated_tasks += 1;
        self.stats.tasks_generated += 1;
        self.stats.generated_bits += size;
    }
}
