//! What a checkpoint says about itself (`checkpoint.json`), read and checked whole: a
//! metadata file with values no training writes — a network too large to build, a learning
//! rate out of its range, a size of zero, an optimiser step past any training — is refused,
//! each bad value named, before anything is built from it.

use std::path::{Path, PathBuf};

use ntnsim_env::{MAX_AGENT_VECTOR, NetworkSize};
use ntnsim_models::validate::{Checker, Issue};
use ntnsim_models::world::config::{MAX_SUBCHANNELS, MAX_TASKS_PER_USER, MAX_UAVS, MAX_USERS};
use serde::{Deserialize, Serialize};

use crate::learned::config::{Algorithm, LearnConfig};

/// The metadata file's name inside a checkpoint folder.
pub const META_FILE: &str = "checkpoint.json";
/// The weights file's name inside a checkpoint folder.
pub const WEIGHTS_FILE: &str = "weights.safetensors";

/// The format this version writes and reads.
pub const FORMAT: u32 = 1;

/// What a checkpoint says about itself.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Meta {
    /// Format version (1).
    pub format: u32,
    /// MADDPG or P2P-VFRL.
    pub algorithm: Algorithm,
    /// The hyperparameters.
    pub config: LearnConfig,
    /// Observation size per agent.
    pub obs_sizes: Vec<usize>,
    /// Action size per agent.
    pub act_sizes: Vec<usize>,
    /// The digest of the scenario it was trained on.
    pub scenario_digest: String,
    /// Episodes trained.
    pub episode: u64,
    /// The training seed.
    pub seed: u64,
    /// Updates done.
    pub updates: u64,
    /// The exploration noise at save time.
    pub noise_std: f64,
    /// Word positions of the replay and exploration streams (decimal, they are 68-bit).
    pub stream_positions: [String; 2],
    /// Whether only the actors are stored (a policy to run or ship, which cannot resume).
    #[serde(default)]
    pub actors_only: bool,
    /// Steps of each agent's actor and critic optimisers (they differ from `updates` with
    /// critic-only pretraining or delayed actor updates); absent in older checkpoints.
    #[serde(default)]
    pub optimizer_steps: Vec<[u64; 2]>,
    /// The network size trained at (absent in older checkpoints); a shared policy runs at
    /// any other.
    #[serde(default)]
    pub size: Option<NetworkSize>,
    /// The FNV-1a digest of `weights.safetensors` (absent in older checkpoints): a folder
    /// whose weights are not the ones its metadata describes (a save cut short) is refused.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub weights_digest: Option<String>,
}

/// Why a checkpoint could not be used.
#[derive(Debug, thiserror::Error)]
pub enum CheckpointError {
    /// A file is missing or unreadable.
    #[error("{path}: {reason}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The reason.
        reason: String,
    },
    /// A file is truncated or corrupt.
    #[error("{path}: not a valid checkpoint file: {reason}")]
    Corrupt {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        reason: String,
    },
    /// A policy (actors only) where a full checkpoint is needed.
    #[error(
        "{path}: holds only the actors (a policy to run), so training cannot resume from it; \
         use a full checkpoint (final/ or checkpoints/episode-N/)"
    )]
    ActorsOnly {
        /// The metadata file.
        path: PathBuf,
    },
    /// The metadata holds values no training writes (out of their ranges): every one listed.
    #[error("{path}: not a checkpoint this version can use:\n{}", .issues.iter().map(|i| format!("  {i}")).collect::<Vec<_>>().join("\n"))]
    Invalid {
        /// The metadata file.
        path: PathBuf,
        /// Every bad value, with its field.
        issues: Vec<Issue>,
    },
    /// Saving failed (a full disk, a read-only folder): a failure, not bad input.
    #[error("{path}: cannot save the checkpoint: {reason}")]
    Write {
        /// The file or folder.
        path: PathBuf,
        /// The reason.
        reason: String,
    },
    /// The checkpoint's agents do not match the scenario's.
    #[error("{path}: the checkpoint's agents do not match the scenario: {detail}")]
    Mismatch {
        /// The checkpoint.
        path: PathBuf,
        /// Both sizes.
        detail: String,
    },
}

/// The most optimiser steps a checkpoint may claim: exact as an `f64`, beyond any training.
const MAX_STEPS: u64 = 1 << 53;

impl Meta {
    /// Every value of the metadata out of its range, each with its field: the format, the
    /// hyperparameters (the scenario's own ranges), the agents' sizes, the size trained at,
    /// the noise, the stream positions and the optimiser steps.
    pub fn issues(&self) -> Vec<Issue> {
        let mut c = Checker::default();
        if self.format != FORMAT {
            c.push(
                "format",
                format!(
                    "must be {FORMAT}, the format this version reads, got {}",
                    self.format
                ),
            );
        }
        c.nested("config", self.config.validate());
        let agents = self.obs_sizes.len();
        if agents == 0 || self.act_sizes.len() != agents {
            c.push(
                "act_sizes",
                format!(
                    "must have one size per agent, as obs_sizes ({agents}, at least 1), got {}",
                    self.act_sizes.len()
                ),
            );
        }
        for (field, sizes) in [
            ("obs_sizes", &self.obs_sizes),
            ("act_sizes", &self.act_sizes),
        ] {
            if let Some(n) = sizes.iter().find(|&&n| n == 0 || n > MAX_AGENT_VECTOR) {
                c.push(
                    field,
                    format!("every size must be 1 to {MAX_AGENT_VECTOR}, got {n}"),
                );
            }
        }
        if let Some(size) = self.size {
            check_size(&mut c, size);
        }
        c.non_negative("noise_std", self.noise_std);
        for (k, pos) in self.stream_positions.iter().enumerate() {
            if pos.parse::<u128>().is_err() {
                c.push(
                    &format!("stream_positions[{k}]"),
                    format!("must be a whole number, got {pos:?}"),
                );
            }
        }
        if !self.optimizer_steps.is_empty() && self.optimizer_steps.len() != agents {
            c.push(
                "optimizer_steps",
                format!(
                    "must have one entry per agent ({agents}), got {}",
                    self.optimizer_steps.len()
                ),
            );
        }
        let steps = self.optimizer_steps.iter().flatten().chain([&self.updates]);
        if let Some(s) = steps.copied().find(|&s| s > MAX_STEPS) {
            c.push(
                "optimizer_steps",
                format!("every count of steps must be at most 2^53, got {s}"),
            );
        }
        c.issues
    }

    /// The metadata, refused whole if any value is out of its range.
    pub fn checked(self, path: &Path) -> Result<Meta, CheckpointError> {
        let issues = self.issues();
        if issues.is_empty() {
            Ok(self)
        } else {
            Err(CheckpointError::Invalid {
                path: path.to_owned(),
                issues,
            })
        }
    }
}

/// The size trained at: every count within the world's own ranges.
fn check_size(c: &mut Checker, size: NetworkSize) {
    for (field, n, max) in [
        ("size.users", size.users, MAX_USERS),
        ("size.uavs", size.uavs, MAX_UAVS),
        ("size.subchannels", size.subchannels, MAX_SUBCHANNELS),
        (
            "size.tasks_per_user",
            size.tasks_per_user,
            MAX_TASKS_PER_USER as usize,
        ),
    ] {
        c.count(field, n, 1, max);
    }
}

/// The metadata of the checkpoint (or policy) folder `dir`, read and checked.
pub fn read_meta(dir: &Path) -> Result<Meta, CheckpointError> {
    let path = dir.join(META_FILE);
    let text = std::fs::read_to_string(&path).map_err(|e| CheckpointError::Io {
        path: path.clone(),
        reason: e.to_string(),
    })?;
    parse_meta(&text, &path)
}

/// A checkpoint's metadata from its text; `path` names it in errors.
pub fn parse_meta(text: &str, path: &Path) -> Result<Meta, CheckpointError> {
    let meta: Meta = serde_json::from_str(text).map_err(|e| CheckpointError::Corrupt {
        path: path.to_owned(),
        reason: e.to_string(),
    })?;
    meta.checked(path)
}
