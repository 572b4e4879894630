//! The multi-agent environment, in the shape of PettingZoo's parallel API.
//!
//! Agents are named `uav_0`, `uav_1`, …, `hap`; their observation and action sizes are known
//! from the configuration before the first step. `reset(seed)` starts an episode and returns
//! the first observations; `step(actions)` applies one action vector per agent, runs the world
//! to the next decision epoch and returns the rewards, the `terminated` / `truncated` flags and
//! an info record; the new observations are then in [`Env::observations`].
//! [`Env::step_decision`] is the same step from a [`Decision`] (what a scheduler decides, by
//! id) instead of the dense vectors, reaching the same bytes; with [`Env::set_observing`] off
//! the observations are not written at all (greedy and the classical schedulers never read
//! them).
//!
//! Actions are checked before anything changes: a wrong number of agents or values, a NaN or
//! an infinity is an [`ActionError`] naming the agent and the index. Finite values outside
//! `[-1, 1]` are clipped into it and counted ([`ntnsim_models::counters::Constraint::ActionRange`]).
//!
//! ```
//! use ntnsim_env::Env;
//! use ntnsim_models::world::WorldConfig;
//! let mut cfg = WorldConfig::default();
//! cfg.users.count = 4;
//! cfg.horizon_slots = 3;
//! let mut env = Env::new(cfg).unwrap();
//! assert_eq!(env.agents().iter().map(|a| a.name.as_str()).collect::<Vec<_>>(), ["uav_0", "uav_1", "hap"]);
//! env.reset(7).unwrap();
//! let actions: Vec<Vec<f32>> = env.agents().iter().map(|a| vec![0.0; a.action_size]).collect();
//! let step = env.step(&actions).unwrap();
//! assert!(step.reward <= 0.0);
//! assert_eq!(env.world().slot(), 2);
//! ```

use ntnsim_engine::{Fingerprint, Record, Recorder, SimTime, Simulation};
use serde::Serialize;

use ntnsim_models::counters::ConstraintCounters;
use ntnsim_models::ids::UserId;
use ntnsim_models::validate::Issue;
use ntnsim_models::world::{World, WorldConfig, WorldError, WorldEvent};

use crate::action_error::ActionError;
use crate::decision::{Decision, LinkChoice, check_decision, decode, decode_decision};
use crate::layout::{ActionLayout, AgentSizes, check_config};
use crate::observe::{observe_hap, observe_uav};

/// One agent's name and sizes.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct AgentSpec {
    /// `uav_0`, `uav_1`, …, or `hap` (PettingZoo's `name_index`).
    pub name: String,
    /// Values in its observation.
    pub observation_size: usize,
    /// Values in its action.
    pub action_size: usize,
}

impl AgentSpec {
    /// The agents of a world of `cfg`, UAVs first then the HAP, known without building it.
    pub fn all_of(cfg: &WorldConfig) -> Vec<AgentSpec> {
        let sizes = AgentSizes::of(cfg);
        let mut agents: Vec<AgentSpec> = (0..cfg.uavs.count)
            .map(|u| AgentSpec {
                name: format!("uav_{u}"),
                observation_size: sizes.uav_observation,
                action_size: sizes.uav_action,
            })
            .collect();
        agents.push(AgentSpec {
            name: "hap".into(),
            observation_size: sizes.hap_observation,
            action_size: sizes.hap_action,
        });
        agents
    }
}

/// What can go wrong with the environment.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum EnvError {
    /// The configuration is invalid; every issue is listed.
    #[error("invalid world configuration: {}", .0.iter().map(|i| i.to_string()).collect::<Vec<_>>().join("; "))]
    Config(Vec<Issue>),
    /// A bad action.
    #[error(transparent)]
    Action(#[from] ActionError),
    /// `step` before `reset`, or after the episode ended.
    #[error("{0}")]
    State(&'static str),
    /// The world failed (a bug, reported).
    #[error("the world failed: {0}")]
    World(#[from] WorldError),
}

/// What happened in one step.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StepInfo {
    /// The slot that was played.
    pub slot: u64,
    /// The mean slot AoI at its end.
    pub mean_slot_aoi: f64,
    /// Tasks completed in it.
    pub completions: u64,
    /// Link outages in it.
    pub outages: u64,
    /// Constraint projections in it, per constraint.
    pub clips: ConstraintCounters,
}

/// The result of one step.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StepResult {
    /// The reward every agent gets (the paper's is shared: `−(1/M) Σ A_m`).
    pub reward: f32,
    /// Every user has completed all its tasks.
    pub terminated: bool,
    /// The horizon was reached first.
    pub truncated: bool,
    /// Details.
    pub info: StepInfo,
}

/// The multi-agent environment.
pub struct Env {
    cfg: WorldConfig,
    agents: Vec<AgentSpec>,
    layout: ActionLayout,
    sim: Option<Simulation<World, (Fingerprint, Option<Recorder>)>>,
    trace_limit: Option<usize>,
    observations: Vec<Vec<f32>>,
    /// Whether `reset` and the steps write the observations (see [`Env::set_observing`]).
    observing: bool,
    /// A decision's links in the dense decoder's order (reused from step to step).
    sorted_links: Vec<LinkChoice>,
}

impl Env {
    /// An environment for `cfg`, which is validated here.
    pub fn new(cfg: WorldConfig) -> Result<Env, EnvError> {
        let issues = check_config(&cfg);
        if !issues.is_empty() {
            return Err(EnvError::Config(issues));
        }
        let agents = AgentSpec::all_of(&cfg);
        let observations = vec![Vec::new(); agents.len()];
        Ok(Env {
            layout: ActionLayout::of(&cfg),
            cfg,
            agents,
            sim: None,
            observations,
            trace_limit: None,
            observing: true,
            sorted_links: Vec::new(),
        })
    }

    /// The agents, UAVs first then the HAP.
    pub fn agents(&self) -> &[AgentSpec] {
        &self.agents
    }

    /// Where each decision sits in the action vectors.
    pub fn layout(&self) -> ActionLayout {
        self.layout
    }

    /// The configuration.
    pub fn config(&self) -> &WorldConfig {
        &self.cfg
    }

    /// Starts an episode seeded with `seed` and returns the first observations.
    pub fn reset(&mut self, seed: u64) -> Result<&[Vec<f32>], EnvError> {
        // The old episode goes first, so two worlds are never held at once (at 10⁵ users a
        // world is hundreds of MiB); its reusable buffers (the world's scratch, the queue's
        // buckets) go on into the new one, which so allocates nothing the last one warmed.
        let old = self.sim.take().map(|sim| {
            let (world, queue) = sim.into_queue();
            (world.into_buffers(), queue)
        });
        let mut world = World::new(self.cfg.clone(), seed).map_err(EnvError::Config)?;
        let queue = old.map(|(buffers, queue)| {
            world.reuse(buffers);
            queue
        });
        let observer = (
            Fingerprint::new(),
            self.trace_limit.map(Recorder::with_limit),
        );
        let mut sim = match queue {
            Some(queue) => Simulation::reusing(world, observer, queue),
            None => Simulation::with_observer(world, observer),
        };
        for m in 0..self.cfg.users.count {
            sim.schedule(
                SimTime::ZERO,
                WorldEvent::TaskArrival {
                    user: UserId::at(m),
                },
            )
            .map_err(WorldError::from)?;
        }
        sim.schedule(SimTime::ZERO, WorldEvent::SlotStart { slot: 1 })
            .map_err(WorldError::from)?;
        sim.run_while(|w, _| !w.awaiting_actions() && !w.is_done())?;
        self.sim = Some(sim);
        self.observe_if_observing();
        Ok(&self.observations)
    }

    /// The observations at the current decision epoch, one per agent (empty while
    /// [`Env::set_observing`] is off, until [`Env::observe`]).
    pub fn observations(&self) -> &[Vec<f32>] {
        &self.observations
    }

    /// Whether `reset` and every step write the observations (on by default). A policy that
    /// reads the world, not the observations (greedy, the classical schedulers, through
    /// [`Env::step_decision`]), is played with it off: at 1000 users the observations are
    /// 8 × 40 k floats a slot nobody reads. Turning it on observes the current epoch at once.
    pub fn set_observing(&mut self, on: bool) {
        self.observing = on;
        self.observe_if_observing();
    }

    /// Whether the observations are written at every epoch.
    pub fn observing(&self) -> bool {
        self.observing
    }

    /// The world (for heuristic policies, records and tests). Panics before the first reset.
    pub fn world(&self) -> &World {
        self.sim
            .as_ref()
            .expect("Env::world called before Env::reset")
            .model()
    }

    /// The world, if an episode was started.
    pub fn try_world(&self) -> Option<&World> {
        self.sim.as_ref().map(|s| s.model())
    }

    /// The fingerprint of every event delivered since the reset.
    pub fn fingerprint(&self) -> Option<Fingerprint> {
        self.sim.as_ref().map(|s| s.observer().0)
    }

    /// Keep the first `limit` delivered events of each episode as a trace (see
    /// [`Env::trace`]); `None` keeps none (the default).
    pub fn set_trace(&mut self, limit: Option<usize>) {
        self.trace_limit = limit;
    }

    /// The events delivered since the reset, if a trace was asked for.
    pub fn trace(&self) -> Option<&[Record]> {
        self.sim
            .as_ref()
            .and_then(|s| s.observer().1.as_ref())
            .map(|r| r.records())
    }

    /// Takes out the trace's events delivered since the last call (a writer streams them).
    pub fn take_trace(&mut self) -> Vec<Record> {
        self.sim
            .as_mut()
            .and_then(|s| s.observer_mut().1.as_mut())
            .map(Recorder::take_records)
            .unwrap_or_default()
    }

    /// Events the trace kept in all, taken out or not.
    pub fn trace_kept(&self) -> usize {
        self.sim
            .as_ref()
            .and_then(|s| s.observer().1.as_ref())
            .map_or(0, Recorder::kept)
    }

    /// Delivered events the trace did not keep (past its limit).
    pub fn trace_dropped(&self) -> u64 {
        self.sim
            .as_ref()
            .and_then(|s| s.observer().1.as_ref())
            .map_or(0, Recorder::dropped)
    }

    /// The current simulated time.
    pub fn now(&self) -> SimTime {
        self.sim.as_ref().map_or(SimTime::ZERO, |s| s.now())
    }

    /// Whether the episode has ended.
    pub fn is_done(&self) -> bool {
        self.sim.as_ref().is_none_or(|s| s.model().is_done())
    }

    fn observe_if_observing(&mut self) {
        if self.observing {
            self.observe();
        } else {
            self.observations.iter_mut().for_each(Vec::clear);
        }
    }

    /// Writes the observations of the current decision epoch now (whether or not
    /// [`Env::set_observing`] is on).
    pub fn observe(&mut self) {
        let Some(sim) = self.sim.as_ref() else { return };
        let world = sim.model();
        let uavs = self.cfg.uavs.count;
        for (i, obs) in self.observations.iter_mut().enumerate() {
            if i < uavs {
                observe_uav(world, i, obs);
            } else {
                observe_hap(world, obs);
            }
        }
    }

    fn check(&self, actions: &[Vec<f32>]) -> Result<(), ActionError> {
        let expected = self.agents.iter().map(|a| (a.name.as_str(), a.action_size));
        crate::action_error::check_actions(expected, actions)
    }

    /// Applies one action vector per agent and runs the world to the next decision epoch.
    pub fn step(&mut self, actions: &[Vec<f32>]) -> Result<StepResult, EnvError> {
        self.ready()?;
        self.check(actions)?;
        let layout = self.layout;
        self.advance(|world| decode(world, actions, &layout))
    }

    /// [`Env::step`] with a [`Decision`] instead of the dense vectors: the same world, the
    /// same bytes, without the dense layout's `O(users · subchannels)` per UAV. Checked before
    /// anything changes (sizes, finite values, each link a served user on an existing
    /// subchannel, chosen once).
    pub fn step_decision(&mut self, decision: &Decision) -> Result<StepResult, EnvError> {
        self.ready()?;
        let mut links = std::mem::take(&mut self.sorted_links);
        let checked = check_decision(self.world(), decision, &mut links);
        let result = match checked {
            Ok(()) => self.advance(|world| decode_decision(world, decision, &links)),
            Err(e) => Err(e.into()),
        };
        self.sorted_links = links;
        result
    }

    /// Refuses a step before `reset` or after the episode ended.
    fn ready(&self) -> Result<(), EnvError> {
        match self.sim.as_ref() {
            None => Err(EnvError::State("step called before reset")),
            Some(sim) if sim.model().is_done() => Err(EnvError::State(
                "step called after the episode ended: call reset",
            )),
            Some(_) => Ok(()),
        }
    }

    /// Decodes the slot's plan with `decode`, runs the world to the next decision epoch, and
    /// reports the step.
    fn advance(&mut self, decode: impl FnOnce(&mut World)) -> Result<StepResult, EnvError> {
        let sim = self
            .sim
            .as_mut()
            .ok_or(EnvError::State("step called before reset"))?;
        let before = *sim.model().counters();
        let stats_before = *sim.model().stats();
        let slot = sim.model().slot();
        decode(sim.model_mut());
        let now = sim.now();
        sim.schedule(now, WorldEvent::Decide { slot })
            .map_err(WorldError::from)?;
        sim.run_while(|w, _| !w.awaiting_actions() && !w.is_done())?;
        let world = sim.model();
        let clips = world.counters().since(&before);
        let stats = world.stats();
        let reward = world.reward() as f32;
        let terminated = world.all_tasks_completed();
        let truncated = world.is_done() && !terminated;
        let info = StepInfo {
            slot,
            mean_slot_aoi: -world.reward(),
            completions: stats.tasks_completed - stats_before.tasks_completed,
            outages: stats.outages - stats_before.outages,
            clips,
        };
        self.observe_if_observing();
        Ok(StepResult {
            reward,
            terminated,
            truncated,
            info,
        })
    }
}
