//! A training's start: the trainer from a checkpoint (`--resume`, checked against the
//! environment, the algorithm, the episodes asked for and the scenario) or fresh from the
//! scenario's seed, with the memory it needs checked up front; and the best validation score
//! of the run being resumed.

use ntnsim_agents::learned::checkpoint;
use ntnsim_agents::learned::config::Algorithm;
use ntnsim_agents::learned::maddpg::Trainer;
use ntnsim_agents::learned::replay::Replay;
use ntnsim_models::world::{Env, NetworkSize};

use super::records::{BestScore, read_best};
use super::{TrainError, TrainOptions};
use crate::output::io_at;
use crate::scenario::Scenario;

/// The trainer and the episodes already done: a checkpoint's (`--resume`) or fresh ones.
pub(crate) fn start(
    scenario: &Scenario,
    opts: &TrainOptions,
    env: &Env,
    digest: &str,
) -> Result<(Trainer, u64), TrainError> {
    if let Some(path) = &opts.resume {
        let loaded = checkpoint::load(path)?;
        loaded.check_agents(env.agents())?;
        if loaded.meta.algorithm != opts.algorithm {
            return Err(TrainError::Input(format!(
                "{}: trained with {:?}, not {:?}; resume with --algo {}",
                path.display(),
                loaded.meta.algorithm,
                opts.algorithm,
                format!("{:?}", loaded.meta.algorithm).to_lowercase()
            )));
        }
        if loaded.meta.episode >= opts.episodes {
            return Err(TrainError::Input(format!(
                "{}: already trained {} episodes, so --episodes {} leaves nothing to do; \
                 give more episodes than that",
                path.display(),
                loaded.meta.episode,
                opts.episodes
            )));
        }
        if loaded.meta.scenario_digest != digest {
            return Err(TrainError::Input(format!(
                "{}: trained on scenario {}, not this one ({digest})",
                path.display(),
                loaded.meta.scenario_digest
            )));
        }
        return Ok((loaded.trainer()?, loaded.meta.episode));
    }
    let obs_sizes: Vec<usize> = env.agents().iter().map(|a| a.observation_size).collect();
    let act_sizes: Vec<usize> = env.agents().iter().map(|a| a.action_size).collect();
    let learn = &scenario.learn;
    let guided = learn.guide.is_some();
    let needed = Replay::bytes_for(learn.buffer, &obs_sizes, &act_sizes, guided);
    let limit = crate::memory::limit_bytes();
    if needed > limit && opts.algorithm != Algorithm::Search {
        return Err(TrainError::Input(format!(
            "learn.buffer: {} transitions of these agents need {} MiB up front, more than the \
             {} MiB this machine has; lower learn.buffer",
            learn.buffer,
            needed >> 20,
            limit >> 20
        )));
    }
    let m = Trainer::for_size(
        opts.algorithm,
        scenario.learn.clone(),
        Some(NetworkSize::of(&scenario.world)),
        &obs_sizes,
        &act_sizes,
        scenario.seed,
    )?;
    if opts.algorithm == Algorithm::Search {
        check_search_memory(&m, limit)?;
    }
    Ok((m, 0))
}

/// A search holds one perturbation of every actor weight per pair, and each candidate a copy
/// of the weights while it plays: refused up front when that exceeds the machine's memory.
fn check_search_memory(m: &Trainer, limit: u128) -> Result<(), TrainError> {
    let weights: usize = m.learners.iter().map(|l| l.actor.parameter_count()).sum();
    let pairs = m.config.search.population;
    // Perturbations (pairs), the candidates' weights (2 per pair, in flight at once at most)
    // and their networks: f32 each.
    let needed = 4 * weights as u128 * (3 * pairs as u128 + 1);
    if needed > limit {
        return Err(TrainError::Input(format!(
            "learn.search.population: {pairs} pairs of {weights} actor weights need {} MiB, \
             more than the {} MiB this machine has; lower learn.search.population or the \
             networks' sizes",
            needed >> 20,
            limit >> 20
        )));
    }
    Ok(())
}

/// The best validation score of the run being resumed; a fresh run must not mistake an
/// older run's `best/` in the same folder for its own, and drops it.
pub(crate) fn best_so_far(opts: &TrainOptions) -> Result<Option<BestScore>, TrainError> {
    if opts.resume.is_some() {
        return Ok(read_best(&opts.out));
    }
    let stale = opts.out.join("best");
    if stale.exists() {
        std::fs::remove_dir_all(&stale).map_err(io_at(&stale))?;
    }
    Ok(None)
}
