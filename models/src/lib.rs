//! # ntnsim-models: the physics of MODEL.md
//!
//! One module per part of the model, each citing the paper's equation it implements:
//! [`units`] (dB, noise, constants), [`ids`], [`geometry`], [`mobility`] (users),
//! [`kinematics`] (UAVs; C1, C2), [`channel`] (`(channel gain)`: the paper's and the
//! standard's, TR 36.777 and TR 38.811), [`atmosphere`] (gases, scintillation, rain), [`csi`] (C7 and robust
//! rates), [`noma`] (`(userdatarate)`), [`backhaul`] (`(rateU2U)`, C4), [`compute`] (C5, C6),
//! [`tasks`], [`aoi`] (`(aooi)`), [`counters`] of constraint projections, [`validate`] (the
//! one [`validate::Issue`] type every configuration check reports), [`bound`] (the lower bound
//! on mean slot AoI, `docs/bound.md`), and [`world`]: the NTN world as a kernel model and the
//! multi-agent environment around it.
//!
//! Models know nothing of neural networks or files; randomness comes in as the kernel's
//! [`ntnsim_engine::StreamRng`] streams.

#![warn(missing_docs)]

pub mod aoi;
pub mod atmosphere;
pub mod backhaul;
pub mod bound;
pub mod channel;
pub mod compute;
pub mod counters;
pub mod csi;
pub mod geometry;
pub mod ids;
pub mod kinematics;
pub mod mobility;
pub mod noma;
pub mod subchannel;
pub mod tasks;
pub mod units;
pub mod validate;
pub mod world;

/// The linear algebra crate positions are expressed in.
pub use nalgebra;
