//! The learned index: one set of weights that ranks every decision of the shared plan
//! (radio, UAV CPU, HAP CPU) in every world: the generalist.
//!
//! - [`features`]: each task's inputs, scale-free (ages, work and radio in slots; the world's
//!   resources as ratios);
//! - [`net`]: the small MLP that scores them, in plain `f64`;
//! - [`policy`]: the network as a [`crate::Policy`] over [`crate::planner`];
//! - [`es`]: evolution strategies over a distribution of worlds;
//! - [`file`](mod@file): `index.json`, the trained network on disk.

pub mod es;
pub mod features;
pub mod file;
pub mod net;
pub mod policy;

pub use policy::LearnedIndexPolicy;
