//! `ntnsim train`: MADDPG or P2P-VFRL on a scenario, with per-episode records, checkpoints,
//! the reward-curve plot against the baselines, and a final evaluation.

use std::path::{Path, PathBuf};
use std::time::Instant;

use indicatif::{ProgressBar, ProgressStyle};
use ntnsim_agents::action_buffers;
use ntnsim_agents::baselines::{GreedyPolicy, RandomPolicy};
use ntnsim_agents::episode::run_episode;
use ntnsim_agents::learned::checkpoint::{self, CheckpointError, LearnedPolicy};
use ntnsim_agents::learned::maddpg::{Algorithm, Maddpg, Transition};
use ntnsim_agents::learned::priority::PriorityComposer;
use ntnsim_engine::derive_seed;
use ntnsim_models::world::{Env, EnvError};
use serde::{Deserialize, Serialize};

use crate::output::{OutputError, csv_bytes, io_at, write_atomic};
use crate::plot::{Chart, PALETTE, Series, range, save};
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
    /// Greedy's on the validation seeds, the level selection scores are to be set beside.
    pub greedy_validation_mean_slot_aoi: Option<f64>,
    /// Environment steps per second of wall time (training only; not in any result file).
    #[serde(skip)]
    pub steps_per_sec: f64,
}

/// Seeds of the final evaluation and of validation (for selection) are apart from the
/// training seeds and from each other: index offsets 2^40 and 2^41.
#[derive(Debug, Clone, Copy)]
enum Seeds {
    Evaluation,
    Validation,
}

fn held_out_seed(scenario: &Scenario, seeds: Seeds, k: u64) -> u64 {
    let offset = match seeds {
        Seeds::Evaluation => 1 << 40,
        Seeds::Validation => 1 << 41,
    };
    derive_seed(scenario.seed, offset + k)
}

fn evaluate(
    env: &mut Env,
    policy: &mut dyn ntnsim_agents::Policy,
    scenario: &Scenario,
    seeds: Seeds,
    n: u64,
) -> Result<f64, EnvError> {
    let mut sum = 0.0;
    for k in 0..n {
        let seed = held_out_seed(scenario, seeds, k);
        sum += run_episode(env, policy, seed, |_, _| {})?.mean_slot_aoi;
    }
    Ok(sum / n.max(1) as f64)
}

/// The trainer's current actors as a policy (no noise).
fn current_policy(m: &Maddpg) -> Result<LearnedPolicy, candle_core::Error> {
    let actors = m
        .learners
        .iter()
        .map(|l| l.actor.duplicate())
        .collect::<Result<Vec<_>, _>>()?;
    Ok(LearnedPolicy::new(
        actors,
        m.algorithm,
        m.config.guide.as_ref(),
    ))
}

/// Trains on `scenario` as `opts` say.
pub fn train(scenario: &Scenario, opts: &TrainOptions) -> Result<TrainReport, TrainError> {
    let mut env = Env::new(scenario.world.clone())?;
    let obs_sizes: Vec<usize> = env.agents().iter().map(|a| a.observation_size).collect();
    let act_sizes: Vec<usize> = env.agents().iter().map(|a| a.action_size).collect();
    let digest = scenario.digest();
    let (mut m, start_episode) = match &opts.resume {
        Some(path) => {
            let loaded = checkpoint::load(path)?;
            loaded.check_agents(env.agents())?;
            if loaded.meta.scenario_digest != digest {
                return Err(TrainError::Input(format!(
                    "{}: trained on scenario {}, not this one ({digest})",
                    path.display(),
                    loaded.meta.scenario_digest
                )));
            }
            (loaded.trainer()?, loaded.meta.episode)
        }
        None => (
            Maddpg::new(
                opts.algorithm,
                scenario.learn.clone(),
                &obs_sizes,
                &act_sizes,
                scenario.seed,
            )?,
            0,
        ),
    };
    std::fs::create_dir_all(&opts.out).map_err(io_at(&opts.out))?;
    let mut rows: Vec<EpisodeRow> = Vec::new();
    let csv_path = opts.out.join("episodes.csv");
    if opts.resume.is_some() && csv_path.exists() {
        // Keep the earlier episodes' rows of the run being resumed.
        rows = read_rows(&csv_path)?;
        rows.retain(|r| r.episode <= start_episode);
    }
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
    let mut actions = action_buffers(&env);
    let mut demo_actions = action_buffers(&env);
    let mut next_demo_actions = action_buffers(&env);
    let guide = scenario.learn.guide.clone();
    // A priority guide composes the actors' corrections with greedy itself; the others store
    // the demonstrator's own actions beside the agents'.
    let mut composer = PriorityComposer::of(guide.as_ref());
    let mut played = action_buffers(&env);
    let mut demo = guide
        .as_ref()
        .filter(|_| composer.is_none())
        .map(|g| g.demonstrator.policy());
    // A fresh run must not mistake an older run's `best/` in the same folder for its own.
    let mut best = if opts.resume.is_some() {
        read_best(&opts.out)
    } else {
        let stale = opts.out.join("best");
        if stale.exists() {
            std::fs::remove_dir_all(&stale).map_err(io_at(&stale))?;
        }
        None
    };
    let wall = Instant::now();
    let mut steps = 0u64;
    for e in start_episode + 1..=opts.episodes {
        let seed = derive_seed(scenario.seed, e);
        env.reset(seed)?;
        let demo_plays = guide.as_ref().is_some_and(|g| e <= g.demo_episodes);
        if let Some(d) = demo.as_mut() {
            d.reset(seed);
        }
        if let Some(c) = composer.as_mut() {
            c.reset(seed);
        }
        let mut obs: Vec<Vec<f32>> = env.observations().to_vec();
        let (mut reward, mut critic, mut actor, mut n_updates) = (0.0, 0.0, 0.0, 0u64);
        let noise_std = m.noise_std;
        if let Some(d) = demo.as_mut() {
            d.act(&env, &mut demo_actions);
        }
        while !env.is_done() {
            if demo_plays {
                m.explore_demo(&demo_actions, &mut actions);
            } else {
                m.explore(
                    &obs,
                    demo.is_some().then_some(&demo_actions[..]),
                    &mut actions,
                )?;
            }
            let step = match composer.as_mut() {
                Some(c) => {
                    c.compose(&env, &actions, &mut played);
                    env.step(&played)?
                }
                None => env.step(&actions)?,
            };
            steps += 1;
            let r = step.rewards[0];
            reward += f64::from(r);
            let next = env.observations();
            if let Some(d) = demo.as_mut() {
                if env.is_done() {
                    next_demo_actions.clone_from_slice(&demo_actions);
                } else {
                    d.act(&env, &mut next_demo_actions);
                }
            }
            m.remember(&Transition {
                obs: &obs,
                actions: &actions,
                guide: demo.is_some().then_some(&demo_actions[..]),
                next_guide: demo.is_some().then_some(&next_demo_actions[..]),
                reward: r,
                next_obs: next,
                done: step.terminated || step.truncated,
            });
            obs.clone_from_slice(next);
            std::mem::swap(&mut demo_actions, &mut next_demo_actions);
            // The actors learn once the demonstrator has handed over to them.
            let losses = if demo_plays {
                m.update_critics()?
            } else {
                m.update()?
            };
            if let Some(l) = losses {
                critic += l.critic;
                actor += l.actor;
                n_updates += 1;
            }
        }
        m.end_episode();
        if let Some(g) = guide.as_ref().filter(|g| g.demo_episodes == e) {
            for _ in 0..g.pretrain_updates {
                m.update_critics()?;
            }
        }
        let stats = env.world().stats();
        let mut row = EpisodeRow {
            episode: e,
            seed,
            slots: stats.slots,
            reward,
            mean_slot_aoi: stats.sum_mean_slot_aoi / stats.slots.max(1) as f64,
            critic_loss: (n_updates > 0).then(|| critic / n_updates as f64),
            actor_loss: (n_updates > 0).then(|| actor / n_updates as f64),
            noise_std,
            updates: m.updates,
            validation_mean_slot_aoi: None,
        };
        bar.set_message(format!(
            "reward {:.1}  AoI {:.2}  {:.0} steps/s",
            row.reward,
            row.mean_slot_aoi,
            steps as f64 / wall.elapsed().as_secs_f64().max(1e-9)
        ));
        if opts.select_every > 0 && e % opts.select_every == 0 && !demo_plays {
            let score = evaluate(
                &mut env,
                &mut current_policy(&m)?,
                scenario,
                Seeds::Validation,
                opts.select_episodes.max(1),
            )?;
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
            checkpoint::save(
                &opts.out.join("checkpoints").join(format!("episode-{e:05}")),
                &m,
                &digest,
                e,
                scenario.seed,
            )?;
        }
    }
    bar.finish_and_clear();
    let steps_per_sec = steps as f64 / wall.elapsed().as_secs_f64().max(1e-9);
    let final_dir = opts.out.join("final");
    checkpoint::save(
        &final_dir,
        &m,
        &digest,
        opts.episodes.max(start_episode),
        scenario.seed,
    )?;
    let n = opts.eval_episodes.max(1);
    let ev = Seeds::Evaluation;
    let last = evaluate(&mut env, &mut current_policy(&m)?, scenario, ev, n)?;
    // The selected actors (read once), their score, and them alone in `policy/`.
    let (learned, policy, policy_episode, selected) = match best {
        Some((episode, _)) => {
            let loaded = checkpoint::load(&opts.out.join("best"))?;
            let score = evaluate(&mut env, &mut loaded.policy()?, scenario, ev, n)?;
            (score, "best", episode, loaded.trainer()?)
        }
        None => (last, "final", opts.episodes.max(start_episode), m),
    };
    checkpoint::save_contents(
        &opts.out.join("policy"),
        &selected,
        &digest,
        policy_episode,
        scenario.seed,
        checkpoint::Contents::Actors,
    )?;
    let greedy = evaluate(&mut env, &mut GreedyPolicy::default(), scenario, ev, n)?;
    let greedy_validation = if opts.select_every > 0 {
        let mut g = GreedyPolicy::default();
        let k = opts.select_episodes.max(1);
        Some(evaluate(&mut env, &mut g, scenario, Seeds::Validation, k)?)
    } else {
        None
    };
    let random = evaluate(&mut env, &mut RandomPolicy::default(), scenario, ev, n)?;
    let report = TrainReport {
        algorithm: opts.algorithm,
        episodes: opts.episodes,
        learned_mean_slot_aoi: learned,
        policy: policy.into(),
        policy_episode,
        last_mean_slot_aoi: last,
        greedy_mean_slot_aoi: greedy,
        random_mean_slot_aoi: random,
        greedy_validation_mean_slot_aoi: greedy_validation,
        steps_per_sec,
    };
    let mut text =
        serde_json::to_string_pretty(&report).map_err(|e| TrainError::Input(e.to_string()))?;
    text.push('\n');
    write_atomic(&opts.out.join("evaluation.json"), text.as_bytes())?;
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

/// Reads an `episodes.csv`.
pub fn read_rows(path: &Path) -> Result<Vec<EpisodeRow>, OutputError> {
    let csv_error = |source| OutputError::Csv {
        path: path.to_owned(),
        source,
    };
    let mut reader = csv::Reader::from_path(path).map_err(csv_error)?;
    reader
        .deserialize()
        .collect::<Result<Vec<EpisodeRow>, _>>()
        .map_err(csv_error)
}

/// One training run's curve.
#[derive(Debug, Clone)]
pub struct Curve {
    /// Its legend label.
    pub label: String,
    /// Its episodes.
    pub rows: Vec<EpisodeRow>,
    /// Its evaluation (none while the training runs: `evaluation.json` comes at the end).
    pub report: Option<TrainReport>,
}

/// Reads a training folder's curve (`episodes.csv`, and `evaluation.json` once written).
pub fn read_curve(folder: &Path) -> Result<Curve, OutputError> {
    let rows = read_rows(&folder.join("episodes.csv"))?;
    let path = folder.join("evaluation.json");
    let report = match std::fs::read_to_string(&path) {
        Ok(text) => {
            Some(
                serde_json::from_str::<TrainReport>(&text).map_err(|e| OutputError::Plot {
                    path: path.clone(),
                    message: format!("not an evaluation.json of `ntnsim train`: {e}"),
                })?,
            )
        }
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => None,
        Err(e) => return Err(io_at(&path)(e)),
    };
    let name = folder
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let label = match &report {
        Some(r) => format!("{} ({name})", r.algorithm.label()),
        None => format!("{name} (in progress)"),
    };
    Ok(Curve {
        label,
        rows,
        report,
    })
}

/// Episodes in the moving mean of the learning curves.
const SMOOTHING_EPISODES: usize = 10;

/// The paper's reward figure: each run's mean slot AoI per episode (a moving mean over
/// [`SMOOTHING_EPISODES`]), each trained policy's evaluated level, and the baselines' levels
/// (those of the first evaluated run's seeds), into `stem`.png/.svg.
pub fn plot_curves(curves: &[Curve], stem: &Path) -> Result<(), OutputError> {
    let mut series = Vec::new();
    let mut ys = Vec::new();
    let episodes = curves
        .iter()
        .flat_map(|c| c.rows.iter().map(|r| r.episode as f64));
    let (x0, x1) = range(episodes);
    let level = |y: f64, label: String, color, width| Series {
        label,
        points: vec![(x0, y), (x1, y)],
        color,
        width,
        error_bars: vec![],
    };
    // Red and green are the baselines'; each run has one other colour for its curve and,
    // thinner, its trained policy's level.
    let run_colors = [0, 3, 4, 5, 6, 7];
    for (k, c) in curves.iter().enumerate() {
        let color = PALETTE[run_colors[k % run_colors.len()]];
        let aoi: Vec<f64> = c.rows.iter().map(|r| r.mean_slot_aoi).collect();
        let points: Vec<(f64, f64)> = c
            .rows
            .iter()
            .enumerate()
            .map(|(i, r)| {
                let from = (i + 1).saturating_sub(SMOOTHING_EPISODES);
                let window = &aoi[from..=i];
                (
                    r.episode as f64,
                    window.iter().sum::<f64>() / window.len() as f64,
                )
            })
            .collect();
        ys.extend(points.iter().map(|p| p.1));
        series.push(Series {
            label: format!("{} training ({SMOOTHING_EPISODES}-episode mean)", c.label),
            points,
            color,
            width: 2,
            error_bars: vec![],
        });
        // The selection's scores, on the validation seeds (comparable with one another and
        // with greedy's validation level, unlike the training episodes' own seeds).
        let validation: Vec<(f64, f64)> = c
            .rows
            .iter()
            .filter_map(|r| Some((r.episode as f64, r.validation_mean_slot_aoi?)))
            .collect();
        if !validation.is_empty() {
            ys.extend(validation.iter().map(|p| p.1));
            series.push(Series {
                label: format!("{} validation", c.label),
                points: validation,
                color,
                width: 1,
                error_bars: vec![],
            });
        }
        if let Some(r) = &c.report {
            ys.push(r.learned_mean_slot_aoi);
            series.push(level(
                r.learned_mean_slot_aoi,
                format!("{} trained policy (evaluation)", c.label),
                color,
                1,
            ));
        }
    }
    if let Some(r) = curves.iter().find_map(|c| c.report.as_ref()) {
        ys.extend([r.greedy_mean_slot_aoi, r.random_mean_slot_aoi]);
        series.push(level(
            r.greedy_mean_slot_aoi,
            "greedy".into(),
            PALETTE[2],
            2,
        ));
        series.push(level(
            r.random_mean_slot_aoi,
            "random".into(),
            PALETTE[1],
            2,
        ));
        if let Some(v) = r.greedy_validation_mean_slot_aoi {
            ys.push(v);
            series.push(level(v, "greedy (validation)".into(), PALETTE[2], 1));
        }
    }
    let (lo, hi) = range(ys.into_iter());
    let chart = Chart {
        title: "Learning curves".into(),
        x_label: "episode".into(),
        y_label: "mean slot AoI (slots)".into(),
        x_range: (x0, x1),
        y_range: ((lo - 0.05 * (hi - lo)).max(0.0), hi + 0.05 * (hi - lo)),
        series,
        square: false,
    };
    save(&chart, stem)
}
