//! A training's start: the trainer from a checkpoint (`--resume`, checked against the
//! environment, the algorithm, the episodes asked for and the scenario) or fresh from the
//! scenario's seed, with the memory it needs checked up front; its folder, new or the one it
//! resumes in; and the best validation score of the run being resumed.

use std::path::Path;

use ntnsim_agents::learned::checkpoint;
use ntnsim_agents::learned::config::Algorithm;
use ntnsim_agents::learned::maddpg::Trainer;
use ntnsim_agents::learned::replay::Replay;
use ntnsim_env::{Env, NetworkSize};

use super::records::{BestScore, read_best};
use super::{TrainError, TrainOptions};
use crate::output::{Claim, FolderKind, ResultFolder, remove_stale_temporaries};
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
        // Equal: no episode left, but the final checkpoint and the evaluation are made (a
        // training killed after its last episode is finished so).
        if loaded.meta.episode > opts.episodes {
            return Err(TrainError::Input(format!(
                "{}: already trained {} episodes, more than --episodes {}; give at least \
                 that many",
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
    if let Some(path) = &opts.init_actors {
        checkpoint::load(path)?.init_actors(&m)?;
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

/// The training folder: a new one (an existing one replaced only with `--force`), or, when
/// resuming, the folder of the training the checkpoint belongs to (or a new one). A resume
/// into a folder drops what the abandoned timeline wrote after the checkpoint's episode: later
/// checkpoints, a later best or final, and the finished training's outputs, made again at its
/// end.
pub(crate) fn folder(opts: &TrainOptions, start_episode: u64) -> Result<ResultFolder, TrainError> {
    let Some(checkpoint) = opts.resume.as_deref().filter(|_| !opts.force) else {
        return Ok(ResultFolder::create(
            &opts.out,
            FolderKind::Training,
            opts.force,
        )?);
    };
    let mut folder = match ResultFolder::claim(&opts.out, FolderKind::Training)? {
        Claim::New(folder) => return Ok(folder),
        Claim::Existing(folder) => folder,
    };
    let inside = |a: &Path, b: &Path| {
        let (Ok(a), Ok(b)) = (a.canonicalize(), b.canonicalize()) else {
            return false;
        };
        a.starts_with(b)
    };
    if !inside(checkpoint, &opts.out) {
        return Err(TrainError::Input(format!(
            "{}: not a checkpoint of the training in {}; resume a training in its own folder, or give a new --out",
            checkpoint.display(),
            opts.out.display()
        )));
    }
    remove_stale_temporaries(folder.root());
    drop_later(&mut folder, start_episode)?;
    Ok(folder)
}

/// Removes what a training wrote after episode `episode` (see [`folder`]).
fn drop_later(folder: &mut ResultFolder, episode: u64) -> Result<(), TrainError> {
    let root = folder.root().to_owned();
    let later = |dir: &Path| {
        checkpoint::read_meta(dir)
            .map(|m| m.episode > episode)
            .unwrap_or(false)
    };
    if read_best(&root).is_some_and(|b| b.episode > episode) || later(&root.join("best")) {
        folder.remove("best")?;
    }
    if later(&root.join("final")) {
        folder.remove("final")?;
    }
    if let Ok(entries) = std::fs::read_dir(root.join("checkpoints")) {
        let mut names: Vec<String> = entries
            .flatten()
            .map(|e| e.file_name().to_string_lossy().into_owned())
            .collect();
        names.sort();
        for name in names {
            let done = name
                .strip_prefix("episode-")
                .and_then(|n| n.parse::<u64>().ok());
            if done.is_some_and(|n| n > episode) {
                folder.remove(&format!("checkpoints/{name}"))?;
            }
        }
    }
    for finished in [
        "policy",
        "evaluation.json",
        "learning_curve.png",
        "learning_curve.svg",
    ] {
        folder.remove(finished)?;
    }
    Ok(())
}

/// The best validation score of the run being resumed (none for a new run).
pub(crate) fn best_so_far(opts: &TrainOptions, out: &Path) -> Option<BestScore> {
    opts.resume.as_ref()?;
    read_best(out)
}
