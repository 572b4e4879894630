//! Checkpoints: the networks as safetensors (readable from PyTorch) and a small JSON file of
//! metadata. A checkpoint is a policy wherever a baseline is, and a training run resumes from
//! one with its weights, optimiser moments, update count, noise level and random-stream
//! positions restored. Not restored: the replay buffer (up to 50 000 joint transitions; it is
//! refilled), so a resumed run is not bit-identical to an uninterrupted one.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use candle_core::{Device, Tensor};
use ntnsim_engine::RandomStreams;
use ntnsim_models::world::{AgentSpec, Env, NetworkSize};
use serde::{Deserialize, Serialize};

use super::adam::Adam;
use super::architecture::{Architecture, Net};
use super::config::{Algorithm, LearnConfig};
use super::maddpg::{Trainer, actor_shape};
use super::policy::LearnedPolicy;

/// The metadata file's name inside a checkpoint folder.
pub const META_FILE: &str = "checkpoint.json";
/// The weights file's name inside a checkpoint folder.
pub const WEIGHTS_FILE: &str = "weights.safetensors";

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
    /// The checkpoint's agents do not match the scenario's.
    #[error("{path}: the checkpoint's agents do not match the scenario: {detail}")]
    Mismatch {
        /// The checkpoint.
        path: PathBuf,
        /// Both sizes.
        detail: String,
    },
}

fn names(i: usize, net: &str) -> String {
    format!("agent{i}.{net}")
}

/// What a checkpoint holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Contents {
    /// Everything to resume training: actors, critics, targets, Adam moments.
    Full,
    /// The actors alone: a policy, small enough to ship (about a sixth of the size).
    Actors,
}

/// Saves `m` into the folder `dir` (created; files written whole through a temporary name).
pub fn save(
    dir: &Path,
    m: &Trainer,
    scenario_digest: &str,
    episode: u64,
    seed: u64,
) -> Result<(), CheckpointError> {
    save_contents(dir, m, scenario_digest, episode, seed, Contents::Full)
}

/// Saves what `contents` says of `m` into the folder `dir`: the weights first, then the
/// metadata, each written whole (`ntnsim_files::write_atomic`), so a folder whose metadata
/// exists has the weights it describes.
pub fn save_contents(
    dir: &Path,
    m: &Trainer,
    scenario_digest: &str,
    episode: u64,
    seed: u64,
    contents: Contents,
) -> Result<(), CheckpointError> {
    std::fs::create_dir_all(dir).map_err(|e| io_error(dir, &e))?;
    let weights = dir.join(WEIGHTS_FILE);
    // safetensors orders the tensors by itself (by dtype, then name): the bytes do not depend
    // on the order they are listed in.
    let bytes = safetensors::serialize(tensors_of(m, contents, dir)?, None)
        .map_err(|e| io_error(&weights, &e))?;
    ntnsim_files::write_atomic(&weights, &bytes).map_err(|e| io_error(&weights, &e))?;
    let meta = meta_of(m, scenario_digest, episode, seed, contents);
    let path = dir.join(META_FILE);
    let mut text = serde_json::to_string_pretty(&meta).map_err(|e| io_error(&path, &e))?;
    text.push('\n');
    ntnsim_files::write_atomic(&path, text.as_bytes()).map_err(|e| io_error(&path, &e))
}

fn io_error(path: &Path, e: &dyn std::fmt::Display) -> CheckpointError {
    CheckpointError::Io {
        path: path.to_owned(),
        reason: e.to_string(),
    }
}

/// The named tensors a checkpoint of `contents` holds: the actors, and for a full checkpoint
/// the critics, the targets and both optimisers' Adam moments.
fn tensors_of(
    m: &Trainer,
    contents: Contents,
    dir: &Path,
) -> Result<Vec<(String, Tensor)>, CheckpointError> {
    let mut tensors: Vec<(String, Tensor)> = Vec::new();
    let mut push_vars = |prefix: String, net: &Net| {
        for (name, var) in net.named_vars(&prefix) {
            tensors.push((name, var.as_tensor().clone()));
        }
    };
    for (i, l) in m.learners.iter().enumerate() {
        push_vars(names(i, "actor"), &l.actor);
        if contents == Contents::Full {
            push_vars(names(i, "critic"), &l.critic);
            push_vars(names(i, "target_actor"), &l.target_actor);
            push_vars(names(i, "target_critic"), &l.target_critic);
        }
    }
    if contents == Contents::Full {
        for (i, l) in m.learners.iter().enumerate() {
            for (net, opt, mlp) in [
                ("actor", &l.actor_opt, &l.actor),
                ("critic", &l.critic_opt, &l.critic),
            ] {
                adam_moments(&names(i, net), opt, mlp, dir, &mut tensors)?;
            }
        }
    }
    Ok(tensors)
}

/// Appends one optimiser's first and second moments, one tensor per variable of `net`.
fn adam_moments(
    prefix: &str,
    opt: &Adam,
    net: &Net,
    dir: &Path,
    tensors: &mut Vec<(String, Tensor)>,
) -> Result<(), CheckpointError> {
    let (_, ms, vs) = opt.state();
    for (k, var) in net.vars().into_iter().enumerate() {
        let shape = var.as_tensor().shape().clone();
        // Before its first step an optimiser has no moments yet: they are zeros.
        let zeros = vec![0.0; shape.elem_count()];
        for (kind, moment) in [("m", ms.get(k)), ("v", vs.get(k))] {
            let values = moment.unwrap_or(&zeros).clone();
            let t = Tensor::from_vec(values, shape.clone(), &Device::Cpu)
                .map_err(|e| io_error(dir, &e))?;
            tensors.push((format!("{prefix}.adam_{kind}.{k}"), t));
        }
    }
    Ok(())
}

fn meta_of(
    m: &Trainer,
    scenario_digest: &str,
    episode: u64,
    seed: u64,
    contents: Contents,
) -> Meta {
    Meta {
        format: 1,
        algorithm: m.algorithm,
        config: m.config.clone(),
        obs_sizes: m.obs_sizes.clone(),
        act_sizes: m.act_sizes.clone(),
        scenario_digest: scenario_digest.to_owned(),
        episode,
        seed,
        updates: m.updates,
        noise_std: m.noise_std,
        stream_positions: [
            m.replay_rng.get_word_pos().to_string(),
            m.noise_rng.get_word_pos().to_string(),
        ],
        actors_only: contents == Contents::Actors,
        optimizer_steps: m
            .learners
            .iter()
            .map(|l| [l.actor_opt.steps(), l.critic_opt.steps()])
            .collect(),
        size: m.size,
    }
}

/// A checkpoint read from disk.
pub struct Loaded {
    /// Its metadata.
    pub meta: Meta,
    tensors: HashMap<String, Tensor>,
    dir: PathBuf,
}

/// Reads a checkpoint folder (or the `checkpoint.json` inside it).
pub fn load(path: &Path) -> Result<Loaded, CheckpointError> {
    let dir = if path.is_file() {
        path.parent().unwrap_or(Path::new(".")).to_owned()
    } else {
        path.to_owned()
    };
    let meta_path = dir.join(META_FILE);
    let text = std::fs::read_to_string(&meta_path).map_err(|e| CheckpointError::Io {
        path: meta_path.clone(),
        reason: e.to_string(),
    })?;
    let meta: Meta = serde_json::from_str(&text).map_err(|e| CheckpointError::Corrupt {
        path: meta_path.clone(),
        reason: e.to_string(),
    })?;
    let weights = dir.join(WEIGHTS_FILE);
    let bytes = std::fs::read(&weights).map_err(|e| CheckpointError::Io {
        path: weights.clone(),
        reason: e.to_string(),
    })?;
    // Parse with safetensors first: it reports a truncated or corrupt file as an error.
    safetensors::SafeTensors::deserialize(&bytes).map_err(|e| CheckpointError::Corrupt {
        path: weights.clone(),
        reason: e.to_string(),
    })?;
    let tensors = candle_core::safetensors::load_buffer(&bytes, &Device::Cpu).map_err(|e| {
        CheckpointError::Corrupt {
            path: weights.clone(),
            reason: e.to_string(),
        }
    })?;
    Ok(Loaded { meta, tensors, dir })
}

impl Loaded {
    fn corrupt(&self, reason: String) -> CheckpointError {
        CheckpointError::Corrupt {
            path: self.dir.join(WEIGHTS_FILE),
            reason,
        }
    }

    /// Checks the checkpoint's sizes against the environment's agents.
    pub fn check_agents(&self, agents: &[AgentSpec]) -> Result<(), CheckpointError> {
        let want: Vec<(usize, usize)> = agents
            .iter()
            .map(|a| (a.observation_size, a.action_size))
            .collect();
        let have: Vec<(usize, usize)> = self
            .meta
            .obs_sizes
            .iter()
            .copied()
            .zip(self.meta.act_sizes.iter().copied())
            .collect();
        if want != have {
            return Err(CheckpointError::Mismatch {
                path: self.dir.clone(),
                detail: format!(
                    "the scenario's agents have (observation, action) sizes {want:?}, the checkpoint's {have:?}"
                ),
            });
        }
        Ok(())
    }

    /// Sets every variable of `net` from the tensors named under `prefix`, shapes checked.
    fn fill(&self, net: &Net, prefix: &str) -> Result<(), CheckpointError> {
        for (name, var) in net.named_vars(prefix) {
            let t = self
                .tensors
                .get(&name)
                .ok_or_else(|| self.corrupt(format!("tensor {name} is missing")))?;
            if t.dims() != var.as_tensor().dims() {
                return Err(self.corrupt(format!(
                    "tensor {name} has shape {:?}, its network {:?}",
                    t.dims(),
                    var.as_tensor().dims()
                )));
            }
            var.set(t).map_err(|e| self.corrupt(e.to_string()))?;
        }
        Ok(())
    }

    /// The actors, as a policy for `env`'s agents: the paper's MLPs only at the sizes they
    /// were trained at; shared actors at any size, UAV `u` played by the trained UAV actor
    /// `u mod U` (`U` the UAVs trained with: identical actors after P2P-VFRL's averaging).
    pub fn policy_for(&self, env: &Env) -> Result<LearnedPolicy, CheckpointError> {
        let m = &self.meta;
        let (size, trained) = match m.config.architecture {
            Architecture::Mlp => {
                self.check_agents(env.agents())?;
                (None, None)
            }
            Architecture::Shared(_) => {
                let trained = m
                    .size
                    .ok_or_else(|| self.corrupt("a shared policy without its size".to_owned()))?;
                (Some(NetworkSize::of(env.config())), Some(trained))
            }
        };
        let mut scratch = RandomStreams::new(0).stream("init");
        let agents = env.agents();
        let mut actors = Vec::with_capacity(agents.len());
        for (i, a) in agents.iter().enumerate() {
            let source = match (size, trained) {
                (Some(s), Some(t)) if i < s.uavs => i % t.uavs.max(1),
                (Some(_), Some(t)) => t.uavs,
                _ => i,
            };
            let shape = actor_shape(&m.config, size, i, a.observation_size, a.action_size);
            let net = Net::new(shape, &mut scratch).map_err(|e| self.corrupt(e.to_string()))?;
            self.fill(&net, &names(source, "actor"))?;
            actors.push(net);
        }
        Ok(LearnedPolicy::new(
            actors,
            m.algorithm,
            m.config.guide.as_ref(),
            m.config.decoding,
        ))
    }

    /// A trainer restored from the checkpoint (all but the replay buffer).
    pub fn trainer(&self) -> Result<Trainer, CheckpointError> {
        let m = &self.meta;
        if m.actors_only {
            return Err(CheckpointError::ActorsOnly {
                path: self.dir.join(META_FILE),
            });
        }
        let mut t = Trainer::for_size(
            m.algorithm,
            m.config.clone(),
            m.size,
            &m.obs_sizes,
            &m.act_sizes,
            m.seed,
        )
        .map_err(|e| self.corrupt(e.to_string()))?;
        for (i, l) in t.learners.iter_mut().enumerate() {
            self.fill(&l.actor, &names(i, "actor"))?;
            self.fill(&l.critic, &names(i, "critic"))?;
            self.fill(&l.target_actor, &names(i, "target_actor"))?;
            self.fill(&l.target_critic, &names(i, "target_critic"))?;
            for (net, vars) in [
                ("actor", l.actor.vars().len()),
                ("critic", l.critic.vars().len()),
            ] {
                let mut ms = Vec::new();
                let mut vs = Vec::new();
                for k in 0..vars {
                    let get = |kind: &str| -> Result<Vec<f32>, CheckpointError> {
                        let name = format!("{}.{kind}.{k}", names(i, net));
                        let t = self
                            .tensors
                            .get(&name)
                            .ok_or_else(|| self.corrupt(format!("tensor {name} is missing")))?;
                        t.flatten_all()
                            .and_then(|t| t.to_vec1::<f32>())
                            .map_err(|e| self.corrupt(e.to_string()))
                    };
                    ms.push(get("adam_m")?);
                    vs.push(get("adam_v")?);
                }
                let opt = if net == "actor" {
                    &mut l.actor_opt
                } else {
                    &mut l.critic_opt
                };
                let steps = m
                    .optimizer_steps
                    .get(i)
                    .map_or(m.updates, |s| if net == "actor" { s[0] } else { s[1] });
                opt.restore(steps, ms, vs);
            }
        }
        t.updates = m.updates;
        t.noise_std = m.noise_std;
        let pos = |s: &str| {
            s.parse::<u128>()
                .map_err(|e| self.corrupt(format!("stream position {s:?}: {e}")))
        };
        t.replay_rng.set_word_pos(pos(&m.stream_positions[0])?);
        t.noise_rng.set_word_pos(pos(&m.stream_positions[1])?);
        Ok(t)
    }
}
