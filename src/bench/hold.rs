//! `ntnsim bench hold`: the hold model's throughput on the kernel's event set.

use std::cmp::Reverse;
use std::collections::BinaryHeap;
use std::time::Instant;

use ntnsim_engine::RandomStreams;
use ntnsim_engine::hold::hold_simulation;
use rand_distr::{Distribution, Exp1};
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
    /// The reference measured in the same invocation, each of its runs right after the
    /// kernel's: the same hold model on `std::collections::BinaryHeap` (the textbook binary
    /// heap, what `heapq` is in Python), median events/s.
    pub binary_heap_events_per_sec: f64,
    /// The kernel's speed over the reference's (median of the per-run ratios).
    pub speedup_over_binary_heap: f64,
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
    let mut reference_seconds = Vec::with_capacity(runs);
    for run in 0..runs {
        let run_seed = seed.wrapping_add(run as u64);
        let mut sim = hold_simulation(pending, run_seed)?;
        let start = Instant::now();
        sim.run_for(events)?;
        run_seconds.push(start.elapsed().as_secs_f64());
        debug_assert_eq!(sim.pending(), pending as usize);
        drop(sim);
        reference_seconds.push(binary_heap_hold(pending, events, run_seed));
    }
    let seconds = median(&run_seconds).unwrap_or(f64::NAN);
    let ratios: Vec<f64> = run_seconds
        .iter()
        .zip(&reference_seconds)
        .map(|(k, r)| r / k)
        .collect();
    Ok(HoldReport {
        pending,
        events,
        runs,
        seconds,
        events_per_sec: events as f64 / seconds,
        run_seconds,
        binary_heap_events_per_sec: events as f64 / median(&reference_seconds).unwrap_or(f64::NAN),
        speedup_over_binary_heap: median(&ratios).unwrap_or(f64::NAN),
        machine: MachineInfo::current(),
    })
}

/// Seconds of `events` hold steps with `pending` events on a `BinaryHeap` of `(time, seq)`,
/// with the kernel's delays (`Exp(1)` s in whole nanoseconds, from the same stream); filling
/// it is not timed.
fn binary_heap_hold(pending: u32, events: u64, seed: u64) -> f64 {
    let mut rng = RandomStreams::new(seed).stream("hold");
    let mut delay = move || {
        let secs: f64 = Exp1.sample(&mut rng);
        (secs * 1e9) as u64
    };
    let mut heap: BinaryHeap<Reverse<(u64, u64)>> = (0..u64::from(pending))
        .map(|seq| Reverse((delay(), seq)))
        .collect();
    let start = Instant::now();
    for seq in u64::from(pending)..u64::from(pending) + events {
        let Some(Reverse((now, _))) = heap.pop() else {
            break;
        };
        heap.push(Reverse((now.saturating_add(delay()), seq)));
    }
    let seconds = start.elapsed().as_secs_f64();
    std::hint::black_box(heap.len());
    seconds
}
