//! Planning a sweep for a cluster (`ntnsim sweep --plan`): how many runs it has, what a few of
//! them cost when timed here, the CPU time the whole would take, and how many array tasks (or
//! indexed-job completions) give tasks of a chosen length. The timings are wall-clock and
//! only ever printed: nothing of them reaches a result.

use std::time::Instant;

use serde::Serialize;

use super::{SweepError, expand, point_scenario};
use crate::run::run;
use crate::scenario::Scenario;

/// Task lengths the suggestions aim at, seconds: a short queue's 10 minutes and an hour.
pub const TASK_TARGETS_S: [f64; 2] = [600.0, 3600.0];

/// One suggested array size.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ArraySize {
    /// The length a task should have, s.
    pub target_task_s: f64,
    /// Array tasks (`--array=0-(tasks-1)`, `--shard i/tasks`), at most one per run.
    pub tasks: usize,
    /// The expected length of the longest task, s: its share of runs times the slowest timed run.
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
    /// Their wall-clock seconds on this machine, one thread each.
    pub timed_s: Vec<f64>,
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

/// How many tasks of `runs` runs (of `mean_s` each, the slowest `slowest_s`) last about
/// `target_s`, and how long the longest would be.
pub fn suggest(runs: usize, mean_s: f64, slowest_s: f64, target_s: f64) -> ArraySize {
    let cpu_s = mean_s * runs as f64;
    let tasks = ((cpu_s / target_s).ceil() as usize).clamp(1, runs.max(1));
    let per_task = runs.div_ceil(tasks);
    ArraySize {
        target_task_s: target_s,
        tasks,
        longest_task_s: per_task as f64 * slowest_s,
    }
}

/// Times `samples` runs of `base`'s sweep (one at a time, in this thread) and plans the rest.
pub fn plan(base: &Scenario, samples: usize) -> Result<Plan, SweepError> {
    let points = expand(base);
    let timed_indices = sample_indices(points.len(), samples);
    let mut timed_s = Vec::with_capacity(timed_indices.len());
    for &i in &timed_indices {
        let point = &points[i];
        let scenario = point_scenario(base, point)?;
        let start = Instant::now();
        run(&scenario, point.seed).map_err(|e| SweepError::Run {
            index: i,
            message: e.to_string(),
        })?;
        timed_s.push(start.elapsed().as_secs_f64());
    }
    let mean_run_s = timed_s.iter().sum::<f64>() / timed_s.len() as f64;
    let slowest_s = timed_s.iter().copied().fold(0.0, f64::max);
    let runs = points.len();
    Ok(Plan {
        scenario: base.name.clone(),
        runs,
        timed_indices,
        estimated_cpu_s: mean_run_s * runs as f64,
        suggestions: TASK_TARGETS_S
            .iter()
            .map(|&t| suggest(runs, mean_run_s, slowest_s, t))
            .collect(),
        mean_run_s,
        timed_s,
    })
}
