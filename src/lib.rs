//! # ntnsim
//!
//! The user-facing crate: scenario files ([`scenario`]), runs ([`run`]), sweeps ([`sweep`]),
//! result folders ([`output`]), plots ([`plot`]), benchmarks ([`bench`]), and the `ntnsim`
//! command line on top of them. The kernel, the physics and the policies are re-exported as
//! [`engine`], [`models`] and [`agents`].

pub mod bench;
pub mod compare;
pub mod curves;
pub mod exit;
pub mod load;
pub mod memory;
pub mod merge;
pub mod output;
pub mod paired;
pub mod plot;
pub mod policies;
pub mod render;
pub mod report;
pub mod reproduce;
pub mod run;
pub mod scenario;
pub mod shard;
pub mod stats;
pub mod sweep;
mod sweep_plot;
pub mod threads;
pub mod train;

pub use ntnsim_agents as agents;
pub use ntnsim_engine as engine;
pub use ntnsim_models as models;
