//! Evolution strategies over the actors' weights ([`Algorithm::Search`], Salimans et al.
//! 2017, "Evolution Strategies as a Scalable Alternative to Reinforcement Learning"): the
//! reference trainer that needs no critic and no gradient through the environment, so it
//! separates "the architecture can express a better policy" from "a gradient method finds
//! it", and works with [`super::config::Decoding::Ranked`]'s non-differentiable plan.
//!
//! One generation, for weights `θ` (every actor's variables, in agent then variable order):
//! 1. draw `P` perturbations `ε_k ~ N(0, I)` from the `"exploration"` stream;
//! 2. play `θ + σε_k` and `θ − σε_k` on the same `E` training seeds (common random numbers:
//!    the candidates differ by their weights alone) and score each by its mean slot AoI;
//! 3. rank the `2P` scores (lowest AoI best) into centred utilities `u ∈ [−½, ½]`, and
//!    estimate the ascent direction `g = Σ_k (u⁺_k − u⁻_k) ε_k / (2Pσ)`;
//! 4. step `θ` by Adam on `−g + λθ` (weight decay `λ`), the actors' own optimisers
//!    (`evolution` holds step 3's ranks and the gradient, shared with the generalist's
//!    search; `adam::AdamStep` the update).
//!
//! Candidates play in parallel on rayon, each in its own environment; their scores are
//! collected in candidate order and every sum runs in a fixed order, so a generation is the
//! same bits at any thread count. The state (weights, Adam moments, the stream's position) is
//! what a checkpoint saves, so `--resume` continues bit for bit (ES keeps no replay buffer).

use candle_core::{Result, Tensor, backprop::GradStore};
use ntnsim_engine::SeedPlan;
use ntnsim_env::Env;
use ntnsim_models::world::WorldConfig;
use rand_distr::{Distribution, StandardNormal};
use rayon::prelude::*;

use super::config::Algorithm;
use super::evolution::{antithetic_gradient, centred_ranks};
use super::maddpg::Trainer;
use super::policy::LearnedPolicy;
use super::training::TrainingError;
use crate::episode::run_episode;

/// What one generation did.
#[derive(Debug, Clone, PartialEq)]
pub struct GenerationOutcome {
    /// The training seeds every candidate played.
    pub seeds: Vec<u64>,
    /// Mean slot AoI of each candidate (`θ + σε_k` at `2k`, `θ − σε_k` at `2k + 1`).
    pub candidate_aoi: Vec<f64>,
    /// Environment steps played, every candidate's.
    pub steps: u64,
}

impl GenerationOutcome {
    /// The candidates' mean AoI.
    pub fn mean_aoi(&self) -> f64 {
        self.candidate_aoi.iter().sum::<f64>() / self.candidate_aoi.len().max(1) as f64
    }
}

impl Trainer {
    /// The current weights, every actor's variables concatenated.
    pub fn actor_weights(&self) -> Result<Vec<f32>> {
        let mut out = Vec::new();
        for l in &self.learners {
            out.extend(l.actor.flat_values()?);
        }
        Ok(out)
    }

    /// The actors with weights `theta` (laid out as [`Trainer::actor_weights`]) as a policy.
    fn candidate(&self, theta: &[f32]) -> Result<LearnedPolicy> {
        let mut at = 0;
        let mut actors = Vec::with_capacity(self.learners.len());
        for l in &self.learners {
            let net = l.actor.duplicate()?;
            let n = net.parameter_count();
            net.set_flat_values(&theta[at..at + n])?;
            at += n;
            actors.push(net);
        }
        Ok(LearnedPolicy::new(
            actors,
            Algorithm::Search,
            None,
            self.config.decoding,
        ))
    }

    /// One generation of evolution strategies (generation `generation`, from 1, of a run of
    /// master seed `master_seed`) in worlds of `world`.
    pub fn search_generation(
        &mut self,
        world: &WorldConfig,
        generation: u64,
        master_seed: u64,
    ) -> std::result::Result<GenerationOutcome, TrainingError> {
        let cfg = self.config.search.clone();
        let theta = self.actor_weights()?;
        let pairs = cfg.population.max(1);
        let noise: Vec<Vec<f32>> = (0..pairs)
            .map(|_| {
                (0..theta.len())
                    .map(|_| StandardNormal.sample(&mut self.noise_rng))
                    .collect()
            })
            .collect();
        let per_generation = cfg.episodes.max(1);
        let plan = SeedPlan::new(master_seed);
        let seeds: Vec<u64> = (0..per_generation)
            .map(|j| plan.generation_episode(generation, per_generation, j))
            .collect();
        let sigma = cfg.sigma as f32;
        let this = &*self;
        let scores: Vec<std::result::Result<(f64, u64), TrainingError>> = (0..2 * pairs)
            .into_par_iter()
            .map(|k| {
                let sign = if k % 2 == 0 { sigma } else { -sigma };
                let w: Vec<f32> = theta
                    .iter()
                    .zip(&noise[k / 2])
                    .map(|(t, e)| t + sign * e)
                    .collect();
                let mut policy = this.candidate(&w)?;
                let mut env = Env::new(world.clone())?;
                let (mut sum, mut steps) = (0.0, 0);
                for &seed in &seeds {
                    let r = run_episode(&mut env, &mut policy, seed, |_, _| {})?;
                    sum += r.mean_slot_aoi;
                    steps += r.slots;
                }
                Ok((sum / seeds.len() as f64, steps))
            })
            .collect();
        let mut outcome = GenerationOutcome {
            seeds,
            candidate_aoi: Vec::with_capacity(2 * pairs),
            steps: 0,
        };
        for s in scores {
            let (aoi, steps) = s?;
            outcome.candidate_aoi.push(aoi);
            outcome.steps += steps;
        }
        self.step_along(&theta, &noise, &centred_ranks(&outcome.candidate_aoi))?;
        self.updates += 1;
        Ok(outcome)
    }

    /// Adam on every actor with the gradient `−g + λθ`, `g` the rank-weighted perturbations.
    fn step_along(&mut self, theta: &[f32], noise: &[Vec<f32>], utility: &[f64]) -> Result<()> {
        let cfg = &self.config.search;
        let gradient = antithetic_gradient(theta, noise, utility, cfg.sigma, cfg.weight_decay);
        let mut at = 0;
        for l in &mut self.learners {
            let vars = l.actor.vars();
            let mut grads = GradStore::default();
            for v in &vars {
                let t = v.as_tensor();
                let n = t.elem_count();
                let g: Vec<f32> = gradient[at..at + n].iter().map(|&x| x as f32).collect();
                grads.insert(t, Tensor::from_vec(g, t.shape(), t.device())?);
                at += n;
            }
            l.actor_opt.step(&vars, &grads)?;
        }
        Ok(())
    }
}
