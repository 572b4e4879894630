//! # ntnsim-env: the NTN world as a multi-agent environment
//!
//! The layer above the physics, as PettingZoo sits on a simulator: it reads the world's
//! state (`ntnsim-models`) and writes the agents' decisions into its slot plan, and the world
//! knows nothing of it. Agents are named `uav_0`, `uav_1`, …, `hap`; every vector's size is
//! known from the configuration before the first step.
//!
//! | what | module |
//! |---|---|
//! | the PettingZoo-shaped [`Env`]: reset, step, observations, traces | `environment` |
//! | the sizes and layouts of the vectors ([`AgentSizes`], [`ObservationLayout`], [`ActionLayout`]) | `layout` |
//! | the observations (the paper's `(uavstate)`, `(hapstate)`) | `observe` |
//! | what every index means, and its bounds | [`spaces`] |
//! | a slot's decisions by id ([`Decision`]) and both decoders onto the world's plan (MODEL.md "Actions") | `decision` |
//! | a bad action or decision, named precisely ([`ActionError`]) | `action_error` |

#![warn(missing_docs)]

mod action_error;
mod decision;
mod environment;
mod layout;
mod observe;
pub mod spaces;

pub use action_error::{ActionError, check_actions};
pub use decision::{Decision, LinkChoice, UNSET};
pub use environment::{AgentSpec, Env, EnvError, StepInfo, StepResult};
pub use layout::{
    ActionLayout, AgentSizes, HapTaskField, MAX_AGENT_VECTOR, NetworkSize, ObservationLayout,
    UavTaskField, check_config,
};
