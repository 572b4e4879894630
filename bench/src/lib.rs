//! # ntnsim-bench: the benchmarks of `ntnsim bench`
//!
//! | module | what it times |
//! |---|---|
//! | [`hold`] | the hold model on the kernel's event set, beside `std`'s binary heap |
//! | [`noma`] | the uplink NOMA rate computation, beside a vectorised numpy one |
//! | [`slots`] | environment slots per second, policy included, and the peak memory |
//! | [`train`] | one full MADDPG update |
//! | [`torch`] | the same update in PyTorch, the reference of `bench train --reference torch` |
//! | [`python`] | how every reference script runs |
//! | [`scale`] | the scaling study of `docs/performance.md` (its points measured by the caller) |
//!
//! Wall-clock time is measured here and only here: it is reported, never fed back into a
//! result. Seeds come from [`ntnsim_engine::SeedPlan::benchmark`]: two builds time the same
//! worlds. `benches/` holds the same kernels under divan (`cargo bench -p ntnsim-bench`).

#![warn(missing_docs)]

pub mod hold;
pub mod noma;
pub mod python;
pub mod scale;
pub mod slots;
pub mod torch;
pub mod train;

use ntnsim_experiment::blame::Blame;
use serde::{Deserialize, Serialize};

/// The median of `values` (the mean of the middle two for an even count); `None` if empty.
pub fn median(values: &[f64]) -> Option<f64> {
    if values.is_empty() {
        return None;
    }
    let mut sorted = values.to_vec();
    sorted.sort_by(f64::total_cmp);
    let mid = sorted.len() / 2;
    Some(if sorted.len().is_multiple_of(2) {
        (sorted[mid - 1] + sorted[mid]) / 2.0
    } else {
        sorted[mid]
    })
}

/// The process's peak resident set so far (Linux `/proc/self/status` `VmHWM`), bytes; `None`
/// where that file is not there.
pub fn peak_rss_bytes() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kib: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib * 1024)
}

/// Where a benchmark ran, written beside its figures.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct MachineInfo {
    /// Logical CPUs available to the process.
    pub cpus: usize,
    /// Target architecture.
    pub arch: String,
    /// Operating system.
    pub os: String,
}

impl MachineInfo {
    /// Reads the current machine.
    pub fn current() -> Self {
        MachineInfo {
            cpus: std::thread::available_parallelism().map_or(1, |n| n.get()),
            arch: std::env::consts::ARCH.to_owned(),
            os: std::env::consts::OS.to_owned(),
        }
    }
}

impl Blame for hold::HoldError {
    fn is_bad_input(&self) -> bool {
        matches!(self, hold::HoldError::Argument(_))
    }
}

impl Blame for noma::NomaBenchError {
    fn is_bad_input(&self) -> bool {
        matches!(self, noma::NomaBenchError::Argument(_))
    }
}

impl Blame for slots::SlotsBenchError {
    fn is_bad_input(&self) -> bool {
        match self {
            slots::SlotsBenchError::Argument(_) => true,
            slots::SlotsBenchError::Policy(e) => e.is_bad_input(),
            slots::SlotsBenchError::Env(e) => e.is_bad_input(),
            slots::SlotsBenchError::Checkpoint(e) => e.is_bad_input(),
        }
    }
}

impl Blame for train::TrainBenchError {
    fn is_bad_input(&self) -> bool {
        match self {
            train::TrainBenchError::Argument(_) => true,
            train::TrainBenchError::Env(e) => e.is_bad_input(),
            train::TrainBenchError::Tensor(_) => false,
        }
    }
}

impl Blame for scale::ScaleError {
    fn is_bad_input(&self) -> bool {
        match self {
            scale::ScaleError::Argument(_) => true,
            scale::ScaleError::Output(e) => e.is_bad_input(),
            scale::ScaleError::Hold(e) => e.is_bad_input(),
            scale::ScaleError::Point { .. } => false,
        }
    }
}
