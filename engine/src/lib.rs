//! # ntnsim-engine: the deterministic discrete-event kernel
//!
//! Domain-free: nothing here knows about radios. The kernel provides
//! - [`SimTime`] / [`SimDuration`]: integer nanoseconds with checked arithmetic;
//! - [`EventQueue`]: pending events ordered by `(time, rank, seq)`, O(1) cancellation;
//! - [`Simulation`] driving a [`Model`] through a [`Scheduler`] that refuses the past;
//! - [`RandomStreams`]: one master seed, independent named ChaCha8 streams;
//! - [`SeedPlan`]: which seed each purpose plays (runs, sweeps, training, evaluation, …);
//! - [`Observer`]s: [`Fingerprint`], [`Recorder`], [`EventCounters`].
//!
//! Determinism is the contract: the same model, seed and initial events give the same
//! delivered sequence, bit for bit, on every run and platform.

#![warn(missing_docs)]

pub mod event;
pub mod observer;
pub mod queue;
pub mod seeds;
pub mod simulation;
pub mod streams;
pub mod time;

pub use event::{Event, FieldValue, FieldVisitor};
pub use observer::{EventCounters, Fingerprint, Observer, Record, Recorder};
pub use queue::{EventHandle, EventQueue, Popped, QueueError, Rank};
pub use seeds::SeedPlan;
pub use simulation::{KernelStats, Model, ScheduleError, Scheduler, Simulation, StopReason};
pub use streams::{
    FNV_OFFSET, RandomStreams, StreamRng, derive_seed, fnv1a, stream_number, substream_number,
};
pub use time::{NANOS_PER_SEC, Rounding, SimDuration, SimTime, TimeError};
