//! Action interfaces: what an outside learner's action vectors mean, chosen when its
//! environment is made (the Python package's `actions=`). Beside the paper's raw action, the
//! structured ones put a learner on a plan that already fills every constraint, so that what it
//! learns is what the plan leaves open:
//!
//! | name | per UAV, per HAP | a zero action plays | the learner chooses |
//! |---|---|---|---|
//! | `paper` | `3 + 2MN + MS`, `U + MS` | the paper's decoding of zeros | every value (MODEL.md "Actions") |
//! | `ranked` | `M`, `M` | greedy | each user's score: radio and both CPUs serve the highest first (the shared plan, [`Ranking::Scores`]) |
//! | `optimiser_priority` | `M`, `M` | the resource optimiser | each user's worth offset at its UAV and at the HAP, for which the optimiser solves everything ([`Optimiser::act_with_offsets`]) |
//! | `optimiser` | as `paper` | the resource optimiser | a correction of every decision of the optimiser's plan (the full-action learners' decoding, docs/full-action.md) |
//!
//! A per-user value is user `m`'s whatever task it has: the decoder writes it at every share
//! position of `m` (`θ`/`η` of `(m, s)` for each `s`), where the plan reads it. Values are
//! taken in `[-1, 1]`; one beyond is clamped there and counted ([`ActionDecoder::decode`]).
//! Adding an interface is one entry in [`INTERFACES`].

use std::fmt;

use ntnsim_env::spaces::Segment;
use ntnsim_env::{ActionError, AgentSpec, Env, check_actions};
use ntnsim_models::world::WorldConfig;

use crate::Policy;
use crate::baselines::PriorityOffsets;
use crate::learned::config::Demonstrator;
use crate::learned::priority::PriorityComposer;
use crate::optimiser::{Optimiser, SolveCounts};
use crate::planner::{Planner, Ranking};

/// Slots of age a worth offset of 1 is worth under `optimiser_priority` and `optimiser`: the
/// full-action learners' setting (`scenarios/paper_full.ron`), where 2 learned and 10 000
/// (enough to reorder anything) did not ([`crate::learned::config::GuideConfig::priority_slots`]).
pub const INTERFACE_PRIORITY_SLOTS: f64 = 2.0;

/// What an outside learner's actions mean.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ActionInterface {
    /// The paper's action, played as given.
    Paper,
    /// One score per user and agent; the shared plan serves the highest first.
    Ranked,
    /// One worth offset per user and agent over the resource optimiser.
    OptimiserPriority,
    /// A correction of every value of the optimiser's action.
    Optimiser,
}

/// One row of the interface table.
#[derive(Debug, Clone, Copy)]
pub struct InterfaceEntry {
    /// The name an environment is asked for it by.
    pub name: &'static str,
    /// The interface.
    pub interface: ActionInterface,
    /// One line on what its values are.
    pub summary: &'static str,
}

/// Every interface, in the order the documentation lists them.
pub const INTERFACES: &[InterfaceEntry] = &[
    InterfaceEntry {
        name: "paper",
        interface: ActionInterface::Paper,
        summary: "the paper's action: velocity, subchannel choices, powers, shares (UAV); backhaul powers, shares (HAP)",
    },
    InterfaceEntry {
        name: "ranked",
        interface: ActionInterface::Ranked,
        summary: "one score per user: the shared plan serves the highest first on the radio and both CPUs (zero: greedy)",
    },
    InterfaceEntry {
        name: "optimiser_priority",
        interface: ActionInterface::OptimiserPriority,
        summary: "one worth offset per user at its UAV (UAV agents) and at the HAP (the HAP), solved for by the resource optimiser (zero: the optimiser)",
    },
    InterfaceEntry {
        name: "optimiser",
        interface: ActionInterface::Optimiser,
        summary: "the paper's layout, every value a correction of the resource optimiser's action (zero: the optimiser)",
    },
];

/// An interface name that is not in [`INTERFACES`].
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct UnknownInterface(pub String);

impl fmt::Display for UnknownInterface {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let names: Vec<&str> = INTERFACES.iter().map(|e| e.name).collect();
        write!(
            f,
            "no action interface {:?}: the interfaces are {}",
            self.0,
            names.join(", ")
        )
    }
}

impl std::error::Error for UnknownInterface {}

impl ActionInterface {
    /// The interface named `name`.
    pub fn parse(name: &str) -> Result<ActionInterface, UnknownInterface> {
        INTERFACES
            .iter()
            .find(|e| e.name == name)
            .map(|e| e.interface)
            .ok_or_else(|| UnknownInterface(name.to_owned()))
    }

    /// Its name in [`INTERFACES`].
    pub fn name(self) -> &'static str {
        INTERFACES
            .iter()
            .find(|e| e.interface == self)
            .map_or("paper", |e| e.name)
    }

    /// Whether each agent's action has one value per user.
    fn per_user(self) -> bool {
        matches!(
            self,
            ActionInterface::Ranked | ActionInterface::OptimiserPriority
        )
    }

    /// Each agent's action length in `env` (the UAVs', then the HAP's).
    pub fn action_sizes(self, env: &Env) -> Vec<usize> {
        env.agents().iter().map(|a| self.size_of(env, a)).collect()
    }

    /// `agent`'s action length in `env`.
    fn size_of(self, env: &Env, agent: &AgentSpec) -> usize {
        if self.per_user() {
            env.config().users.count
        } else {
            agent.action_size
        }
    }

    /// The action segments of a UAV (`hap = false`) or of the HAP under this interface, or
    /// `None` where they are the paper's (`ntnsim_env::spaces`).
    pub fn action_segments(self, cfg: &WorldConfig, hap: bool) -> Option<Vec<Segment>> {
        let meaning = match (self, hap) {
            (ActionInterface::Ranked, false) => {
                "per user: its score at this UAV's radio and CPU, the highest served first (ties in greedy's order)"
            }
            (ActionInterface::Ranked, true) => {
                "per user: its score at the HAP's CPU, the highest served first (ties in greedy's order)"
            }
            (ActionInterface::OptimiserPriority, false) => {
                "per user: its bits' worth at this UAV shifted by 2 slots of age per unit (only the serving UAV's value is read)"
            }
            (ActionInterface::OptimiserPriority, true) => {
                "per user: its bits' worth at the HAP shifted by 2 slots of age per unit"
            }
            _ => return None,
        };
        Some(vec![Segment {
            name: if self == ActionInterface::Ranked {
                "score"
            } else {
                "worth_offset"
            },
            start: 0,
            len: cfg.users.count,
            low: -1.0,
            high: 1.0,
            meaning,
        }])
    }
}

/// Turns one interface's actions into the paper's, with the plan it needs (its buffers and,
/// for the optimiser's interfaces, the optimiser's state, reset each episode).
#[derive(Debug, Clone)]
pub struct ActionDecoder {
    interface: ActionInterface,
    base: Base,
    /// The inputs clamped into `[-1, 1]` and, per user, spread over the share positions.
    expanded: Vec<Vec<f32>>,
}

#[derive(Debug, Clone)]
enum Base {
    Copy,
    Ranked(Box<Planner>),
    Optimiser(Box<Optimiser>),
    Composer(Box<PriorityComposer>),
}

impl ActionDecoder {
    /// A decoder for `interface`.
    pub fn new(interface: ActionInterface) -> ActionDecoder {
        let base = match interface {
            ActionInterface::Paper => Base::Copy,
            ActionInterface::Ranked => Base::Ranked(Box::default()),
            ActionInterface::OptimiserPriority => Base::Optimiser(Box::default()),
            ActionInterface::Optimiser => Base::Composer(Box::new(PriorityComposer::new(
                Demonstrator::Optimiser,
                1.0,
                INTERFACE_PRIORITY_SLOTS,
            ))),
        };
        ActionDecoder {
            interface,
            base,
            expanded: Vec::new(),
        }
    }

    /// Its interface.
    pub fn interface(&self) -> ActionInterface {
        self.interface
    }

    /// Called at the start of each episode with its seed.
    pub fn reset(&mut self, seed: u64) {
        match &mut self.base {
            Base::Copy | Base::Ranked(_) => {}
            Base::Optimiser(o) => o.reset(seed),
            Base::Composer(c) => c.reset(seed),
        }
    }

    /// The optimiser's solve counts this episode, for the interfaces over it.
    pub fn solve_counts(&self) -> Option<SolveCounts> {
        match &self.base {
            Base::Copy | Base::Ranked(_) => None,
            Base::Optimiser(o) => o.solve_counts(),
            Base::Composer(c) => c.solve_counts(),
        }
    }

    /// Writes into `out` (the paper's action buffers of `env`'s agents) the actions `inputs`
    /// stand for in the world as it is now; returns how many input values lay outside
    /// `[-1, 1]` and were clamped there (always 0 for `paper`, whose range the env projects
    /// and counts). Refuses, writing nothing, inputs that are not one vector per agent of
    /// [`ActionInterface::action_sizes`], every value finite (the env's own checks).
    pub fn decode(
        &mut self,
        env: &Env,
        inputs: &[Vec<f32>],
        out: &mut [Vec<f32>],
    ) -> Result<u64, ActionError> {
        let interface = self.interface;
        let expected = env
            .agents()
            .iter()
            .map(|a| (a.name.as_str(), interface.size_of(env, a)));
        check_actions(expected, inputs)?;
        let clamped = self.expand(env, inputs);
        let expanded = &self.expanded;
        match &mut self.base {
            Base::Copy => {
                for (o, i) in out.iter_mut().zip(inputs) {
                    o.copy_from_slice(i);
                }
            }
            Base::Ranked(planner) => planner.plan(env, Ranking::Scores(expanded), out),
            Base::Optimiser(o) => {
                let offsets = PriorityOffsets {
                    offsets: expanded,
                    slots: INTERFACE_PRIORITY_SLOTS,
                };
                o.act_with_offsets(env, offsets, out);
            }
            Base::Composer(c) => c.compose(env, expanded, out),
        }
        Ok(clamped)
    }

    /// Clamps `inputs` into `[-1, 1]` and lays them out as the paper's action vectors (a
    /// per-user value at every share position of its user, zero elsewhere); returns how many
    /// were clamped. Nothing for `paper`, whose actions are copied as they are.
    fn expand(&mut self, env: &Env, inputs: &[Vec<f32>]) -> u64 {
        if self.interface == ActionInterface::Paper {
            return 0;
        }
        let agents = env.agents();
        self.expanded.resize_with(agents.len(), Vec::new);
        let (layout, uavs) = (env.layout(), env.config().uavs.count);
        let tasks_per_user = env.config().tasks.tasks_per_user as usize;
        let mut clamped = 0;
        for (a, (row, input)) in self.expanded.iter_mut().zip(inputs).enumerate() {
            row.clear();
            row.resize(agents[a].action_size, 0.0);
            for (k, &v) in input.iter().enumerate() {
                let c = v.clamp(-1.0, 1.0);
                clamped += u64::from(c != v);
                if !self.interface.per_user() {
                    row[k] = c;
                    continue;
                }
                for s in 0..tasks_per_user {
                    let at = if a < uavs {
                        layout.uav_share(k, s)
                    } else {
                        layout.hap_share(k, s)
                    };
                    row[at] = c;
                }
            }
        }
        clamped
    }
}
