//! Learned agents on candle (CPU):
//! - [`config`]: the algorithm, hyperparameters and guidance (a scenario's `learn`);
//! - [`nets`]: seeded MLPs; [`shared`]: per-entity networks that run at any size, fed by
//!   `gather`, their heads' sums by `repeat_add`; [`architecture`]: either, as one [`architecture::Net`]; [`adam`]: an
//!   in-place Adam; `dense`: an MLP's forward and backward passes by hand, over
//!   `product`'s matrix products into kept buffers;
//! - [`replay`]: the replay buffer; [`guide`]: the residual composition of guided actors;
//!   [`priority`]: the played actions of priority-residual actors;
//! - [`maddpg`]: the MADDPG trainer (on `dense_update` for MLPs), which [`vfrl`] extends to P2P-VFRL; [`search`]:
//!   evolution strategies over the actors, on [`evolution`]'s core; [`compose`]: the priority and ranked compositions
//!   of actors' outputs into actions; [`chain`]: a delayed-reward chain with a known optimum,
//!   for testing credit assignment;
//! - [`training`]: one training episode; [`checkpoint`]: saving and loading;
//!   [`policy`]: a trained policy at run time.

pub mod adam;
pub mod architecture;
pub mod chain;
pub mod checkpoint;
pub mod compose;
pub mod config;
mod dense;
mod dense_update;
pub mod evolution;
mod gather;
pub mod guide;
pub mod maddpg;
pub mod nets;
pub mod policy;
pub mod priority;
mod product;
mod repeat_add;
pub mod replay;
pub mod search;
pub mod shared;
pub mod training;
pub mod vfrl;
mod worlds;

#[cfg(test)]
mod tests;
