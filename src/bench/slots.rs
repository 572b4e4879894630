//! `ntnsim bench slots`: environment steps per second, policy included.

use std::time::Instant;

use ntnsim_agents::{Policy, action_buffers};
use ntnsim_models::world::{Decision, Env, EnvError, Timing, WorldConfig};
use serde::Serialize;

use super::{MachineInfo, median, peak_rss_bytes};
use crate::policies::PolicySpec;
use crate::run::build_policy;

/// What one `bench slots` invocation measured.
#[derive(Debug, Clone, Serialize)]
pub struct SlotsReport {
    /// Users.
    pub users: usize,
    /// UAVs.
    pub uavs: usize,
    /// Subchannels.
    pub subchannels: usize,
    /// The policy.
    pub policy: String,
    /// The timing.
    pub timing: String,
    /// `"sparse"` (the policy's decisions, no observations) or `"dense"` (action vectors and
    /// observations, as a learner or Python sees the environment).
    pub path: &'static str,
    /// Slots per timed run.
    pub slots: u64,
    /// Timed runs.
    pub runs: usize,
    /// Median seconds of one run.
    pub seconds: f64,
    /// Slots per second of the median run.
    pub slots_per_sec: f64,
    /// The process's peak resident memory after the runs (Linux `VmHWM`), bytes.
    pub peak_rss_bytes: Option<u64>,
    /// The machine.
    pub machine: MachineInfo,
}

/// Errors of the slots benchmark.
#[derive(Debug, thiserror::Error)]
pub enum SlotsBenchError {
    /// The arguments are out of range.
    #[error("{0}")]
    Argument(String),
    /// The environment refused.
    #[error(transparent)]
    Env(#[from] EnvError),
    /// The policy could not be loaded.
    #[error(transparent)]
    Policy(#[from] ntnsim_agents::learned::checkpoint::CheckpointError),
}

/// What `bench slots` plays.
#[derive(Debug, Clone)]
pub struct SlotsSetup {
    /// Users, UAVs, subchannels.
    pub size: (usize, usize, usize),
    /// A policy argument, as `--policy` takes it.
    pub policy: String,
    /// The timing.
    pub timing: Timing,
    /// The dense path even for a policy that decides sparsely.
    pub dense: bool,
}

/// Plays the paper scenario at the given size, episode after episode (resets included),
/// until `slots` slots, `runs` times.
pub fn run(setup: &SlotsSetup, slots: u64, runs: usize) -> Result<SlotsReport, SlotsBenchError> {
    let (users, uavs, subchannels) = setup.size;
    let (policy, timing) = (setup.policy.as_str(), setup.timing);
    let spec = PolicySpec::parse_arg(policy).map_err(SlotsBenchError::Argument)?;
    if slots == 0 || runs == 0 {
        return Err(SlotsBenchError::Argument(
            "--slots and --runs must be at least 1".into(),
        ));
    }
    let mut cfg = WorldConfig {
        timing,
        ..WorldConfig::default()
    };
    cfg.users.count = users;
    cfg.uavs.count = uavs;
    cfg.radio.subchannels = subchannels;
    // The paper allows a user 2 subchannels; fewer subchannels than that cap it.
    cfg.radio.max_subchannels_per_user = cfg.radio.max_subchannels_per_user.min(subchannels);
    let mut env = Env::new(cfg)?;
    let mut p = build_policy(&spec, &env)?;
    env.set_observing(false);
    env.reset(0)?;
    p.reset(0);
    let mut decision = Decision::default();
    let sparse = !setup.dense && p.decide(&env, &mut decision);
    env.set_observing(!sparse);
    let mut actions = if sparse {
        Vec::new()
    } else {
        action_buffers(&env)
    };
    let mut run_seconds = Vec::with_capacity(runs);
    for run in 0..runs {
        let mut seed = run as u64 * 1_000_003;
        let start = Instant::now();
        let mut played = 0;
        while played < slots {
            env.reset(seed)?;
            p.reset(seed);
            seed += 1;
            while !env.is_done() && played < slots {
                if sparse {
                    if !p.decide(&env, &mut decision) {
                        return Err(SlotsBenchError::Argument(format!(
                            "--policy {policy}: gave up its sparse path within a run; pass --dense"
                        )));
                    }
                    env.step_decision(&decision)?;
                } else {
                    p.act(&env, &mut actions);
                    env.step(&actions)?;
                }
                played += 1;
            }
        }
        run_seconds.push(start.elapsed().as_secs_f64());
    }
    let seconds = median(&run_seconds).unwrap_or(f64::NAN);
    Ok(SlotsReport {
        users,
        uavs,
        subchannels,
        policy: policy.to_owned(),
        timing: format!("{timing:?}"),
        path: if sparse { "sparse" } else { "dense" },
        slots,
        runs,
        seconds,
        slots_per_sec: slots as f64 / seconds,
        peak_rss_bytes: peak_rss_bytes(),
        machine: MachineInfo::current(),
    })
}
