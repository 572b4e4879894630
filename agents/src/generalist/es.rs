//! Evolution strategies for the learned index over a distribution of worlds: the trainer of
//! the generalist. As [`crate::learned::search`] (antithetic perturbations, centred ranks,
//! Adam), with two differences that make one set of weights serve every regime:
//!
//! - a generation's episodes are drawn across the training worlds (episode `j` of generation
//!   `g` plays world `(g·E + j) mod W` on that world's training seed), and every candidate plays
//!   the same ones (common random numbers);
//! - a candidate's fitness is the mean over its episodes of `ln(mean slot AoI)`: a 1 % gain
//!   counts the same in a world at AoI 7 as in one at AoI 70, so heavy worlds do not drown the
//!   light ones (subtracting the classical schedulers' levels would change no rank: they are the
//!   same for every candidate of a generation).
//!
//! The perturbations of generation `g` come from the substream `("generalist-noise", g)` of the
//! master seed, so a generation depends only on the state it starts from: `--resume` continues
//! bit for bit. Candidates play in parallel (rayon) and are collected in order; every sum runs
//! in a fixed order, so a generation is the same bits at any thread count.

use ntnsim_engine::{RandomStreams, SeedPlan};
use ntnsim_env::{Env, EnvError};
use ntnsim_models::world::WorldConfig;
use rand_distr::{Distribution, StandardNormal};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use super::net::IndexNet;
use super::policy::LearnedIndexPolicy;
use crate::episode::run_episode;
use crate::learned::adam::AdamStep;
use crate::learned::evolution::{antithetic_gradient, centred_ranks};

/// The search's settings (a suite's `generalist:` section).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct EsConfig {
    /// Hidden units of the network (1 to 256).
    pub hidden: usize,
    /// Antithetic pairs per generation (1 to 1024).
    pub population: usize,
    /// The perturbations' standard deviation (0, 10].
    pub sigma: f64,
    /// Adam's learning rate (0, 10].
    pub learning_rate: f64,
    /// Episodes every candidate plays per generation, across the training worlds (1 to 1024).
    pub episodes: usize,
    /// Weight decay `λ` in the step on `−g + λθ` ([0, 1]).
    pub weight_decay: f64,
}

impl Default for EsConfig {
    fn default() -> Self {
        EsConfig {
            hidden: 16,
            population: 12,
            sigma: 0.05,
            learning_rate: 0.02,
            episodes: 12,
            weight_decay: 0.0,
        }
    }
}

impl EsConfig {
    /// Every setting out of its range, as `(field, allowed range, value)`.
    pub fn problems(&self) -> Vec<(&'static str, &'static str, String)> {
        let mut out = Vec::new();
        let mut count = |field, max: usize, value: usize| {
            if value == 0 || value > max {
                out.push((
                    field,
                    if max == 256 { "1 to 256" } else { "1 to 1024" },
                    value.to_string(),
                ));
            }
        };
        count("hidden", 256, self.hidden);
        count("population", 1024, self.population);
        count("episodes", 1024, self.episodes);
        for (field, value) in [("sigma", self.sigma), ("learning_rate", self.learning_rate)] {
            if !(value > 0.0 && value <= 10.0) {
                out.push((field, "(0, 10]", value.to_string()));
            }
        }
        if !(0.0..=1.0).contains(&self.weight_decay) {
            out.push(("weight_decay", "[0, 1]", self.weight_decay.to_string()));
        }
        out
    }
}

/// One world a generalist trains in, with the master seed its training episodes derive from.
#[derive(Debug, Clone)]
pub struct TrainingWorld {
    /// Its name (a suite's regime).
    pub name: String,
    /// The world.
    pub world: WorldConfig,
    /// Its seeds (the regime's scenario's master seed).
    pub seeds: SeedPlan,
}

/// Everything a search continues from: the generation done, the weights, Adam's moments.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EsState {
    /// Generations done.
    pub generation: u64,
    /// The current weights.
    pub net: IndexNet,
    /// Adam's first moments.
    pub adam_m: Vec<f64>,
    /// Adam's second moments.
    pub adam_v: Vec<f64>,
}

impl EsState {
    /// A fresh search: random weights from the master seed's `"generalist-init"` stream.
    pub fn new(cfg: &EsConfig, master_seed: u64) -> EsState {
        let mut rng = RandomStreams::new(master_seed).stream("generalist-init");
        let net = IndexNet::random(cfg.hidden, &mut rng);
        let n = net.weights.len();
        EsState {
            generation: 0,
            net,
            adam_m: vec![0.0; n],
            adam_v: vec![0.0; n],
        }
    }

    /// Whether the state is whole: moments of the weights' size, every value finite.
    pub fn is_consistent(&self) -> bool {
        let n = self.net.weights.len();
        self.net.is_consistent()
            && self.adam_m.len() == n
            && self.adam_v.len() == n
            && self
                .adam_m
                .iter()
                .chain(&self.adam_v)
                .all(|x| x.is_finite())
    }
}

/// What one generation did.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Generation {
    /// Its number, from 1.
    pub generation: u64,
    /// Every candidate's fitness, the mean `ln(AoI)` (`θ + σε_k` at `2k`, `θ − σε_k` at `2k+1`).
    pub candidate_log_aoi: Vec<f64>,
    /// The mean over candidates.
    pub mean_log_aoi: f64,
    /// Slots played, every candidate's.
    pub slots: u64,
}

/// The episodes of generation `g`: `(world index, seed)`, the same for every candidate.
pub fn generation_episodes(worlds: &[TrainingWorld], g: u64, per: usize) -> Vec<(usize, u64)> {
    if worlds.is_empty() {
        return Vec::new();
    }
    (0..per as u64)
        .map(|j| {
            let w = ((g.saturating_sub(1) * per as u64 + j) % worlds.len() as u64) as usize;
            (w, worlds[w].seeds.generation_episode(g, per as u64, j))
        })
        .collect()
}

/// Mean `ln(mean slot AoI)` of `net` over `episodes` (played on one thread, in order).
pub fn log_aoi(
    net: &IndexNet,
    worlds: &[TrainingWorld],
    episodes: &[(usize, u64)],
) -> Result<(f64, u64), EnvError> {
    let mut policy = LearnedIndexPolicy::new("candidate", net.clone());
    let (mut sum, mut slots) = (0.0, 0);
    for &(w, seed) in episodes {
        let mut env = Env::new(worlds[w].world.clone())?;
        let r = run_episode(&mut env, &mut policy, seed, |_, _| {})?;
        sum += r.mean_slot_aoi.max(f64::MIN_POSITIVE).ln();
        slots += r.slots;
    }
    Ok((sum / episodes.len().max(1) as f64, slots))
}

/// Generation `g`'s perturbations `ε_k` (one per antithetic pair), from the master seed's
/// substream `("generalist-noise", g)`: what a worker anywhere draws the same.
pub fn perturbations(cfg: &EsConfig, weights: usize, master_seed: u64, g: u64) -> Vec<Vec<f64>> {
    let mut rng = RandomStreams::new(master_seed).substream("generalist-noise", g);
    (0..cfg.population)
        .map(|_| {
            (0..weights)
                .map(|_| StandardNormal.sample(&mut rng))
                .collect()
        })
        .collect()
}

/// Candidate `k` of weights `theta`: `θ + σε_{k/2}` for even `k`, `θ − σε_{k/2}` for odd.
pub fn candidate(theta: &IndexNet, noise: &[Vec<f64>], sigma: f64, k: usize) -> IndexNet {
    let sign = if k.is_multiple_of(2) { sigma } else { -sigma };
    IndexNet {
        hidden: theta.hidden,
        weights: theta
            .weights
            .iter()
            .zip(&noise[k / 2])
            .map(|(t, e)| t + sign * e)
            .collect(),
    }
}

/// One generation, its candidates played here in parallel: perturb, play, step.
pub fn generation(
    state: &mut EsState,
    cfg: &EsConfig,
    worlds: &[TrainingWorld],
    master_seed: u64,
) -> Result<Generation, EnvError> {
    let g = state.generation + 1;
    let noise = perturbations(cfg, state.net.weights.len(), master_seed, g);
    let episodes = generation_episodes(worlds, g, cfg.episodes);
    let theta = &state.net;
    let scores: Vec<Result<(f64, u64), EnvError>> = (0..2 * cfg.population)
        .into_par_iter()
        .map(|k| log_aoi(&candidate(theta, &noise, cfg.sigma, k), worlds, &episodes))
        .collect();
    let scores = scores.into_iter().collect::<Result<Vec<_>, _>>()?;
    Ok(step(state, cfg, &noise, &scores))
}

/// Ends generation `state.generation + 1`, of perturbations `noise`, with every candidate's
/// `(fitness, slots)` in candidate order (played here, or by workers elsewhere): the
/// rank-weighted step by Adam.
pub fn step(
    state: &mut EsState,
    cfg: &EsConfig,
    noise: &[Vec<f64>],
    scores: &[(f64, u64)],
) -> Generation {
    let g = state.generation + 1;
    let candidate_log_aoi: Vec<f64> = scores.iter().map(|s| s.0).collect();
    let out = Generation {
        generation: g,
        mean_log_aoi: candidate_log_aoi.iter().sum::<f64>() / candidate_log_aoi.len().max(1) as f64,
        slots: scores.iter().map(|s| s.1).sum(),
        candidate_log_aoi,
    };
    let utility = centred_ranks(&out.candidate_log_aoi);
    let theta = &state.net.weights;
    let gradient = antithetic_gradient(theta, noise, &utility, cfg.sigma, cfg.weight_decay);
    adam_step(state, &gradient, cfg.learning_rate, g);
    state.generation = g;
    out
}

/// Adam at step `t` on the weights, by the one update every learner steps with, in `f64`:
/// the generalist's weights are few, and `f64` keeps a resumed search exact through JSON.
fn adam_step(state: &mut EsState, gradient: &[f64], lr: f64, t: u64) {
    let step = AdamStep::new(lr, t);
    let moments = state.adam_m.iter_mut().zip(state.adam_v.iter_mut());
    for ((w, &g), (m, v)) in state.net.weights.iter_mut().zip(gradient).zip(moments) {
        (*w, *m, *v) = step.update(*w, g, *m, *v);
    }
}
