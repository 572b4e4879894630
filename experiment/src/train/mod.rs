//! `ntnsim train`: the files of a training run — per-episode records, checkpoints, the best
//! actors on validation seeds, the reward-curve plot against the baselines, and the final
//! evaluation. The training loop itself is `ntnsim_agents::learned::training`'s.
//!
//! | what | module |
//! |---|---|
//! | the run: episode after episode, its files as it goes | this one |
//! | the trainer from a checkpoint or fresh, memory checked | `setup` |
//! | validation scores and the final evaluation | `evaluation` |
//! | `episodes.csv`, `evaluation.json`, `best/score.json`, curves read back | `records` |
//! | the learning-curve chart | `curves` |

pub mod curves;
mod evaluation;
pub mod records;
mod setup;

use std::path::PathBuf;
use std::time::Instant;

use ntnsim_agents::episode::run_episode;
use ntnsim_agents::learned::checkpoint::{self, CheckpointError};
use ntnsim_agents::learned::config::Algorithm;
use ntnsim_agents::learned::maddpg::Trainer;
use ntnsim_agents::learned::training::{
    EpisodeOutcome, EpisodeRunner, TrainingError, current_policy,
};
use ntnsim_env::{Env, EnvError};

pub use curves::plot_curves;
pub use records::{BestScore, Curve, EpisodeRow, TrainReport, read_curve, read_rows};

use crate::output::{OutputError, csv_bytes, write_atomic};
use crate::progress::Progress;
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
    /// Start a new training's actors (and target actors) from this policy or checkpoint's
    /// actors instead of random weights (critics stay fresh).
    pub init_actors: Option<PathBuf>,
    /// Episodes (seeds) for the final evaluation and the baselines' levels.
    pub eval_episodes: u64,
    /// Every this many episodes, score the actors (no noise) on validation seeds and keep the
    /// best so far in `best/` (0: never; the final policy is then the last one).
    pub select_every: u64,
    /// Validation episodes per score.
    pub select_episodes: u64,
    /// Replace an existing folder (ntnsim's only) instead of refusing it, or of resuming in it.
    pub force: bool,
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

/// Trains on `scenario` as `opts` say, reporting each episode to `progress`.
pub fn train(
    scenario: &Scenario,
    opts: &TrainOptions,
    progress: &dyn Progress,
) -> Result<TrainReport, TrainError> {
    let mut env = Env::new(scenario.world.clone())?;
    let digest = scenario.digest();
    let (mut m, start_episode) = setup::start(scenario, opts, &env, &digest)?;
    let mut folder = setup::folder(opts, start_episode)?;
    // What was trained on, every default filled in: evaluating the policy later (as
    // `ntnsim reproduce` does) needs the same world.
    folder.write("scenario.ron", scenario.to_ron().as_bytes())?;
    if let (Some(path), 0) = (&opts.init_actors, start_episode) {
        let line = format!("the actors started from {}\n", path.display());
        folder.write("initial-actors.txt", line.as_bytes())?;
    }
    let csv_path = folder.file("episodes.csv")?;
    // A resumed run keeps the earlier episodes' rows.
    let mut rows = match opts.resume {
        Some(_) => records::rows_up_to(&csv_path, start_episode)?,
        None => Vec::new(),
    };
    progress.start(opts.episodes, start_episode);
    let mut runner = EpisodeRunner::new(&env, &scenario.learn);
    let mut best = setup::best_so_far(opts, &opts.out);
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
        progress.message(&format!(
            "reward {:.1}  AoI {:.2}  {:.0} steps/s",
            row.reward,
            row.mean_slot_aoi,
            steps as f64 / wall.elapsed().as_secs_f64().max(1e-9)
        ));
        if opts.select_every > 0 && e % opts.select_every == 0 && !outcome.demonstrated {
            let score = evaluation::validate(&mut env, &m, scenario, opts)?;
            if best.is_none_or(|b: BestScore| score < b.validation_mean_slot_aoi) {
                checkpoint::save(&opts.out.join("best"), &m, &digest, e, scenario.seed)?;
                let new_best = BestScore {
                    episode: e,
                    validation_mean_slot_aoi: score,
                };
                records::write_best(&mut folder, new_best)?;
                best = Some(new_best);
            }
            row.validation_mean_slot_aoi = Some(score);
        }
        progress.advance(1);
        rows.push(row);
        write_atomic(&csv_path, &csv_bytes(&rows, &csv_path)?)?;
        if opts.checkpoint_every > 0 && e % opts.checkpoint_every == 0 {
            let dir = opts.out.join("checkpoints").join(format!("episode-{e:05}"));
            checkpoint::save(&dir, &m, &digest, e, scenario.seed)?;
        }
    }
    progress.finish();
    let steps_per_sec = steps as f64 / wall.elapsed().as_secs_f64().max(1e-9);
    let last_episode = opts.episodes.max(start_episode);
    let done = evaluation::Done {
        best,
        last_episode,
        digest: &digest,
    };
    let mut report = evaluation::finish(&mut env, m, &done, scenario, opts, &mut folder)?;
    report.steps_per_sec = steps_per_sec;
    let curve = Curve {
        label: report.algorithm.label().into(),
        rows,
        report: Some(report.clone()),
    };
    curves::save_curves(&[curve], &mut folder, "learning_curve")?;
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
