//! Checkpoints: the networks as safetensors (readable from PyTorch) and a small JSON file of
//! metadata. A checkpoint is a policy wherever a baseline is, and a training run resumes from
//! one with its weights, optimiser moments, update count, noise level and random-stream
//! positions restored. Not restored: the replay buffer (up to 50 000 joint transitions; it is
//! refilled), so a resumed run is not bit-identical to an uninterrupted one.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use candle_core::{Device, Tensor};
use ntnsim_engine::RandomStreams;
use ntnsim_env::{AgentSpec, Env, NetworkSize};

mod meta;

pub use meta::{CheckpointError, META_FILE, Meta, WEIGHTS_FILE, parse_meta, read_meta};

use super::adam::Adam;
use super::architecture::{Architecture, Net};
use super::maddpg::{Trainer, actor_shape};
use super::policy::LearnedPolicy;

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
    let made = !dir.exists();
    let saved = write_contents(dir, m, scenario_digest, episode, seed, contents);
    if saved.is_err() && made {
        // A folder this save made and could not fill goes again, rather than stay empty.
        let _ = std::fs::remove_dir_all(dir);
    }
    saved
}

fn write_contents(
    dir: &Path,
    m: &Trainer,
    scenario_digest: &str,
    episode: u64,
    seed: u64,
    contents: Contents,
) -> Result<(), CheckpointError> {
    std::fs::create_dir_all(dir).map_err(|e| write_error(dir, &e))?;
    let weights = dir.join(WEIGHTS_FILE);
    // safetensors orders the tensors by itself (by dtype, then name): the bytes do not depend
    // on the order they are listed in.
    let bytes = safetensors::serialize(tensors_of(m, contents, dir)?, None)
        .map_err(|e| write_error(&weights, &e))?;
    ntnsim_files::write_atomic(&weights, &bytes).map_err(|e| write_error(&weights, &e))?;
    let mut meta = meta_of(m, scenario_digest, episode, seed, contents);
    meta.weights_digest = Some(weights_digest(&bytes));
    let path = dir.join(META_FILE);
    let mut text = serde_json::to_string_pretty(&meta).map_err(|e| write_error(&path, &e))?;
    text.push('\n');
    ntnsim_files::write_atomic(&path, text.as_bytes()).map_err(|e| write_error(&path, &e))
}

/// The digest a checkpoint's metadata keeps of its weights file.
fn weights_digest(bytes: &[u8]) -> String {
    format!(
        "{:016x}",
        ntnsim_engine::fnv1a(ntnsim_engine::FNV_OFFSET, bytes)
    )
}

fn write_error(path: &Path, e: &dyn std::fmt::Display) -> CheckpointError {
    CheckpointError::Write {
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
                .map_err(|e| write_error(dir, &e))?;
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
        format: meta::FORMAT,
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
        weights_digest: None,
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
    let meta = read_meta(&dir)?;
    let weights = dir.join(WEIGHTS_FILE);
    let bytes = std::fs::read(&weights).map_err(|e| CheckpointError::Io {
        path: weights.clone(),
        reason: e.to_string(),
    })?;
    from_contents(meta, &bytes, dir)
}

/// A shipped policy ([`ntnsim_shipped`]), checked as a folder's would be; its errors name it
/// as `shipped/NAME`.
pub(crate) fn load_shipped(
    policy: &ntnsim_shipped::ShippedPolicy,
) -> Result<Loaded, CheckpointError> {
    let dir = Path::new("shipped").join(policy.name);
    let meta = parse_meta(policy.checkpoint, &dir.join(META_FILE))?;
    from_contents(meta, policy.weights, dir)
}

/// A checkpoint from its metadata and its weights' bytes (`dir` names it in errors).
fn from_contents(meta: Meta, bytes: &[u8], dir: PathBuf) -> Result<Loaded, CheckpointError> {
    let weights = dir.join(WEIGHTS_FILE);
    let corrupt = |reason: String| CheckpointError::Corrupt {
        path: weights.clone(),
        reason,
    };
    if let Some(digest) = &meta.weights_digest
        && *digest != weights_digest(bytes)
    {
        return Err(corrupt(format!(
            "not the weights its {META_FILE} describes (digest {}, {digest} expected): a save \
             cut short? use another checkpoint",
            weights_digest(bytes)
        )));
    }
    // Parse with safetensors first: it reports a truncated or corrupt file as an error.
    safetensors::SafeTensors::deserialize(bytes).map_err(|e| corrupt(e.to_string()))?;
    let tensors = candle_core::safetensors::load_buffer(bytes, &Device::Cpu)
        .map_err(|e| corrupt(e.to_string()))?;
    if let Some(name) = first_not_finite(&tensors) {
        return Err(corrupt(format!("tensor {name} holds a NaN or an infinity")));
    }
    Ok(Loaded { meta, tensors, dir })
}

/// The name of the first tensor (in name order) holding a value that is not finite.
fn first_not_finite(tensors: &HashMap<String, Tensor>) -> Option<String> {
    let mut names: Vec<&String> = tensors.keys().collect();
    names.sort();
    names
        .into_iter()
        .find(|name| {
            tensors[*name]
                .flatten_all()
                .and_then(|t| t.to_vec1::<f32>())
                .map_or(true, |v| v.iter().any(|x| !x.is_finite()))
        })
        .cloned()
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
        self.check_sizes(&want)
    }

    /// Checks the checkpoint's agents' (observation, action) sizes against `want`.
    fn check_sizes(&self, want: &[(usize, usize)]) -> Result<(), CheckpointError> {
        let have: Vec<(usize, usize)> = self
            .meta
            .obs_sizes
            .iter()
            .copied()
            .zip(self.meta.act_sizes.iter().copied())
            .collect();
        if want != have.as_slice() {
            return Err(CheckpointError::Mismatch {
                path: self.dir.clone(),
                detail: format!(
                    "the scenario's agents have (observation, action) sizes {want:?}, the checkpoint's {have:?}"
                ),
            });
        }
        Ok(())
    }

    /// Sets `t`'s actors and target actors to the checkpoint's actors (a training that starts
    /// from a trained policy, e.g. a gradient method from a search's actors): the same
    /// agents' sizes, networks and decoding required.
    pub fn init_actors(&self, t: &Trainer) -> Result<(), CheckpointError> {
        let sizes: Vec<(usize, usize)> = t
            .obs_sizes
            .iter()
            .copied()
            .zip(t.act_sizes.iter().copied())
            .collect();
        self.check_sizes(&sizes)?;
        let (mine, theirs) = (&t.config, &self.meta.config);
        if mine.architecture != theirs.architecture || mine.decoding != theirs.decoding {
            return Err(CheckpointError::Mismatch {
                path: self.dir.clone(),
                detail: format!(
                    "the scenario's actors are {:?} with {:?} decoding, the checkpoint's {:?} with {:?}",
                    mine.architecture, mine.decoding, theirs.architecture, theirs.decoding
                ),
            });
        }
        for (i, l) in t.learners.iter().enumerate() {
            self.fill(&l.actor, &names(i, "actor"))?;
            self.fill(&l.target_actor, &names(i, "actor"))?;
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

    /// Whether the actors can play a world of `cfg`: the paper's MLPs only at the sizes they
    /// were trained at, shared actors at any.
    pub fn check_fits(
        &self,
        cfg: &ntnsim_models::world::WorldConfig,
    ) -> Result<(), CheckpointError> {
        match self.meta.config.architecture {
            Architecture::Mlp => self.check_agents(&AgentSpec::all_of(cfg)),
            Architecture::Shared(_) => self
                .meta
                .size
                .map(|_| ())
                .ok_or_else(|| self.corrupt("a shared policy without its size".to_owned())),
        }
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
            let sizes = |net: &Net| -> Vec<usize> {
                net.vars()
                    .iter()
                    .map(|v| v.as_tensor().elem_count())
                    .collect()
            };
            for (net, vars) in [("actor", sizes(&l.actor)), ("critic", sizes(&l.critic))] {
                let mut ms = Vec::new();
                let mut vs = Vec::new();
                for (k, &len) in vars.iter().enumerate() {
                    let get = |kind: &str| -> Result<Vec<f32>, CheckpointError> {
                        let name = format!("{}.{kind}.{k}", names(i, net));
                        let t = self
                            .tensors
                            .get(&name)
                            .ok_or_else(|| self.corrupt(format!("tensor {name} is missing")))?;
                        let values = t
                            .flatten_all()
                            .and_then(|t| t.to_vec1::<f32>())
                            .map_err(|e| self.corrupt(e.to_string()))?;
                        if values.len() != len {
                            return Err(self.corrupt(format!(
                                "tensor {name} has {} values, its variable {len}",
                                values.len()
                            )));
                        }
                        Ok(values)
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
