//! `ntnsim bench slots`: environment steps per second, policy included, and the peak memory.

use std::time::Instant;

use ntnsim_agents::episode::{Path, Player};
use ntnsim_agents::learned::checkpoint::CheckpointError;
use ntnsim_agents::{PolicySpec, UnknownPolicy};
use ntnsim_engine::SeedPlan;
use ntnsim_env::{Env, EnvError};
use ntnsim_models::world::{Timing, WorldConfig};
use serde::{Deserialize, Serialize};

use super::{MachineInfo, median, peak_rss_bytes};

/// What one `bench slots` invocation measured.
#[derive(Debug, Clone, Serialize, Deserialize)]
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
    /// observations, as a learner or Python sees the environment; also a policy that gave its
    /// sparse path up in some slot).
    pub path: String,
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
    /// The policy names no policy.
    #[error("--policy: {0}")]
    Policy(#[from] UnknownPolicy),
    /// The environment refused.
    #[error(transparent)]
    Env(#[from] EnvError),
    /// The policy's checkpoint could not be loaded.
    #[error(transparent)]
    Checkpoint(#[from] CheckpointError),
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

/// The paper scenario's world at another size (a user keeps at most as many subchannels as
/// there are).
pub fn world_of_size(
    timing: Timing,
    (users, uavs, subchannels): (usize, usize, usize),
) -> WorldConfig {
    let mut cfg = WorldConfig {
        timing,
        ..WorldConfig::default()
    };
    cfg.users.count = users;
    cfg.uavs.count = uavs;
    cfg.radio.subchannels = subchannels;
    cfg.radio.max_subchannels_per_user = cfg.radio.max_subchannels_per_user.min(subchannels);
    cfg
}

/// Plays the paper scenario at the given size, episode after episode (resets included),
/// until `slots` slots, `runs` times.
pub fn run(setup: &SlotsSetup, slots: u64, runs: usize) -> Result<SlotsReport, SlotsBenchError> {
    let (users, uavs, subchannels) = setup.size;
    let spec = PolicySpec::parse(&setup.policy)?;
    if slots == 0 || runs == 0 {
        return Err(SlotsBenchError::Argument(
            "--slots and --runs must be at least 1".into(),
        ));
    }
    let mut env = Env::new(world_of_size(setup.timing, setup.size))?;
    let mut policy = spec.build(&env)?;
    let mut player = if setup.dense {
        Player::dense()
    } else {
        Player::new()
    };
    let mut path = Path::Sparse;
    let plan = SeedPlan::new(0);
    let mut run_seconds = Vec::with_capacity(runs);
    for run in 0..runs as u64 {
        let mut episode = 0;
        let start = Instant::now();
        let mut played = 0;
        while played < slots {
            player.begin(&mut env, policy.as_mut(), plan.benchmark(run, episode))?;
            episode += 1;
            while !env.is_done() && played < slots {
                player.step(&mut env, policy.as_mut())?;
                if player.path() == Path::Dense {
                    path = Path::Dense;
                }
                played += 1;
            }
            player.end(&mut env);
        }
        run_seconds.push(start.elapsed().as_secs_f64());
    }
    let seconds = median(&run_seconds).unwrap_or(f64::NAN);
    Ok(SlotsReport {
        users,
        uavs,
        subchannels,
        policy: setup.policy.clone(),
        timing: format!("{:?}", setup.timing),
        path: path.name().to_owned(),
        slots,
        runs,
        seconds,
        slots_per_sec: slots as f64 / seconds,
        peak_rss_bytes: peak_rss_bytes(),
        machine: MachineInfo::current(),
    })
}
