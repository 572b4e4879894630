//! Planning a sweep for a cluster (`ntnsim sweep --plan`): how many runs it has, what a few of
//! them cost when timed here, the CPU time the whole would take, and how many array tasks (or
//! indexed-job completions) give tasks of a chosen length. The timings are wall-clock and
//! only ever printed: nothing of them reaches a result.

use std::time::Instant;

use serde::Serialize;

use super::{SweepError, expand, point_scenario};
use crate::run::run;
use crate::scenario::Scenario;

/// The slots a timed run plays at most; a longer horizon's time is extrapolated from them,
/// so a plan of long runs prints in seconds, not after five whole runs.
pub const TIMED_SLOTS: u64 = 100;

/// Task lengths the suggestions aim at, seconds: a short queue's 10 minutes and an hour.
pub const TASK_TARGETS_S: [f64; 2] = [600.0, 3600.0];

/// One suggested array size.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ArraySize {
    /// The length a task should have, s.
    pub target_task_s: f64,
    /// Array tasks (`--array=0-(tasks-1)`, `--shard i/tasks`), at most one per run.
    pub tasks: usize,
    /// The expected length of the longest task, s: its share of runs at the mean timed run
    /// (the estimate the CPU time is, for one task's share).
    pub longest_task_s: f64,
}

/// What `--plan` prints.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Plan {
    /// The sweep's name.
    pub scenario: String,
    /// Runs in the whole sweep.
    pub runs: usize,
    /// The indices timed, spread over the sweep (so its first and last points are among them).
    pub timed_indices: Vec<usize>,
    /// Their wall-clock seconds on this machine, one thread each, for their whole horizon:
    /// timed over at most [`TIMED_SLOTS`] slots and extrapolated in proportion.
    pub timed_s: Vec<f64>,
    /// The slots each timed run played (at most [`TIMED_SLOTS`]).
    pub timed_slots: Vec<u64>,
    /// Their mean, s.
    pub mean_run_s: f64,
    /// The whole sweep's CPU time at that mean, s.
    pub estimated_cpu_s: f64,
    /// Array sizes for tasks of [`TASK_TARGETS_S`].
    pub suggestions: Vec<ArraySize>,
}

/// `samples` indices spread evenly over `0..runs`, first and last included.
pub fn sample_indices(runs: usize, samples: usize) -> Vec<usize> {
    let k = samples.clamp(1, runs.max(1));
    if k == 1 || runs <= 1 {
        return vec![0];
    }
    let mut out: Vec<usize> = (0..k).map(|j| j * (runs - 1) / (k - 1)).collect();
    out.dedup();
    out
}

/// How many tasks of `runs` runs (of `mean_s` each) last about `target_s`, and how long the
/// longest would be.
pub fn suggest(runs: usize, mean_s: f64, target_s: f64) -> ArraySize {
    let cpu_s = mean_s * runs as f64;
    let tasks = ((cpu_s / target_s).ceil() as usize).clamp(1, runs.max(1));
    let per_task = runs.div_ceil(tasks);
    ArraySize {
        target_task_s: target_s,
        tasks,
        longest_task_s: per_task as f64 * mean_s,
    }
}

/// Times `samples` runs of `base`'s sweep (one at a time, in this thread) and plans the rest.
pub fn plan(base: &Scenario, samples: usize) -> Result<Plan, SweepError> {
    let points = expand(base);
    let timed_indices = sample_indices(points.len(), samples);
    let (mut timed_s, mut timed_slots) = (Vec::new(), Vec::new());
    for &i in &timed_indices {
        let point = &points[i];
        let mut scenario = point_scenario(base, point)?;
        let horizon = scenario.world.horizon_slots;
        let played = horizon.min(TIMED_SLOTS);
        scenario.world.horizon_slots = played;
        let start = Instant::now();
        run(&scenario, point.seed).map_err(|e| SweepError::Run {
            index: i,
            message: e.to_string(),
        })?;
        timed_s.push(start.elapsed().as_secs_f64() * horizon as f64 / played as f64);
        timed_slots.push(played);
    }
    let mean_run_s = timed_s.iter().sum::<f64>() / timed_s.len() as f64;
    let runs = points.len();
    Ok(Plan {
        scenario: base.name.clone(),
        runs,
        timed_indices,
        estimated_cpu_s: mean_run_s * runs as f64,
        suggestions: TASK_TARGETS_S
            .iter()
            .map(|&t| suggest(runs, mean_run_s, t))
            .collect(),
        mean_run_s,
        timed_s,
        timed_slots,
    })
}
