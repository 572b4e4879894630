//! Learned agents on candle (CPU): [`nets`] (seeded MLPs), [`adam`] (an in-place Adam),
//! [`maddpg`] (MADDPG and P2P-VFRL), [`priority`] (the played actions of priority-residual actors).

pub mod adam;
pub mod checkpoint;
pub mod maddpg;
pub mod nets;
pub mod priority;
