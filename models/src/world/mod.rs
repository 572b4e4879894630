//! The NTN world as a kernel model (the multi-agent environment over it is `ntnsim-env`'s).
//!
//! [`World`] turns MODEL.md's "Order of one slot" into events of the kernel. It is three
//! parts, as a physics pipeline is: its setup (the configuration and the models built from
//! it, read by everything), its state (users, UAVs, the plan, counters, statistics: plain
//! data), and the stages of the slot, each owning its scratch and borrowing only the state
//! it reads and changes — so each stage's signature shows its data flow. When the stages run
//! is the timing's ([`Timing::Slotted`] or [`Timing::Event`]), one trait with an
//! implementation each. The events are ranked in one table, [`EVENT_TABLE`]:
//!
//! | MODEL.md step | file |
//! |---|---|
//! | the events and their ranks | `events` |
//! | the setup: configuration, derived quantities, channel and mobility | `setup` |
//! | the first state: starting positions, each user's streams | `init` |
//! | the state: users, UAVs, the plan, statistics | `state` |
//! | where every random draw comes from | `draws` |
//! | 1–2: association, the estimates | `association` |
//! | 2–3: link requests, NOMA rates, delivery | `uplink` |
//! | 4, 6: the UAVs' and the HAP's CPUs | `cpus` |
//! | 5: the backhaul to the HAP | `forwarding` |
//! | 7, 1: AoI, reward, the next slot's tasks | `slot_end` |
//! | 8: the users' and the UAVs' motion | `motion` |
//! | when the stages run: the timing trait, slotted timing | `timing` |
//! | event timing: uplinks, forwards and the HAP as fluid flows | `flows` |
//!
//! The agents' decisions come in at each decision epoch through [`World::decide`], as the
//! slot's [`SlotPlan`] (physical units: velocities, powers, shares), after which the next
//! `Decide` event applies it.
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

mod association;
pub mod config;
mod cpus;
mod draws;
mod events;
mod flows;
mod forwarding;
mod init;
mod motion;
mod setup;
mod slot_end;
mod state;
mod timing;
mod uplink;

use nalgebra::Vector3;
use ntnsim_engine::{Model, RandomStreams, Scheduler, SimDuration};

pub use config::{HapConfig, RadioConfig, TaskConfig, Timing, UavConfig, UserConfig, WorldConfig};
pub use draws::{CSI_CELL_WORDS, FADING_BLOCK_WORDS, TASK_SLOT_WORDS};
pub use events::{EVENT_TABLE, EventRow, WorldEvent};
pub use state::{
    BitsBreakdown, ScheduledLink, SlotPlan, UavState, UserState, WorldError, WorldStats,
};

use self::association::Association;
use self::cpus::{HapCpu, UavCpu};
use self::draws::LARGE_SCALE_UNUSED;
use self::flows::EventFlows;
use self::forwarding::Forwarding;
use self::motion::Motion;
use self::setup::Setup;
use self::state::State;
use self::timing::{Cx, SlotTiming, Slotted};
use self::uplink::Uplink;
use crate::counters::ConstraintCounters;
use crate::geometry::{Aerial, Ground};
use crate::ids::{UavId, UserId};
use crate::noma::NomaGrid;
use crate::validate::Issue;

/// The NTN world: its setup, its state, the stages of a slot and the timing that runs them.
pub struct World {
    setup: Setup,
    state: State,
    stages: Stages,
    timing: Box<dyn SlotTiming>,
}

/// The stages of a slot, each with its scratch: reused from slot to slot, and from one
/// episode's world to the next ([`WorldBuffers`]), so that a step allocates nothing once warm
/// (`agents/tests/allocations.rs` counts). Every use clears or overwrites what it reads.
#[derive(Debug, Clone)]
struct Stages {
    association: Association,
    uplink: Uplink,
    uav_cpu: UavCpu,
    forwarding: Forwarding,
    hap_cpu: HapCpu,
    motion: Motion,
}

/// A world's working buffers, carried from one episode's world to the next of the same
/// configuration ([`World::into_buffers`], [`World::reuse`]), so that it allocates nothing
/// the last one warmed.
pub struct WorldBuffers {
    stages: Stages,
    timing: Box<dyn SlotTiming>,
    requests: Vec<crate::noma::LinkRequest>,
    links: Vec<ScheduledLink>,
    arrivals: Vec<Vec<(UserId, u64)>>,
}

/// A slot's plan open for the agents' decisions ([`World::decide`]).
#[derive(Debug)]
pub struct Deciding<'w> {
    /// The world's configuration.
    pub config: &'w WorldConfig,
    /// The users, as associated this slot.
    pub users: &'w [UserState],
    /// The slot's plan, its decisions cleared.
    pub plan: &'w mut SlotPlan,
    /// Where a decoder counts the values it clips.
    pub counters: &'w mut ConstraintCounters,
}

impl World {
    /// A world from a configuration that [`WorldConfig::validate`] accepts, seeded with
    /// `seed`: the initial positions, and every later draw, come from its streams.
    pub fn new(cfg: WorldConfig, seed: u64) -> Result<World, Vec<Issue>> {
        let issues = cfg.validate();
        if !issues.is_empty() {
            return Err(issues);
        }
        let setup = Setup::of(cfg)?;
        let cfg = &setup.cfg;
        let streams = RandomStreams::new(seed);
        // Users are placed first, then UAVs, from one `"init"` stream.
        let mut init = streams.stream("init");
        let large_scale = setup
            .channel
            .large_scale_stream()
            .unwrap_or(LARGE_SCALE_UNUSED);
        let users = init::initial_users(cfg, &streams, &mut init, large_scale);
        let uavs = init::initial_uavs(cfg, &mut init);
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
        let timing: Box<dyn SlotTiming> = match cfg.timing {
            Timing::Slotted => Box::new(Slotted),
            Timing::Event => Box::<EventFlows>::default(),
        };
        let stages = Stages {
            association: Association::default(),
            uplink: Uplink::new(grid),
            uav_cpu: UavCpu::default(),
            forwarding: Forwarding::default(),
            hap_cpu: HapCpu::default(),
            motion: Motion::default(),
        };
        let state = State {
            users,
            uavs,
            slot: 0,
            awaiting_actions: false,
            done: false,
            plan,
            counters: ConstraintCounters::default(),
            stats: WorldStats::default(),
            reward: 0.0,
        };
        Ok(World {
            setup,
            state,
            stages,
            timing,
        })
    }

    /// The configuration.
    pub fn config(&self) -> &WorldConfig {
        &self.setup.cfg
    }

    /// The slot being played (1-based; 0 before the first).
    pub fn slot(&self) -> u64 {
        self.state.slot
    }

    /// The users.
    pub fn users(&self) -> &[UserState] {
        &self.state.users
    }

    /// The UAVs.
    pub fn uavs(&self) -> &[UavState] {
        &self.state.uavs
    }

    /// The HAP's position.
    pub fn hap_position(&self) -> Aerial {
        self.setup.derived.hap
    }

    /// The current slot's plan (after actions were applied).
    pub fn plan(&self) -> &SlotPlan {
        &self.state.plan
    }

    /// Constraint projections so far.
    pub fn counters(&self) -> &ConstraintCounters {
        &self.state.counters
    }

    /// Run-wide statistics.
    pub fn stats(&self) -> &WorldStats {
        &self.state.stats
    }

    /// The last slot's reward `−(1/M) Σ A_m`.
    pub fn reward(&self) -> f64 {
        self.state.reward
    }

    /// Whether the episode is over.
    pub fn is_done(&self) -> bool {
        self.state.done
    }

    /// Whether every user has completed all its tasks.
    pub fn all_tasks_completed(&self) -> bool {
        self.state
            .users
            .iter()
            .all(|u| u.completed_tasks >= self.setup.cfg.tasks.tasks_per_user)
    }

    /// Whether the world waits for the agents' actions (at a decision epoch).
    pub fn awaiting_actions(&self) -> bool {
        self.state.awaiting_actions
    }

    /// The robust-rate factor `G_ε / Ĝ` of the CSI model.
    pub fn robust_factor(&self) -> f64 {
        self.setup.derived.robust_factor
    }

    /// The bandwidth of one subchannel, Hz.
    pub fn subchannel_bandwidth_hz(&self) -> f64 {
        self.setup.derived.subchannel_bandwidth_hz
    }

    /// The mean normalized gain `E[G] = E[g]/σ²` between the ground point `ground` and the
    /// aerial point `at`, over the channel model's random part (fading, LoS state, shadowing):
    /// what an agent that knows the positions and the channel's statistics predicts, e.g.
    /// for a UAV position it has not flown to.
    pub fn mean_normalized_gain(&self, ground: &Ground, at: &Aerial) -> f64 {
        self.setup.channel.mean_gain(ground, at) / self.setup.derived.noise_w
    }

    /// The backhaul rate `(rateU2U)` of UAV `uav` (index) at `power_w`, from its position now,
    /// bit/s.
    pub fn backhaul_rate_bps(&self, uav: usize, power_w: f64) -> f64 {
        let position = &self.state.uavs[uav].position;
        self.setup
            .derived
            .backhaul
            .rate_bps(power_w, position, &self.setup.derived.hap)
    }

    /// The slot length.
    pub fn slot_duration(&self) -> SimDuration {
        self.setup.derived.slot
    }

    /// Where every generated bit is now.
    pub fn bits_breakdown(&self) -> BitsBreakdown {
        let mut b = BitsBreakdown {
            generated: self.state.stats.generated_bits,
            computed: self.state.stats.completed_bits,
            ..Default::default()
        };
        for t in self.state.users.iter().filter_map(|u| u.task.as_ref()) {
            b.at_users += t.at_user_bits();
            b.in_uav_buffers += t.buffered_total_bits();
            b.at_hap += t.at_hap_bits();
            b.computed += t.computed_bits();
        }
        b
    }

    /// The world's working buffers, emptied, for the next episode's world of the same
    /// configuration ([`World::reuse`]).
    pub fn into_buffers(self) -> WorldBuffers {
        let mut plan = self.state.plan;
        plan.requests.clear();
        plan.links.clear();
        WorldBuffers {
            stages: self.stages,
            timing: self.timing.emptied(),
            requests: plan.requests,
            links: plan.links,
            arrivals: self
                .state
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
    pub fn reuse(&mut self, b: WorldBuffers) {
        self.stages = b.stages;
        self.timing = b.timing;
        self.state.plan.requests = b.requests;
        self.state.plan.links = b.links;
        for (uav, arrivals) in self.state.uavs.iter_mut().zip(b.arrivals) {
            uav.arrivals = arrivals;
        }
    }

    /// At a decision epoch: the slot's plan, its last decisions cleared, for the agents'
    /// decoder to write, beside what it reads (the configuration, the users as associated
    /// this slot) and the counters of its clips. The world stops waiting for actions; the
    /// next `Decide` event applies the plan.
    pub fn decide(&mut self) -> Deciding<'_> {
        let s = &mut self.state;
        s.plan.clear_decisions();
        s.awaiting_actions = false;
        Deciding {
            config: &self.setup.cfg,
            users: &s.users,
            plan: &mut s.plan,
            counters: &mut s.counters,
        }
    }

    /// Step 1–2 (`SlotStart`): the slot starts, its users are associated, and the world
    /// waits for the agents.
    fn start_slot(&mut self, slot: u64) {
        let s = &mut self.state;
        s.slot = slot;
        let (users, uavs) = (&mut s.users, &s.uavs);
        self.stages
            .association
            .run(&self.setup, users, uavs, &mut s.counters, slot);
        s.awaiting_actions = true;
    }

    /// Step 2 (`Decide`): the decoded plan's links get their rates, and the timing schedules
    /// the slot.
    fn apply_plan(&mut self, sched: &mut Scheduler<'_, WorldEvent>) -> Result<(), WorldError> {
        let s = &mut self.state;
        self.stages.uplink.plan_links(
            &self.setup,
            &mut s.users,
            &s.uavs,
            &mut s.plan,
            &mut s.counters,
            s.slot,
        );
        s.stats.record_powers(&self.setup.cfg, &s.users, &s.plan);
        let mut cx = Cx {
            setup: &self.setup,
            state: &mut self.state,
            stages: &mut self.stages,
        };
        self.timing.start(&mut cx, sched)
    }

    /// Steps 7–8 (`SlotEnd`): completions, AoI, reward, motion; then the next slot's tasks
    /// and start.
    fn end_slot(
        &mut self,
        slot: u64,
        sched: &mut Scheduler<'_, WorldEvent>,
    ) -> Result<(), WorldError> {
        let now = sched.now();
        let s = &mut self.state;
        s.reward = slot_end::settle_ages(&mut s.users, &mut s.stats, slot, now);
        let velocity = &s.plan.uav_velocity;
        self.stages.motion.run(
            &self.setup,
            &mut s.users,
            &mut s.uavs,
            velocity,
            &mut s.counters,
        );
        let done = self.all_tasks_completed() || slot >= self.setup.cfg.horizon_slots;
        self.state.done = done;
        if done {
            return Ok(());
        }
        slot_end::draw_arrivals(&self.setup, &mut self.state.users, slot, now, sched)?;
        sched.at(now, WorldEvent::SlotStart { slot: slot + 1 })?;
        Ok(())
    }

    /// Step 4 (`UavCompute`) at `uav`.
    fn uav_compute(&mut self, uav: UavId) -> Result<(), WorldError> {
        let s = &mut self.state;
        self.stages.uav_cpu.run(
            &self.setup,
            &mut s.users,
            &mut s.uavs[uav.index()],
            uav,
            &s.plan.uav_share,
            &mut s.counters,
        )
    }

    /// Step 5 (`Forward`, slotted timing) at `uav`.
    fn forward(&mut self, uav: UavId) -> Result<(), WorldError> {
        let s = &mut self.state;
        self.stages.forwarding.run(
            &self.setup,
            &mut s.users,
            &mut s.uavs[uav.index()],
            uav,
            s.plan.backhaul_power_w[uav.index()],
            &mut s.counters,
        )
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
        let now = sched.now();
        let mut cx = Cx {
            setup: &self.setup,
            state: &mut self.state,
            stages: &mut self.stages,
        };
        match event {
            WorldEvent::TaskArrival { user } => {
                let s = &mut self.state;
                let u = &mut s.users[user.index()];
                slot_end::new_task(&self.setup, u, user, &mut s.stats, s.slot, now);
            }
            WorldEvent::SlotStart { slot } => self.start_slot(slot),
            WorldEvent::Decide { .. } => self.apply_plan(sched)?,
            WorldEvent::TransmissionEnd { user, uav } => {
                self.timing.transmission_end(&mut cx, user, uav, sched)?
            }
            WorldEvent::UavCompute { uav } => {
                self.timing.before_uav_compute(&mut cx, now);
                self.uav_compute(uav)?
            }
            WorldEvent::Forward { uav } => self.forward(uav)?,
            WorldEvent::HapCompute => self.timing.hap_compute(&mut cx, now)?,
            WorldEvent::HapTaskDone { user } => self.timing.hap_task_done(&mut cx, user, sched)?,
            WorldEvent::ForwardEnd { uav, user } => {
                self.timing.forward_end(&mut cx, uav, user, sched)?
            }
            WorldEvent::SlotEnd { slot } => self.end_slot(slot, sched)?,
        }
        Ok(())
    }
}
