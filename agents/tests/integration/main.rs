//! ntnsim-agents's integration tests, one binary with a module per concern (linked once, not
//! once per file). The allocation counter stays a binary of its own: it replaces the global allocator.

mod chain;
mod channels;
mod checkpoint;
mod checkpoint_fuzz;
mod classical;
mod common;
mod full_action;
mod generalist;
mod interfaces;
mod learner_math;
mod learning;
mod lockstep;
mod optimiser;
mod priority;
mod registry;
mod shared_nets;
mod spaces;
mod sparse;
mod world;
