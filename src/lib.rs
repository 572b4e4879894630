//! # ntnsim
//!
//! The user-facing crate: benchmarks and the command line, on top of the kernel
//! ([`ntnsim_engine`]).

pub mod bench;

pub use ntnsim_agents as agents;
pub use ntnsim_engine as engine;
pub use ntnsim_models as models;
