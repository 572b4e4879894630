//! `ntnsim train`: the files of a training run — per-episode records, checkpoints, the best
//! actors on validation seeds, the reward-curve plot against the baselines, and the final
//! evaluation. The training loop itself is `ntnsim_agents::learned::training`'s.

use std::path::{Path, PathBuf};
use std::time::Instant;

use indicatif::{ProgressBar, ProgressStyle};
use ntnsim_agents::baselines::{GreedyPolicy, RandomPolicy};
use ntnsim_agents::classical::IndexPolicy;
use ntnsim_agents::classical::index::IndexRule;
use ntnsim_agents::episode::run_episode;
use ntnsim_agents::learned::checkpoint::{self, CheckpointError};
use ntnsim_agents::learned::config::Algorithm;
use ntnsim_agents::learned::maddpg::Trainer;
use ntnsim_agents::learned::replay::Replay;
use ntnsim_agents::learned::training::{
    EpisodeOutcome, EpisodeRunner, HeldOutSeeds, TrainingError, current_policy, evaluate,
};
use ntnsim_models::world::{Env, EnvError, NetworkSize};
use serde::{Deserialize, Serialize};

use crate::curves::{Curve, plot_curves, read_rows};
use crate::output::{OutputError, csv_bytes, io_at, write_atomic};
use crate::scenario::Scenario;

/// How to train.
#[derive(Debug, Clone)]
pub struct TrainOptions {
    /// The algorithm.
    pub algorithm: Algorithm,
    /// Episodes to train (in all, counting those of a resumed checkpoint).
    pub episodes: u64,
    /// The output folder.
    pub out: PathBuf,
    /// Checkpoint every this many episodes (0: only at the end).
    pub checkpoint_every: u64,
    /// Continue from this checkpoint.
    pub resume: Option<PathBuf>,
    /// Episodes (seeds) for the final evaluation and the baselines' levels.
    pub eval_episodes: u64,
    /// Every this many episodes, score the actors (no noise) on validation seeds and keep the
    /// best so far in `best/` (0: never; the final policy is then the last one).
    pub select_every: u64,
    /// Validation episodes per score.
    pub select_episodes: u64,
    /// No progress bar.
    pub quiet: bool,
}

/// Errors of training.
#[derive(Debug, thiserror::Error)]
pub enum TrainError {
    /// Bad input: the scenario, the checkpoint, the folder.
    #[error("{0}")]
    Input(String),
    /// The environment refused.
    #[error(transparent)]
    Env(#[from] EnvError),
    /// A checkpoint could not be written or read.
    #[error(transparent)]
    Checkpoint(#[from] CheckpointError),
    /// Writing results failed.
    #[error(transparent)]
    Output(#[from] OutputError),
    /// A tensor operation failed.
    #[error("training failed: {0}")]
    Tensor(#[from] candle_core::Error),
}

impl From<TrainingError> for TrainError {
    fn from(e: TrainingError) -> TrainError {
        match e {
            TrainingError::Env(e) => TrainError::Env(e),
            TrainingError::Tensor(e) => TrainError::Tensor(e),
        }
    }
}

/// One row of `episodes.csv`.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct EpisodeRow {
    /// Episode number (from 1).
    pub episode: u64,
    /// Its seed.
    pub seed: u64,
    /// Slots played.
    pub slots: u64,
    /// Sum of the shared reward.
    pub reward: f64,
    /// Mean slot AoI.
    pub mean_slot_aoi: f64,
    /// Mean critic loss over the episode's updates.
    pub critic_loss: Option<f64>,
    /// Mean actor loss over the episode's updates.
    pub actor_loss: Option<f64>,
    /// Exploration noise during the episode.
    pub noise_std: f64,
    /// Updates so far.
    pub updates: u64,
    /// The actors' mean slot AoI on the validation seeds, when scored this episode.
    pub validation_mean_slot_aoi: Option<f64>,
    /// A search's generation: its candidates' mean slot AoI on the episode's seeds (the row's
    /// `mean_slot_aoi` is then the weights' own, before the generation's step).
    #[serde(default)]
    pub candidates_mean_slot_aoi: Option<f64>,
}

impl EpisodeRow {
    /// The row of episode `episode`, from its outcome and the world's statistics at its end.
    fn of(
        episode: u64,
        outcome: &EpisodeOutcome,
        stats: &ntnsim_models::world::WorldStats,
        updates: u64,
    ) -> EpisodeRow {
        EpisodeRow {
            episode,
            seed: outcome.seed,
            slots: stats.slots,
            reward: outcome.reward,
            mean_slot_aoi: stats.sum_mean_slot_aoi / stats.slots.max(1) as f64,
            critic_loss: outcome.critic_loss,
            actor_loss: outcome.actor_loss,
            noise_std: outcome.noise_std,
            updates,
            validation_mean_slot_aoi: None,
            candidates_mean_slot_aoi: None,
        }
    }
}

/// The best validation score so far of a run being resumed (`best/score.json`).
fn read_best(out: &Path) -> Option<(u64, f64)> {
    let text = std::fs::read_to_string(out.join("best").join("score.json")).ok()?;
    let v: serde_json::Value = serde_json::from_str(&text).ok()?;
    Some((
        v["episode"].as_u64()?,
        v["validation_mean_slot_aoi"].as_f64()?,
    ))
}

fn write_best(out: &Path, episode: u64, score: f64) -> Result<(), OutputError> {
    let value = serde_json::json!({ "episode": episode, "validation_mean_slot_aoi": score });
    let path = out.join("best").join("score.json");
    let mut text =
        serde_json::to_string_pretty(&value).map_err(|e| io_at(&path)(std::io::Error::other(e)))?;
    text.push('\n');
    write_atomic(&path, text.as_bytes())
}

/// The outcome of a training run (`evaluation.json`).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct TrainReport {
    /// The algorithm.
    pub algorithm: Algorithm,
    /// Episodes trained in all.
    pub episodes: u64,
    /// Mean slot AoI of the trained policy (no noise) over the evaluation seeds: the best on
    /// the validation seeds when selection is on, else the last.
    pub learned_mean_slot_aoi: f64,
    /// The folder of that policy, relative to the output folder (`best` or `final`).
    pub policy: String,
    /// The episode whose actors that policy holds.
    pub policy_episode: u64,
    /// The last actors' mean slot AoI on the evaluation seeds.
    pub last_mean_slot_aoi: f64,
    /// Greedy's, on the same seeds.
    pub greedy_mean_slot_aoi: f64,
    /// Random's, on the same seeds.
    pub random_mean_slot_aoi: f64,
    /// MaxAge's (the best classical scheduler on the paper scenario), on the same seeds;
    /// absent in older evaluations.
    #[serde(default)]
    pub max_age_mean_slot_aoi: Option<f64>,
    /// Greedy's on the validation seeds, the level selection scores are to be set beside.
    pub greedy_validation_mean_slot_aoi: Option<f64>,
    /// Environment steps per second of wall time (training only; not in any result file).
    #[serde(skip)]
    pub steps_per_sec: f64,
}

/// Trains on `scenario` as `opts` say.
pub fn train(scenario: &Scenario, opts: &TrainOptions) -> Result<TrainReport, TrainError> {
    let mut env = Env::new(scenario.world.clone())?;
    let digest = scenario.digest();
    let (mut m, start_episode) = start(scenario, opts, &env, &digest)?;
    std::fs::create_dir_all(&opts.out).map_err(io_at(&opts.out))?;
    crate::output::mark(&opts.out)?;
    // What was trained on, every default filled in: evaluating the policy later (as
    // `ntnsim reproduce` does) needs the same world.
    let scenario_path = opts.out.join("scenario.ron");
    write_atomic(&scenario_path, scenario.to_ron().as_bytes())?;
    let csv_path = opts.out.join("episodes.csv");
    let mut rows: Vec<EpisodeRow> = Vec::new();
    if opts.resume.is_some() && csv_path.exists() {
        // Keep the earlier episodes' rows of the run being resumed.
        rows = read_rows(&csv_path)?;
        rows.retain(|r| r.episode <= start_episode);
    }
    let bar = progress_bar(opts, start_episode);
    let mut runner = EpisodeRunner::new(&env, &scenario.learn);
    let mut best = best_so_far(opts)?;
    let wall = Instant::now();
    let mut steps = 0u64;
    for e in start_episode + 1..=opts.episodes {
        let (outcome, candidates) = match opts.algorithm {
            Algorithm::Search => search_generation(&mut m, &mut env, e, scenario)?,
            _ => (runner.run(&mut m, &mut env, e, scenario.seed)?, None),
        };
        steps += outcome.steps;
        let mut row = EpisodeRow::of(e, &outcome, env.world().stats(), m.updates);
        row.candidates_mean_slot_aoi = candidates;
        bar.set_message(format!(
            "reward {:.1}  AoI {:.2}  {:.0} steps/s",
            row.reward,
            row.mean_slot_aoi,
            steps as f64 / wall.elapsed().as_secs_f64().max(1e-9)
        ));
        if opts.select_every > 0 && e % opts.select_every == 0 && !outcome.demonstrated {
            let score = validate(&mut env, &m, scenario, opts)?;
            if best.is_none_or(|(_, b)| score < b) {
                checkpoint::save(&opts.out.join("best"), &m, &digest, e, scenario.seed)?;
                write_best(&opts.out, e, score)?;
                best = Some((e, score));
            }
            row.validation_mean_slot_aoi = Some(score);
        }
        bar.inc(1);
        rows.push(row);
        write_atomic(&csv_path, &csv_bytes(&rows, &csv_path)?)?;
        if opts.checkpoint_every > 0 && e % opts.checkpoint_every == 0 {
            let dir = opts.out.join("checkpoints").join(format!("episode-{e:05}"));
            checkpoint::save(&dir, &m, &digest, e, scenario.seed)?;
        }
    }
    bar.finish_and_clear();
    let steps_per_sec = steps as f64 / wall.elapsed().as_secs_f64().max(1e-9);
    let last_episode = opts.episodes.max(start_episode);
    checkpoint::save(
        &opts.out.join("final"),
        &m,
        &digest,
        last_episode,
        scenario.seed,
    )?;
    let mut report = finish(&mut env, m, best, last_episode, scenario, opts, &digest)?;
    report.steps_per_sec = steps_per_sec;
    plot_curves(
        &[Curve {
            label: report.algorithm.label().into(),
            rows,
            report: Some(report.clone()),
        }],
        &opts.out.join("learning_curve"),
    )?;
    Ok(report)
}

/// One generation of a search ("episode" `e`), then the weights it started from played on
/// its first seed in `env` (the row's AoI and the world's statistics); with the candidates'
/// mean AoI.
fn search_generation(
    m: &mut Trainer,
    env: &mut Env,
    e: u64,
    scenario: &Scenario,
) -> Result<(EpisodeOutcome, Option<f64>), TrainError> {
    let mut before = current_policy(m)?;
    let generation = m.search_generation(&scenario.world, e, scenario.seed)?;
    let seed = generation.seeds[0];
    let played = run_episode(env, &mut before, seed, |_, _| {})?;
    let outcome = EpisodeOutcome {
        seed,
        steps: generation.steps + played.slots,
        reward: played.total_reward,
        critic_loss: None,
        actor_loss: None,
        noise_std: m.config.search.sigma,
        demonstrated: false,
    };
    Ok((outcome, Some(generation.mean_aoi())))
}

/// The trainer and the episodes already done: a checkpoint's (`--resume`) or fresh ones.
fn start(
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

fn progress_bar(opts: &TrainOptions, start_episode: u64) -> ProgressBar {
    let bar = if opts.quiet {
        ProgressBar::hidden()
    } else {
        ProgressBar::new(opts.episodes)
    };
    bar.set_style(
        ProgressStyle::with_template("{bar:30} episode {pos}/{len}  eta {eta}  {msg}")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    bar.set_position(start_episode);
    bar
}

/// The best validation score of the run being resumed; a fresh run must not mistake an
/// older run's `best/` in the same folder for its own, and drops it.
fn best_so_far(opts: &TrainOptions) -> Result<Option<(u64, f64)>, TrainError> {
    if opts.resume.is_some() {
        return Ok(read_best(&opts.out));
    }
    let stale = opts.out.join("best");
    if stale.exists() {
        std::fs::remove_dir_all(&stale).map_err(io_at(&stale))?;
    }
    Ok(None)
}

/// The current actors' score on the validation seeds.
fn validate(
    env: &mut Env,
    m: &Trainer,
    scenario: &Scenario,
    opts: &TrainOptions,
) -> Result<f64, TrainError> {
    let mut policy = current_policy(m)?;
    let episodes = opts.select_episodes.max(1);
    Ok(evaluate(
        env,
        &mut policy,
        scenario.seed,
        HeldOutSeeds::Validation,
        episodes,
    )?)
}

/// The final evaluation on held-out seeds — the last actors, the selected ones (kept alone in
/// `policy/`), greedy and random — written to `evaluation.json`.
fn finish(
    env: &mut Env,
    m: Trainer,
    best: Option<(u64, f64)>,
    last_episode: u64,
    scenario: &Scenario,
    opts: &TrainOptions,
    digest: &str,
) -> Result<TrainReport, TrainError> {
    let n = opts.eval_episodes.max(1);
    let (seed, ev) = (scenario.seed, HeldOutSeeds::Evaluation);
    let last = evaluate(env, &mut current_policy(&m)?, seed, ev, n)?;
    // The selected actors (read once), their score, and them alone in `policy/`.
    let (learned, policy, policy_episode, selected) = match best {
        Some((episode, _)) => {
            let loaded = checkpoint::load(&opts.out.join("best"))?;
            let score = evaluate(env, &mut loaded.policy_for(env)?, seed, ev, n)?;
            (score, "best", episode, loaded.trainer()?)
        }
        None => (last, "final", last_episode, m),
    };
    checkpoint::save_contents(
        &opts.out.join("policy"),
        &selected,
        digest,
        policy_episode,
        seed,
        checkpoint::Contents::Actors,
    )?;
    let greedy = evaluate(env, &mut GreedyPolicy::default(), seed, ev, n)?;
    let greedy_validation = if opts.select_every > 0 {
        let k = opts.select_episodes.max(1);
        let validation = HeldOutSeeds::Validation;
        Some(evaluate(
            env,
            &mut GreedyPolicy::default(),
            seed,
            validation,
            k,
        )?)
    } else {
        None
    };
    let random = evaluate(env, &mut RandomPolicy::default(), seed, ev, n)?;
    let max_age = evaluate(env, &mut IndexPolicy::new(IndexRule::MaxAge), seed, ev, n)?;
    let report = TrainReport {
        algorithm: opts.algorithm,
        episodes: opts.episodes,
        learned_mean_slot_aoi: learned,
        policy: policy.into(),
        policy_episode,
        last_mean_slot_aoi: last,
        greedy_mean_slot_aoi: greedy,
        random_mean_slot_aoi: random,
        max_age_mean_slot_aoi: Some(max_age),
        greedy_validation_mean_slot_aoi: greedy_validation,
        steps_per_sec: 0.0,
    };
    let mut text =
        serde_json::to_string_pretty(&report).map_err(|e| TrainError::Input(e.to_string()))?;
    text.push('\n');
    write_atomic(&opts.out.join("evaluation.json"), text.as_bytes())?;
    Ok(report)
}
