//! Learned agents on candle (CPU):
//! - [`config`]: the algorithm, hyperparameters and guidance (a scenario's `learn`);
//! - [`nets`]: seeded MLPs; [`adam`]: an in-place Adam;
//! - [`replay`]: the replay buffer; [`guide`]: the residual composition of guided actors;
//!   [`priority`]: the played actions of priority-residual actors;
//! - [`maddpg`]: the MADDPG trainer, which [`vfrl`] extends to P2P-VFRL;
//! - [`training`]: one training episode; [`checkpoint`]: saving and loading;
//!   [`policy`]: a trained policy at run time.

pub mod adam;
pub mod checkpoint;
pub mod config;
pub mod guide;
pub mod maddpg;
pub mod nets;
pub mod policy;
pub mod priority;
pub mod replay;
pub mod training;
pub mod vfrl;
