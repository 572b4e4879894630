//! The files of a training folder, written and read back typed: `episodes.csv` (one
//! [`EpisodeRow`] per episode), `evaluation.json` (the [`TrainReport`]), `best/score.json`
//! (the best validation score so far), and a training's learning [`Curve`] read from them.

use std::path::Path;

use ntnsim_agents::learned::config::Algorithm;
use ntnsim_agents::learned::training::EpisodeOutcome;
use serde::{Deserialize, Serialize};

use crate::output::{OutputError, ResultFolder, io_at};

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
    pub(crate) fn of(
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
            mean_slot_aoi: stats.mean_slot_aoi(),
            critic_loss: outcome.critic_loss,
            actor_loss: outcome.actor_loss,
            noise_std: outcome.noise_std,
            updates,
            validation_mean_slot_aoi: None,
            candidates_mean_slot_aoi: None,
        }
    }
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

/// The best validation score so far (`best/score.json`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BestScore {
    /// The episode whose actors `best/` holds.
    pub episode: u64,
    /// Their mean slot AoI on the validation seeds.
    pub validation_mean_slot_aoi: f64,
}

/// The best validation score so far of a run being resumed, if its `best/score.json` reads.
pub(crate) fn read_best(out: &Path) -> Option<BestScore> {
    let text = std::fs::read_to_string(out.join("best").join("score.json")).ok()?;
    serde_json::from_str(&text).ok()
}

/// Writes `best/score.json`.
pub(crate) fn write_best(folder: &mut ResultFolder, best: BestScore) -> Result<(), OutputError> {
    let mut text = serde_json::to_string_pretty(&best)
        .map_err(|e| io_at(folder.root())(std::io::Error::other(e)))?;
    text.push('\n');
    folder.write("best/score.json", text.as_bytes())
}

/// The rows of episodes up to `episode` of an `episodes.csv`, if there is one.
pub(crate) fn rows_up_to(path: &Path, episode: u64) -> Result<Vec<EpisodeRow>, OutputError> {
    if !path.exists() {
        return Ok(Vec::new());
    }
    let mut rows = read_rows(path)?;
    rows.retain(|r| r.episode <= episode);
    Ok(rows)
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
    let episodes = folder.join("episodes.csv");
    let input = |path: &Path, reason: String| OutputError::Input {
        path: path.to_owned(),
        reason,
    };
    let rows = read_rows(&episodes).map_err(|e| {
        input(
            &episodes,
            format!("not the episodes.csv of an `ntnsim train` folder ({e})"),
        )
    })?;
    if rows.is_empty() {
        return Err(input(&episodes, "holds no episodes to draw".into()));
    }
    let path = folder.join("evaluation.json");
    let report =
        match std::fs::read_to_string(&path) {
            Ok(text) => Some(serde_json::from_str::<TrainReport>(&text).map_err(|e| {
                OutputError::Input {
                    path: path.clone(),
                    reason: format!("not an evaluation.json of `ntnsim train`: {e}"),
                }
            })?),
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
