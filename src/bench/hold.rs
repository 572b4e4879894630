//! `ntnsim bench hold`: the hold model's throughput on the kernel's event set.

use std::time::Instant;

use ntnsim_engine::hold::hold_simulation;
use serde::Serialize;

use super::{MachineInfo, median};

/// What one `bench hold` invocation measured.
#[derive(Debug, Clone, Serialize)]
pub struct HoldReport {
    /// Events pending throughout.
    pub pending: u32,
    /// Events delivered in each timed run.
    pub events: u64,
    /// Timed runs.
    pub runs: usize,
    /// Median seconds of one run.
    pub seconds: f64,
    /// `events / seconds` of the median run.
    pub events_per_sec: f64,
    /// Every run's seconds, in order.
    pub run_seconds: Vec<f64>,
    /// The machine.
    pub machine: MachineInfo,
}

/// Errors of the hold benchmark.
#[derive(Debug, thiserror::Error)]
pub enum HoldError {
    /// The arguments are out of range.
    #[error("{0}")]
    Argument(String),
    /// The kernel refused an event (cannot happen below 2^48 events).
    #[error(transparent)]
    Schedule(#[from] ntnsim_engine::ScheduleError),
}

/// Runs the hold model `runs` times with `pending` events and `events` deliveries each.
/// Filling the set is not timed; one untimed warm-up run of `min(events, 10⁶)` precedes.
pub fn run(pending: u32, events: u64, runs: usize, seed: u64) -> Result<HoldReport, HoldError> {
    if pending == 0 {
        return Err(HoldError::Argument(
            "--pending must be at least 1, got 0".into(),
        ));
    }
    if events == 0 || runs == 0 {
        return Err(HoldError::Argument(
            "--events and --runs must be at least 1".into(),
        ));
    }
    let mut warm = hold_simulation(pending, seed)?;
    warm.run_for(events.min(1_000_000))?;
    let mut run_seconds = Vec::with_capacity(runs);
    for run in 0..runs {
        let mut sim = hold_simulation(pending, seed.wrapping_add(run as u64))?;
        let start = Instant::now();
        sim.run_for(events)?;
        run_seconds.push(start.elapsed().as_secs_f64());
        debug_assert_eq!(sim.pending(), pending as usize);
    }
    let seconds = median(&run_seconds).unwrap_or(f64::NAN);
    Ok(HoldReport {
        pending,
        events,
        runs,
        seconds,
        events_per_sec: events as f64 / seconds,
        run_seconds,
        machine: MachineInfo::current(),
    })
}
