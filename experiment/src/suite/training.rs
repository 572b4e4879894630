//! `ntnsim train-generalist`: one learned index trained by evolution strategies
//! ([`ntnsim_agents::generalist::es`]) over every regime of a suite marked `train: true`.
//!
//! Every `validate_every` generations the current weights play each training regime's
//! validation seeds ([`ntnsim_engine::SeedPlan::validation`], apart from the training and comparison
//! ranges); their score is, per regime, `mean ln AoI − min over the classical schedulers of
//! theirs` on the same seeds (0: level with the best rule of that regime; −0.03: about 3 %
//! below it), and the selection score is the mean over regimes plus the worst regime's, so a
//! network that gains in most regimes by losing one is not kept. The best weights so far are
//! `index.json` (the policy); `state.json` is everything the search continues from, so
//! `--resume` goes on bit for bit; `curve.csv` has a row per generation and `curve.png` (and
//! `.svg`) charts the validation scores.

use std::path::Path;

use ntnsim_agents::Policy;
use ntnsim_agents::episode::run_episode;
use ntnsim_agents::generalist::LearnedIndexPolicy;
use ntnsim_agents::generalist::es::{self, EsState, TrainingWorld};
use ntnsim_agents::generalist::file::{FILE_NAME, IndexFile};
use ntnsim_agents::generalist::net::IndexNet;
use ntnsim_env::Env;
use plotters::style::RGBColor;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use super::workers::{Exchange, ResultRange};
use super::{GeneralistError, Suite};
use crate::compare::classical;
use crate::output::{FolderKind, OutputError, ResultFolder, csv_bytes};
use crate::plot::{Chart, PALETTE, Series, range};
use crate::run::RunError;

/// One generation's row of `curve.csv`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CurveRow {
    /// The generation, from 1.
    pub generation: u64,
    /// The candidates' mean `ln(mean slot AoI)` on the generation's episodes.
    pub mean_log_aoi: f64,
    /// The validation score's mean over regimes (log ratio to the best classical), if validated.
    pub validation_mean: Option<f64>,
    /// Its worst regime, if validated.
    pub validation_worst: Option<f64>,
}

/// `state.json`: the search and its selection, whole.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrainingState {
    /// The suite's digest: a resume with another suite is refused.
    pub suite_digest: String,
    /// The search.
    pub search: EsState,
    /// The best weights by the selection score.
    pub best: Option<Best>,
    /// Every generation's row.
    pub curve: Vec<CurveRow>,
}

/// The weights a training keeps: the best by the selection score so far.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Best {
    /// The generation they are from.
    pub generation: u64,
    /// Their selection score (mean over regimes plus the worst regime's log ratio).
    pub score: f64,
    /// The weights.
    pub net: IndexNet,
}

/// The validation episodes: every training regime's `(world index, seed)`, regime-major.
fn validation_episodes(worlds: &[TrainingWorld], per: u64) -> Vec<(usize, u64)> {
    (0..worlds.len())
        .flat_map(|w| (0..per).map(move |k| (w, worlds[w].seeds.validation(k))))
        .collect()
}

/// `ln(mean slot AoI)` of the policy `make` builds, on each episode (parallel, in order).
fn log_aoi_each<P: Policy>(
    worlds: &[TrainingWorld],
    episodes: &[(usize, u64)],
    make: impl Fn(&Env) -> Result<P, RunError> + Sync,
) -> Result<Vec<f64>, RunError> {
    episodes
        .par_iter()
        .map(|&(w, seed)| {
            let mut env = Env::new(worlds[w].world.clone())?;
            let mut policy = make(&env)?;
            let r = run_episode(&mut env, &mut policy, seed, |_, _| {})?;
            Ok(r.mean_slot_aoi.max(f64::MIN_POSITIVE).ln())
        })
        .collect()
}

/// Per regime, the lowest mean `ln AoI` of the classical schedulers on the validation seeds.
fn classical_levels(worlds: &[TrainingWorld], per: u64) -> Result<Vec<f64>, RunError> {
    let episodes = validation_episodes(worlds, per);
    let mut best = vec![f64::INFINITY; worlds.len()];
    for spec in classical() {
        let each = log_aoi_each(worlds, &episodes, |env| Ok(spec.build(env)?))?;
        for (w, chunk) in each.chunks(per as usize).enumerate() {
            best[w] = best[w].min(chunk.iter().sum::<f64>() / per as f64);
        }
    }
    Ok(best)
}

/// The validation score of `net`: (mean over regimes, worst regime) of the log ratio to
/// `levels`.
fn validate(
    net: &IndexNet,
    worlds: &[TrainingWorld],
    per: u64,
    levels: &[f64],
) -> Result<(f64, f64), RunError> {
    let episodes = validation_episodes(worlds, per);
    let each = log_aoi_each(worlds, &episodes, |_| {
        Ok(LearnedIndexPolicy::new("candidate", net.clone()))
    })?;
    let ratios: Vec<f64> = each
        .chunks(per as usize)
        .zip(levels)
        .map(|(chunk, level)| chunk.iter().sum::<f64>() / per as f64 - level)
        .collect();
    let mean = ratios.iter().sum::<f64>() / ratios.len().max(1) as f64;
    Ok((
        mean,
        ratios.iter().copied().fold(f64::NEG_INFINITY, f64::max),
    ))
}

/// What the caller hears after each generation: its row.
pub(crate) type OnGeneration<'a> = &'a mut dyn FnMut(&CurveRow);

/// Trains (or, with `resume`, goes on training) the suite's generalist into `out`, up to the
/// suite's `training.generations`, its candidates played here or, with `workers`, by the
/// workers of that exchange ([`super::workers`]: the same bytes); returns the final state.
pub fn train_generalist(
    suite: &Suite,
    out: &Path,
    resume: bool,
    force: bool,
    workers: Option<&Exchange>,
    on_generation: OnGeneration<'_>,
) -> Result<TrainingState, GeneralistError> {
    let worlds = suite.training_worlds();
    if worlds.is_empty() {
        return Err(GeneralistError::Resume {
            path: suite.file.name.clone(),
            reason: "no regime has train: true".into(),
        });
    }
    let (cfg, spec) = (&suite.file.generalist, &suite.file.training);
    let _coordinating = workers.map(Exchange::coordinate).transpose()?;
    let (mut folder, mut state) = if resume {
        open_state(out, &suite.digest, spec.generations)?
    } else {
        let mut folder = ResultFolder::create(out, FolderKind::Generalist, force)?;
        folder.write("suite.ron", suite.text.as_bytes())?;
        let state = TrainingState {
            suite_digest: suite.digest.clone(),
            search: EsState::new(cfg, spec.seed),
            best: None,
            curve: Vec::new(),
        };
        (folder, state)
    };
    let levels = classical_levels(&worlds, spec.validation_seeds)?;
    while state.search.generation < spec.generations {
        let g = match workers {
            None => es::generation(&mut state.search, cfg, &worlds, spec.seed)
                .map_err(RunError::from)?,
            Some(exchange) => {
                let next = state.search.generation + 1;
                let candidates = 2 * cfg.population;
                let episodes = es::generation_episodes(&worlds, next, cfg.episodes);
                let range = ResultRange::of(&worlds, &episodes);
                let net = &state.search.net;
                let scores = exchange.evaluate(&suite.digest, next, range, net, candidates)?;
                let weights = state.search.net.weights.len();
                let noise = es::perturbations(cfg, weights, spec.seed, next);
                es::step(&mut state.search, cfg, &noise, &scores)
            }
        };
        let mut row = CurveRow {
            generation: g.generation,
            mean_log_aoi: g.mean_log_aoi,
            validation_mean: None,
            validation_worst: None,
        };
        let last = g.generation == spec.generations;
        if g.generation % spec.validate_every == 0 || last {
            let (mean, worst) =
                validate(&state.search.net, &worlds, spec.validation_seeds, &levels)?;
            row.validation_mean = Some(mean);
            row.validation_worst = Some(worst);
            if state.best.as_ref().is_none_or(|b| mean + worst < b.score) {
                state.best = Some(Best {
                    generation: g.generation,
                    score: mean + worst,
                    net: state.search.net.clone(),
                });
            }
        }
        on_generation(&row);
        state.curve.push(row.clone());
        if row.validation_mean.is_some() {
            save(&mut folder, &state, suite)?;
        }
    }
    if let Some(exchange) = workers {
        exchange.finish()?;
    }
    Ok(state)
}

/// The validation scores against the generation, as percent above the best classical
/// scheduler of each regime (mean over regimes, and the worst regime), and that level.
fn chart(curve: &[CurveRow]) -> Chart {
    let percent = |x: f64| 100.0 * x.exp_m1();
    let line = |label: &str, color, pick: &dyn Fn(&CurveRow) -> Option<f64>| Series {
        label: label.to_owned(),
        points: curve
            .iter()
            .filter_map(|r| pick(r).map(|v| (r.generation as f64, percent(v))))
            .collect(),
        color,
        width: 2,
        error_bars: Vec::new(),
        dashed: false,
    };
    let mean = line("mean over training regimes", PALETTE[0], &|r| {
        r.validation_mean
    });
    let worst = line("worst training regime", PALETTE[1], &|r| r.validation_worst);
    let last = curve.last().map_or(1.0, |r| r.generation as f64);
    let level = Series {
        label: "best classical scheduler (per regime)".into(),
        points: vec![(0.0, 0.0), (last, 0.0)],
        color: RGBColor(0, 0, 0),
        width: 1,
        error_bars: Vec::new(),
        dashed: true,
    };
    let (lo, hi) = range(
        mean.points
            .iter()
            .chain(&worst.points)
            .map(|p| p.1)
            .chain([0.0]),
    );
    Chart {
        title: "Learned index: validation against the best classical scheduler".into(),
        x_label: "generation".into(),
        y_label: "mean slot AoI vs the best classical, %".into(),
        x_range: (0.0, last),
        y_range: (lo - 0.5, hi + 0.5),
        series: vec![mean, worst, level],
        square: false,
    }
}

/// The folder and state a `--resume` continues up to `generations` (`ntnsim train`'s rule:
/// a state past them is refused, not silently left as it is).
fn open_state(
    out: &Path,
    digest: &str,
    generations: u64,
) -> Result<(ResultFolder, TrainingState), GeneralistError> {
    let folder = ResultFolder::open(out, FolderKind::Generalist)?;
    let path = out.join("state.json");
    let resume_error = |reason: String| GeneralistError::Resume {
        path: path.display().to_string(),
        reason,
    };
    let text = std::fs::read_to_string(&path).map_err(|e| resume_error(e.to_string()))?;
    let state: TrainingState =
        serde_json::from_str(&text).map_err(|e| resume_error(e.to_string()))?;
    if state.suite_digest != digest {
        return Err(resume_error(format!(
            "trained on suite {}, not this one ({digest})",
            state.suite_digest
        )));
    }
    if !state.search.is_consistent() {
        return Err(resume_error(
            "the search's weights or moments are not whole".into(),
        ));
    }
    if state.search.generation > generations {
        return Err(resume_error(format!(
            "already trained {} generations, more than --generations {generations}; give at \
             least that many",
            state.search.generation
        )));
    }
    Ok((folder, state))
}

/// Writes `state.json`, `curve.csv` and the best weights' `index.json`, each whole.
fn save(
    folder: &mut ResultFolder,
    state: &TrainingState,
    suite: &Suite,
) -> Result<(), GeneralistError> {
    let json = |e: serde_json::Error| OutputError::Io {
        path: folder.root().join("state.json"),
        source: std::io::Error::other(e),
    };
    let text = serde_json::to_string(state).map_err(json)?;
    folder.write("state.json", text.as_bytes())?;
    let curve_path = folder.root().join("curve.csv");
    folder.write("curve.csv", &csv_bytes(&state.curve, &curve_path)?)?;
    crate::plot::save_in(folder, "curve", &chart(&state.curve))?;
    if let Some(best) = &state.best {
        let trained = serde_json::json!({
            "suite": suite.file.name,
            "suite_digest": suite.digest,
            "generations_run": state.search.generation,
            "selected_generation": best.generation,
            "selection_score": best.score,
            "training_regimes": suite.training_regimes().map(|r| r.name.clone()).collect::<Vec<_>>(),
            "ntnsim_version": env!("CARGO_PKG_VERSION"),
        });
        let file = IndexFile::new(best.net.clone(), trained);
        folder.write(FILE_NAME, file.to_json().as_bytes())?;
    }
    Ok(())
}

/// Redraws `curve.png`/`.svg` of a generalist training folder from its `curve.csv`
/// (`ntnsim plot`); returns the files written.
pub fn replot(dir: &Path) -> Result<Vec<std::path::PathBuf>, GeneralistError> {
    let mut folder = ResultFolder::open(dir, FolderKind::Generalist)?;
    let path = dir.join("curve.csv");
    let input = |reason: String| OutputError::Input {
        path: path.clone(),
        reason,
    };
    let mut reader = csv::Reader::from_path(&path).map_err(|e| input(e.to_string()))?;
    let curve = reader
        .deserialize()
        .collect::<Result<Vec<CurveRow>, _>>()
        .map_err(|e| input(e.to_string()))?;
    crate::plot::save_in(&mut folder, "curve", &chart(&curve))?;
    Ok(vec![dir.join("curve.png"), dir.join("curve.svg")])
}
