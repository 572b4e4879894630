//! The NTN world as a kernel model, and the multi-agent environment around it.
//!
//! [`World`] turns MODEL.md's "Order of one slot" into events of the kernel. Each step of the
//! slot has its own file, and the events that run them are ranked in one table,
//! [`EVENT_TABLE`]:
//!
//! | MODEL.md step | file |
//! |---|---|
//! | the events and their ranks | `events` |
//! | the state: users, UAVs, the plan, statistics | `state` |
//! | where every random draw comes from | `draws` |
//! | 1–3: association, link requests, NOMA rates, delivery | `uplink` |
//! | 4, 6: the UAVs' and the HAP's CPUs | `cpus` |
//! | 5: the backhaul to the HAP | `forwarding` |
//! | 7–8: AoI, reward, motion, the next slot's tasks | `slot_end` |
//! | event timing: uplinks, forwards and the HAP as fluid flows | `flows` |
//! | the agents' observations and action layout | `observe` |
//! | a slot's decisions by id, the sparse twin of the action vectors | `decision` |
//! | a bad action or decision, named precisely | `action_error` |
//! | the PettingZoo-shaped environment | `env` |
//!
//! In [`Timing::Slotted`] the events of steps 3–8 all fall on the slot's last instant. In
//! [`Timing::Event`] each uplink and each task's computation at the HAP is a fluid flow whose
//! end is an event at its exact instant, and the flows that shared the subchannels or the CPU
//! get new rates when one ends.
//!
//! Randomness is addressed by coordinates (the `draws` module): the channel draws of user `m`
//! towards UAV `u` in slot `t` come from user `m`'s own substream, sought to the block of
//! `(t, u)`, so a draw does not depend on which other draws were made — the same fading
//! realizations face every policy (common random numbers), whatever the association or the
//! thread.

mod action_error;
pub mod config;
mod cpus;
mod decision;
mod draws;
mod env;
mod events;
mod flows;
mod forwarding;
mod observe;
mod slot_end;
pub mod spaces;
mod state;
mod uplink;

use nalgebra::Vector3;
use ntnsim_engine::{Model, RandomStreams, Rounding, Scheduler, SimDuration, SimTime, StreamRng};
use rand::RngExt;

pub use action_error::ActionError;
pub use config::{HapConfig, RadioConfig, TaskConfig, Timing, UavConfig, UserConfig, WorldConfig};
pub use decision::{Decision, LinkChoice, UNSET};
pub use draws::{CSI_CELL_WORDS, FADING_BLOCK_WORDS, TASK_SLOT_WORDS};
pub use env::{AgentSpec, Env, EnvError, StepInfo, StepResult};
pub use events::{EVENT_TABLE, EventRow, WorldEvent};
pub use observe::{
    ActionLayout, AgentSizes, HapTaskField, NetworkSize, ObservationLayout, UavTaskField,
};
pub use state::{
    BitsBreakdown, ScheduledLink, SlotPlan, UavState, UserState, WorldError, WorldStats,
};

use self::draws::LARGE_SCALE_UNUSED;
use crate::aoi::{ContinuousAge, SlotAge};
use crate::backhaul::Backhaul;
use crate::channel::ChannelModel;
use crate::counters::ConstraintCounters;
use crate::geometry::{Aerial, Ground};
use crate::mobility::{MobilityState, UserMobility};
use crate::noma::{NomaGrid, NomaSolver};
use crate::tasks::Task;
use crate::units::noise_power_w;
use crate::validate::Issue;

/// Quantities derived once from the configuration.
#[derive(Debug, Clone, Copy)]
struct Derived {
    subchannel_bandwidth_hz: f64,
    noise_w: f64,
    robust_factor: f64,
    slot: SimDuration,
    hap: Aerial,
    backhaul: Backhaul,
}

impl Derived {
    fn of(cfg: &WorldConfig) -> Result<Derived, Vec<Issue>> {
        let subchannel_bandwidth_hz = cfg
            .radio
            .subchannel_bandwidth
            .hz(cfg.radio.bandwidth_hz, cfg.radio.subchannels);
        let slot_issue = |message: String| {
            vec![Issue {
                path: "slot_s".into(),
                message,
            }]
        };
        let slot = SimDuration::from_secs(cfg.slot_s, Rounding::Nearest)
            .map_err(|e| slot_issue(format!("cannot be represented in nanoseconds: {e}")))?;
        if slot.as_nanos() == 0 {
            return Err(slot_issue("must be at least 1 ns".into()));
        }
        let [x, y, z] = cfg.hap.position_m;
        Ok(Derived {
            subchannel_bandwidth_hz,
            noise_w: noise_power_w(cfg.radio.noise_density, subchannel_bandwidth_hz),
            robust_factor: cfg.csi.robust_factor(),
            slot,
            hap: Aerial::new(x, y, z),
            backhaul: cfg.hap.backhaul.prepare(),
        })
    }
}

/// The NTN world: users, UAVs, the HAP, and the events between them.
pub struct World {
    cfg: WorldConfig,
    derived: Derived,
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
    flows: flows::FlowState,
    scratch: Scratch,
}

/// Buffers reused from slot to slot, and from one episode's world to the next (with the
/// NOMA grid and solver, the event timing's flows, the plan's requests and links and the
/// UAVs' arrivals: [`Buffers`]),
/// so that a step allocates nothing once warm (`agents/tests/allocations.rs` counts). Every
/// use clears or overwrites what it reads.
#[derive(Debug, Clone, Default)]
struct Scratch {
    /// Per task handed to a CPU: the bits it may compute.
    bits: Vec<u64>,
    /// Per task handed to a CPU: its decoded share.
    shares: Vec<f64>,
    /// Per task handed to a CPU: the bits computed.
    computed: Vec<u64>,
    /// Users, in the order a step serves them.
    order: Vec<usize>,
    /// Users associated with each UAV so far (association).
    load: Vec<usize>,
    /// The UAVs' positions while they move.
    positions: Vec<Aerial>,
    /// `(mean gain, UAV)` of one user, best first (association).
    ranked: Vec<(f64, usize)>,
    /// Estimated gains of one user to each other UAV on every subchannel (`[v][n]`), drawn
    /// once per user and slot however many of its links need them.
    cross: Vec<Vec<f64>>,
    /// `(estimated, true)` cross gains of one link towards every UAV.
    pairs: Vec<(f64, f64)>,
    /// The slot's link draws, for the recomputes within it.
    link_draws: uplink::LinkDraws,
    /// A UAV's forwards this slot, `(user, bits)`.
    forwards: Vec<(usize, u64)>,
}

/// A world's working buffers, carried from one episode's world to the next ([`Env::reset`]).
struct Buffers {
    scratch: Scratch,
    flows: flows::FlowState,
    grid: NomaGrid,
    solver: NomaSolver,
    requests: Vec<crate::noma::LinkRequest>,
    links: Vec<ScheduledLink>,
    arrivals: Vec<Vec<(crate::ids::UserId, u64)>>,
}

/// The starting position of entity `i`: the given one, or uniform in the area.
fn initial_position(
    given: Option<&Vec<[f64; 2]>>,
    i: usize,
    area: &crate::geometry::Area,
    rng: &mut StreamRng,
) -> Ground {
    match given {
        Some(ps) => Ground::new(ps[i][0], ps[i][1]),
        None => Ground::new(
            rng.random::<f64>() * area.width_m,
            rng.random::<f64>() * area.height_m,
        ),
    }
}

impl World {
    /// A world from a configuration that [`WorldConfig::validate`] accepts, seeded with
    /// `seed`: the initial positions, and every later draw, come from its streams.
    pub fn new(cfg: WorldConfig, seed: u64) -> Result<World, Vec<Issue>> {
        let issues = cfg.validate();
        if !issues.is_empty() {
            return Err(issues);
        }
        let derived = Derived::of(&cfg)?;
        let streams = RandomStreams::new(seed);
        // Users are placed first, then UAVs, from one `"init"` stream.
        let mut init = streams.stream("init");
        let channel = cfg.channel.build();
        let large_scale = channel.large_scale_stream().unwrap_or(LARGE_SCALE_UNUSED);
        let users = World::initial_users(&cfg, &streams, &mut init, large_scale);
        let uavs = World::initial_uavs(&cfg, &mut init);
        let grid = NomaGrid::new(
            cfg.uavs.count,
            cfg.radio.subchannels,
            cfg.radio.max_users_per_subchannel,
        )
        .map_err(|e| {
            vec![Issue {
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
            channel,
            derived,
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
            flows: flows::FlowState::default(),
            scratch: Scratch::default(),
            cfg,
        })
    }

    fn initial_users(
        cfg: &WorldConfig,
        streams: &RandomStreams,
        init: &mut StreamRng,
        large_scale: &str,
    ) -> Vec<UserState> {
        (0..cfg.users.count)
            .map(|i| {
                let given = cfg.users.initial_positions_m.as_ref();
                let position = initial_position(given, i, &cfg.area, init);
                UserState {
                    mobility: MobilityState::at(position),
                    task: None,
                    generated_tasks: 0,
                    completed_tasks: 0,
                    slot_age: SlotAge::default(),
                    continuous_age: ContinuousAge::default(),
                    serving: None,
                    gains_est: vec![0.0; cfg.radio.subchannels],
                    sent_bits: 0,
                    outage: false,
                    finished_task: None,
                    rng_mobility: streams.substream("mobility", i as u64),
                    rng_fading: streams.substream("fading", i as u64),
                    rng_large_scale: streams.substream(large_scale, i as u64),
                    rng_csi: streams.substream("csi", i as u64),
                    rng_tasks: streams.substream("tasks", i as u64),
                }
            })
            .collect()
    }

    fn initial_uavs(cfg: &WorldConfig, init: &mut StreamRng) -> Vec<UavState> {
        (0..cfg.uavs.count)
            .map(|i| {
                let given = cfg.uavs.initial_positions_m.as_ref();
                let g = initial_position(given, i, &cfg.area, init);
                UavState {
                    position: Aerial::new(g.x, g.y, cfg.uavs.initial_altitude_m),
                    arrivals: Vec::new(),
                    cycles_used: 0.0,
                    backhaul_rate_bps: 0.0,
                    forwarded_bits: 0,
                }
            })
            .collect()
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
        self.derived.hap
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
        self.derived.robust_factor
    }

    /// The bandwidth of one subchannel, Hz.
    pub fn subchannel_bandwidth_hz(&self) -> f64 {
        self.derived.subchannel_bandwidth_hz
    }

    /// The slot length.
    pub fn slot_duration(&self) -> SimDuration {
        self.derived.slot
    }

    /// Where every generated bit is now.
    pub fn bits_breakdown(&self) -> BitsBreakdown {
        let mut b = BitsBreakdown {
            generated: self.stats.generated_bits,
            computed: self.stats.completed_bits,
            ..Default::default()
        };
        for t in self.users.iter().filter_map(|u| u.task.as_ref()) {
            b.at_users += t.at_user_bits();
            b.in_uav_buffers += t.buffered_total_bits();
            b.at_hap += t.at_hap_bits();
            b.computed += t.computed_bits();
        }
        b
    }

    /// The world's working buffers, emptied, for the next episode's world of the same
    /// configuration ([`World::reuse`]).
    fn into_buffers(self) -> Buffers {
        let mut plan = self.plan;
        plan.requests.clear();
        plan.links.clear();
        Buffers {
            scratch: self.scratch,
            flows: self.flows.emptied(),
            grid: self.grid,
            solver: self.solver,
            requests: plan.requests,
            links: plan.links,
            arrivals: self
                .uavs
                .into_iter()
                .map(|mut u| {
                    u.arrivals.clear();
                    u.arrivals
                })
                .collect(),
        }
    }

    /// Takes over an earlier world's working buffers (of this world's configuration): what
    /// each holds is cleared or overwritten before it is read, so this world runs as it would
    /// on new ones, without allocating what the earlier one warmed.
    fn reuse(&mut self, b: Buffers) {
        self.scratch = b.scratch;
        self.flows = b.flows;
        self.grid = b.grid;
        self.solver = b.solver;
        self.plan.requests = b.requests;
        self.plan.links = b.links;
        for (uav, arrivals) in self.uavs.iter_mut().zip(b.arrivals) {
            uav.arrivals = arrivals;
        }
    }

    /// The users whose pending task satisfies `keep`, oldest task first (ties: lower id) —
    /// the order in which every CPU and the backhaul serve tasks — into `order`.
    pub(super) fn oldest_first_into(&self, keep: impl Fn(&Task) -> bool, order: &mut Vec<usize>) {
        order.clear();
        order.extend(
            (0..self.users.len()).filter(|&m| self.users[m].task.as_ref().is_some_and(&keep)),
        );
        order.sort_by_key(|&m| (self.users[m].task.as_ref().map(|t| t.generated_at()), m));
    }

    /// The instant slot `slot` (1-based) starts: `(slot − 1) Δ`.
    fn slot_start_time(&self, slot: u64) -> Result<SimTime, WorldError> {
        let offset = self
            .derived
            .slot
            .checked_mul(slot.saturating_sub(1))
            .map_err(|_| WorldError::Time(slot))?;
        SimTime::ZERO
            .checked_add(offset)
            .map_err(|_| WorldError::Time(slot))
    }

    /// The instant slot `slot` ends.
    pub(super) fn slot_end_time(&self, slot: u64) -> Result<SimTime, WorldError> {
        self.slot_start_time(slot + 1)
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
