//! `ntnsim bench train`: milliseconds per full MADDPG update (every agent's critic and actor,
//! and the soft updates), at the paper's network sizes.

use std::time::Instant;

use ntnsim_agents::learned::architecture::{Architecture, SharedConfig};
use ntnsim_agents::learned::config::{Algorithm, LearnConfig};
use ntnsim_agents::learned::maddpg::Trainer;
use ntnsim_agents::learned::replay::Transition;
use ntnsim_engine::{RandomStreams, SeedPlan};
use ntnsim_env::{Env, EnvError, NetworkSize};
use ntnsim_models::world::WorldConfig;
use rand::RngExt;
use serde::{Deserialize, Serialize};

use super::{MachineInfo, median};
use crate::torch::{Reference, Script, TorchJob};

/// The master seed of the benchmark's networks and transitions: every build times the same
/// weights.
const SEEDS: SeedPlan = SeedPlan::new(1);

/// Errors of the training benchmark.
#[derive(Debug, thiserror::Error)]
pub enum TrainBenchError {
    /// The arguments are out of range.
    #[error("{0}")]
    Argument(String),
    /// The paper scenario's environment could not be built (a bug, never input).
    #[error(transparent)]
    Env(#[from] EnvError),
    /// A tensor operation failed.
    #[error("update failed: {0}")]
    Tensor(#[from] candle_core::Error),
}

/// What one `bench train` invocation measured.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct TrainBenchReport {
    /// Mini-batch size.
    pub batch: usize,
    /// The networks: `mlp` (the paper's), `mlp (autograd)` (their update on candle's
    /// autograd) or `shared H` (per-entity, H units wide).
    pub networks: String,
    /// Observation sizes.
    pub obs_sizes: Vec<usize>,
    /// Action sizes.
    pub act_sizes: Vec<usize>,
    /// Updates per timed run.
    pub updates: u64,
    /// Median milliseconds per update.
    pub ms_per_update: f64,
    /// A digest of every actor weight after the runs (equal on every machine and thread
    /// count for equal arguments).
    pub weights_digest: String,
    /// The reference measured in the same invocation, after ntnsim's runs, if asked for.
    pub reference: Option<Reference>,
    /// The reference's milliseconds over ntnsim's (above 1: ntnsim is faster), if measured.
    pub speedup_over_reference: Option<f64>,
    /// The machine.
    pub machine: MachineInfo,
}

/// What `bench train` times: the batch, the shapes, and the networks' kind.
#[derive(Debug, Clone, Copy)]
pub struct TrainSetup {
    /// Mini-batch size.
    pub batch: usize,
    /// `(observation, action, agents)`; `None`: the paper scenario's agents.
    pub shapes: Option<(usize, usize, usize)>,
    /// The shared (per-entity) networks of `paper_shared.ron`, this many units wide, over the
    /// paper scenario's agents, instead of the paper's MLPs.
    pub shared_hidden: Option<usize>,
    /// The MLPs' update on candle's autograd instead of its hand-written passes.
    pub autograd: bool,
}

/// Times `updates` updates, `runs` times, on random transitions of the setup's shapes. With
/// `torch` (a Python and a script), the PyTorch reference ([`crate::torch`]) is timed next
/// under that Python, on the same shapes (the MLPs only: it has no shared networks).
pub fn run(
    setup: &TrainSetup,
    updates: u64,
    runs: usize,
    torch: Option<(&str, Script)>,
) -> Result<TrainBenchReport, TrainBenchError> {
    let batch = setup.batch;
    if batch == 0 || updates == 0 || runs == 0 {
        return argument("--batch, --updates and --runs must be at least 1");
    }
    if setup.shared_hidden.is_some() && torch.is_some() {
        return argument("--shared has no PyTorch reference: leave out --reference");
    }
    let (obs_sizes, act_sizes) = agent_shapes(setup)?;
    let config = LearnConfig {
        batch,
        warmup: batch,
        buffer: 4 * batch.max(64),
        architecture: setup.shared_hidden.map_or(Architecture::Mlp, |hidden| {
            Architecture::Shared(SharedConfig { hidden })
        }),
        ..LearnConfig::default()
    };
    let size = setup
        .shared_hidden
        .map(|_| NetworkSize::of(&WorldConfig::default()));
    let mut m = Trainer::for_size(
        Algorithm::Maddpg,
        config,
        size,
        &obs_sizes,
        &act_sizes,
        SEEDS.run(),
    )?;
    m.use_autograd(setup.autograd);
    fill_replay(&mut m, &obs_sizes, &act_sizes, 4 * batch.max(64));
    let ms_per_update = time_updates(&mut m, updates, runs)?;
    let weights_digest = actors_digest(&m)?;
    drop(m);
    let job = |script| TorchJob {
        script,
        obs_sizes: &obs_sizes,
        act_sizes: &act_sizes,
        batch,
        updates,
        runs,
    };
    let reference = torch.map(|(python, script)| crate::torch::measure(python, &job(script)));
    let speedup_over_reference = reference
        .as_ref()
        .and_then(Reference::ms_per_update)
        .map(|theirs| theirs / ms_per_update);
    Ok(TrainBenchReport {
        batch,
        networks: match (setup.shared_hidden, setup.autograd) {
            (Some(h), _) => format!("shared {h}"),
            (None, false) => "mlp".to_owned(),
            (None, true) => "mlp (autograd)".to_owned(),
        },
        obs_sizes,
        act_sizes,
        updates,
        ms_per_update,
        weights_digest,
        reference,
        speedup_over_reference,
        machine: MachineInfo::current(),
    })
}

fn argument<T>(text: &str) -> Result<T, TrainBenchError> {
    Err(TrainBenchError::Argument(text.to_owned()))
}

/// Every agent's (observation, action) sizes: the setup's, or the paper scenario's agents.
fn agent_shapes(setup: &TrainSetup) -> Result<(Vec<usize>, Vec<usize>), TrainBenchError> {
    match (setup.shapes, setup.shared_hidden) {
        (Some(_), Some(_)) => {
            argument("--shared runs the paper scenario's agents: leave out --obs/--act/--agents")
        }
        (_, Some(0)) => argument("--shared must be at least 1"),
        (Some((o, a, k)), None) if o > 0 && a > 0 && k > 0 => Ok((vec![o; k], vec![a; k])),
        (Some(_), None) => argument("--obs, --act and --agents must be at least 1"),
        (None, _) => {
            let env = Env::new(WorldConfig::default())?;
            Ok(env
                .agents()
                .iter()
                .map(|a| (a.observation_size, a.action_size))
                .unzip())
        }
    }
}

/// The median milliseconds of one update over `runs` runs of `updates` (after one untimed).
fn time_updates(m: &mut Trainer, updates: u64, runs: usize) -> Result<f64, TrainBenchError> {
    m.update()?;
    let mut times = Vec::with_capacity(runs);
    for _ in 0..runs {
        let start = Instant::now();
        for _ in 0..updates {
            m.update()?;
        }
        times.push(start.elapsed().as_secs_f64() * 1e3 / updates as f64);
    }
    Ok(median(&times).unwrap_or(f64::NAN))
}

/// FNV-1a of every actor weight's bits, in order.
fn actors_digest(m: &Trainer) -> Result<String, TrainBenchError> {
    let mut h = ntnsim_engine::FNV_OFFSET;
    for l in &m.learners {
        for v in l.actor.flat_values()? {
            h = ntnsim_engine::fnv1a(h, &v.to_bits().to_le_bytes());
        }
    }
    Ok(format!("{h:016x}"))
}

/// Fills the replay buffer with `transitions` random transitions of the agents' shapes, from
/// the benchmark's stream.
fn fill_replay(m: &mut Trainer, obs_sizes: &[usize], act_sizes: &[usize], transitions: usize) {
    let mut rng = RandomStreams::new(SEEDS.run()).stream("bench");
    let mut random =
        |n: usize| -> Vec<f32> { (0..n).map(|_| rng.random::<f32>() * 2.0 - 1.0).collect() };
    for _ in 0..transitions {
        let o: Vec<Vec<f32>> = obs_sizes.iter().map(|&n| random(n)).collect();
        let a: Vec<Vec<f32>> = act_sizes.iter().map(|&n| random(n)).collect();
        let r = random(1)[0];
        m.remember(&Transition {
            obs: &o,
            actions: &a,
            guide: None,
            next_guide: None,
            reward: r,
            next_obs: &o,
            done: false,
        });
    }
}
