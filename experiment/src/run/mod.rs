//! Running one scenario: the episode, its summary ([`Summary`], `summary.json`) and its
//! per-slot rows ([`rows`], `slots.csv`), streamed to whoever writes them; [`folder`] writes a
//! run's result folder.

pub mod folder;
mod plots;
pub mod rows;

use ntnsim_agents::Policy;
use ntnsim_agents::episode::{EpisodeSummary, try_run_episode};
use ntnsim_agents::learned::checkpoint::CheckpointError;
use ntnsim_agents::lockstep::{Lockstep, LockstepError};
use ntnsim_agents::optimiser::SolveCounts;
use ntnsim_env::{Env, EnvError};
use ntnsim_models::counters::ConstraintCounters;
use serde::{Deserialize, Serialize};

pub use plots::{PlotSampler, TrackPoint, plot_run, trajectories_chart};
pub use rows::{Entity, RunSink, SlotRow};

use crate::output::OutputError;
use crate::scenario::Scenario;

/// Why a run could not happen.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// The environment refused (an invalid world is bad input).
    #[error(transparent)]
    Env(#[from] EnvError),
    /// The policy's checkpoint is unusable (bad input).
    #[error(transparent)]
    Checkpoint(#[from] CheckpointError),
    /// Streaming the per-slot rows failed.
    #[error(transparent)]
    Output(#[from] OutputError),
    /// A range of seed indices that runs past the last one (bad input).
    #[error(
        "first seed {first_seed} and {seeds} seeds pass the last seed index, 2^64 − 1: the first seed can be at most {}",
        u64::MAX - seeds.saturating_sub(1)
    )]
    SeedRange {
        /// The first index asked for.
        first_seed: u64,
        /// How many seeds.
        seeds: u64,
    },
}

impl From<LockstepError> for RunError {
    fn from(e: LockstepError) -> RunError {
        match e {
            LockstepError::Env(e) => RunError::Env(e),
            LockstepError::Policy(e) => RunError::Checkpoint(e),
        }
    }
}

/// What a run reports (`summary.json`, and each run record of a sweep). No wall-clock time:
/// equal inputs, equal bytes. Read back typed, every field required, so a renamed field is an
/// error, never an empty column.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Summary {
    /// The version of ntnsim that produced it.
    pub ntnsim_version: String,
    /// The scenario's name.
    pub scenario: String,
    /// The digest of the resolved scenario.
    pub scenario_digest: String,
    /// The run's seed.
    pub seed: u64,
    /// The policy.
    pub policy: String,
    /// Slots played.
    pub slots: u64,
    /// Simulated time, s.
    pub simulated_s: f64,
    /// The paper's objective: the mean over slots of the mean slot AoI, in slots.
    pub mean_slot_aoi: f64,
    /// The time-average continuous AoI, averaged over users, s.
    pub mean_continuous_aoi_s: f64,
    /// The mean peak AoI over every refresh of every user, s.
    pub mean_peak_aoi_s: Option<f64>,
    /// Tasks generated.
    pub tasks_generated: u64,
    /// Tasks completed.
    pub tasks_completed: u64,
    /// Every user completed every task before the horizon.
    pub terminated: bool,
    /// Link-slots in outage.
    pub outages: u64,
    /// Fixed-mode transmission failures.
    pub fixed_failures: u64,
    /// The users' mean transmit power over `p_max`, over the user-slots that transmit.
    pub mean_user_power_fraction: Option<f64>,
    /// The UAVs' mean backhaul power over its maximum, over the UAV-slots with bits to
    /// forward.
    pub mean_backhaul_power_fraction: Option<f64>,
    /// Constraint projections, per constraint.
    pub constraint_clips: ConstraintCounters,
    /// What the policy's solver did (the resource optimiser; absent for the others).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub solver: Option<SolveCounts>,
    /// The fingerprint of the delivered events.
    pub fingerprint: String,
}

/// A finished run.
#[derive(Debug, Clone)]
pub struct RunOutput {
    /// The summary.
    pub summary: Summary,
    /// Trace events handed to the sink (the first `record.trace_limit` delivered).
    pub trace_kept: usize,
    /// Events past `record.trace_limit`, not in the trace.
    pub trace_dropped: u64,
}

/// Runs `scenario`'s episode from `seed` with its policy, summary only.
pub fn run(scenario: &Scenario, seed: u64) -> Result<RunOutput, RunError> {
    run_streaming(scenario, seed, None)
}

/// Runs `scenario`'s episode from `seed`, handing each slot's rows (and, if the scenario
/// records a trace, its events) to `sink` as the run goes, so memory does not grow with the
/// horizon.
pub fn run_streaming(
    scenario: &Scenario,
    seed: u64,
    mut sink: Option<&mut dyn RunSink>,
) -> Result<RunOutput, RunError> {
    let mut env = Env::new(scenario.world.clone())?;
    if scenario.record.trace && sink.is_some() {
        env.set_trace(Some(scenario.record.trace_limit));
    }
    let mut policy = scenario.policy.build(&env)?;
    let mut slot_rows = Vec::new();
    let episode = try_run_episode(&mut env, policy.as_mut(), seed, |env, step| {
        if let Some(sink) = sink.as_mut() {
            sink.events(&env.take_trace())?;
            slot_rows.clear();
            let reward = f64::from(step.reward);
            rows::record(
                env.world(),
                env.now(),
                step.info.slot,
                reward,
                &mut slot_rows,
            );
            sink.slot(&slot_rows)?;
        }
        Ok::<(), RunError>(())
    })?;
    if let Some(sink) = sink.as_mut() {
        sink.events(&env.take_trace())?;
    }
    let summary = summarize(scenario, seed, &env, policy.as_ref(), &episode);
    Ok(RunOutput {
        summary,
        trace_kept: env.trace_kept(),
        trace_dropped: env.trace_dropped(),
    })
}

/// Runs `scenario`'s episode from each of `seeds`, summaries only; a learned policy's worlds
/// play in lockstep, one forward pass a slot for all of them
/// ([`ntnsim_agents::lockstep::Lockstep`]; group the seeds by its `worlds_for`). Each output
/// is [`run`]'s from its seed, byte for byte; the first failure in seed order is the error.
pub fn run_seeds(scenario: &Scenario, seeds: &[u64]) -> Result<Vec<RunOutput>, RunError> {
    let mut lockstep =
        Lockstep::new(&scenario.policy, &scenario.world, seeds).map_err(|e| match e {
            LockstepError::Env(e) => RunError::Env(e),
            LockstepError::Policy(e) => RunError::Checkpoint(e),
        })?;
    let played = lockstep.play();
    (lockstep.lanes().iter().zip(played))
        .map(|(lane, episode)| {
            let summary = summarize(scenario, lane.seed(), lane.env(), lane.policy(), &episode?);
            Ok(RunOutput {
                summary,
                trace_kept: lane.env().trace_kept(),
                trace_dropped: lane.env().trace_dropped(),
            })
        })
        .collect()
}

/// The summary of the episode `env` has played with `policy`.
fn summarize(
    scenario: &Scenario,
    seed: u64,
    env: &Env,
    policy: &dyn Policy,
    episode: &EpisodeSummary,
) -> Summary {
    let world = env.world();
    let users = world.users();
    let mean_continuous_aoi_s =
        users.iter().map(|u| u.continuous_age.mean_s()).sum::<f64>() / users.len() as f64;
    let (peak_sum, peaks) = users.iter().fold((0.0, 0u64), |(s, n), u| {
        match u.continuous_age.mean_peak_s() {
            Some(p) => (
                s + p * u.continuous_age.peaks() as f64,
                n + u.continuous_age.peaks(),
            ),
            None => (s, n),
        }
    });
    let stats = world.stats();
    Summary {
        ntnsim_version: env!("CARGO_PKG_VERSION").to_owned(),
        scenario: scenario.name.clone(),
        scenario_digest: scenario.digest(),
        seed,
        policy: policy.name().to_owned(),
        slots: episode.slots,
        simulated_s: env.now().as_secs_f64(),
        mean_slot_aoi: episode.mean_slot_aoi,
        mean_continuous_aoi_s,
        mean_peak_aoi_s: (peaks > 0).then(|| peak_sum / peaks as f64),
        tasks_generated: stats.tasks_generated,
        tasks_completed: stats.tasks_completed,
        terminated: episode.terminated,
        outages: stats.outages,
        fixed_failures: stats.fixed_failures,
        mean_user_power_fraction: stats.mean_user_power_fraction(),
        mean_backhaul_power_fraction: stats.mean_backhaul_power_fraction(),
        constraint_clips: *world.counters(),
        solver: policy.solve_counts(),
        fingerprint: env.fingerprint().map(|f| f.hex()).unwrap_or_default(),
    }
}
