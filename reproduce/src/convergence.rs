//! The paper's convergence figure (`reward`: reward per episode of MADDPG and P2P-VFRL, with
//! perfect CSI and 10 % and 20 % uncertainty) and its table `tab:performancereward` (the AoI
//! gap of each against MADDPG with perfect CSI), from trainings made beforehand by
//! `ntnsim train` — `reproduce` reads them and never trains. Each training folder is named
//! `{maddpg,vfrl}-csi{0,10,20}` and holds `episodes.csv`, `evaluation.json`, `scenario.ron`
//! and `last/`, the actors of the last episode (`ntnsim export DIR/final`): what the training
//! reached, as the paper's curves and table report it. They are evaluated on the held-out
//! evaluation seeds of `ntnsim train`, the same seeds for every training, so the gaps are
//! paired.

use std::path::{Path, PathBuf};

use ntnsim_engine::SeedPlan;

use ntnsim_experiment::compare::compare;
use ntnsim_experiment::output::{OutputError, io_at};
use ntnsim_experiment::plot::{Chart, PALETTE, Series, range, save};
use ntnsim_experiment::scenario::{PolicySpec, Scenario};
use ntnsim_experiment::train::read_rows;
use ntnsim_experiment::train::{EpisodeRow, TrainReport};

use super::ReproduceError;

/// The trainings the figure and the table need: (folder name, algorithm, σ_e).
pub const TRAININGS: [(&str, &str, f64); 6] = [
    ("maddpg-csi0", "MADDPG", 0.0),
    ("maddpg-csi10", "MADDPG", 0.1),
    ("maddpg-csi20", "MADDPG", 0.2),
    ("vfrl-csi0", "P2P-VFRL", 0.0),
    ("vfrl-csi10", "P2P-VFRL", 0.1),
    ("vfrl-csi20", "P2P-VFRL", 0.2),
];

/// The first held-out seed index: `ntnsim train`'s evaluation seeds, apart from its training
/// and validation seeds.
pub const EVALUATION_SEEDS: u64 = SeedPlan::EVALUATION_FIRST;

/// Points of the moving mean drawn for each training's reward.
const SMOOTHING: usize = 10;

/// One training, read and evaluated.
pub struct Training {
    /// Its folder name.
    pub name: &'static str,
    /// MADDPG or P2P-VFRL.
    pub algorithm: &'static str,
    /// Its CSI uncertainty.
    pub sigma_e: f64,
    /// Its episodes.
    pub rows: Vec<EpisodeRow>,
    /// Its policy's mean slot AoI per evaluation seed.
    pub per_seed: Vec<f64>,
    /// Greedy's on the same seeds and world.
    pub greedy_per_seed: Vec<f64>,
    /// Its scenario's name and digest.
    pub scenario: String,
    /// What `ntnsim train` reported: the actors its validation selected, on its own
    /// evaluation seeds.
    pub selected: TrainReport,
}

/// What the convergence section has.
pub struct Convergence {
    /// Where the trainings were read.
    pub folder: PathBuf,
    /// The trainings found, in [`TRAININGS`] order.
    pub trainings: Vec<Training>,
    /// The ones missing.
    pub missing: Vec<&'static str>,
    /// Evaluation seeds per policy.
    pub seeds: u64,
}

fn read_one(
    dir: &Path,
    (name, algorithm, sigma_e): (&'static str, &'static str, f64),
    seeds: u64,
) -> Result<Training, ReproduceError> {
    let rows = read_rows(&dir.join("episodes.csv"))?;
    let scenario = Scenario::load(&dir.join("scenario.ron"))?;
    let policy = PolicySpec::Checkpoint(dir.join("last").display().to_string());
    let eval_path = dir.join("evaluation.json");
    let text = std::fs::read_to_string(&eval_path).map_err(io_at(&eval_path))?;
    let selected = serde_json::from_str::<TrainReport>(&text).map_err(|e| OutputError::Plot {
        path: eval_path.clone(),
        message: format!("not an evaluation.json of `ntnsim train`: {e}"),
    })?;
    let c = compare(
        &scenario,
        &[policy, PolicySpec::Greedy],
        EVALUATION_SEEDS,
        seeds,
    )?;
    Ok(Training {
        name,
        algorithm,
        sigma_e,
        rows,
        per_seed: c.rows[0].per_seed.clone(),
        greedy_per_seed: c.rows[1].per_seed.clone(),
        scenario: format!("{} ({})", scenario.name, c.scenario_digest),
        selected,
    })
}

/// Reads and evaluates every training of `folder` (those missing are listed, not an error;
/// one present but unreadable is).
pub fn read(folder: &Path, seeds: u64) -> Result<Convergence, ReproduceError> {
    let mut trainings = Vec::new();
    let mut missing = Vec::new();
    for spec in TRAININGS {
        let dir = folder.join(spec.0);
        if dir.join("episodes.csv").is_file() {
            trainings.push(read_one(&dir, spec, seeds)?);
        } else {
            missing.push(spec.0);
        }
    }
    Ok(Convergence {
        folder: folder.to_owned(),
        trainings,
        missing,
        seeds,
    })
}

/// The reward per episode of every training (a moving mean over [`SMOOTHING`] episodes).
pub fn draw(c: &Convergence, stem: &Path) -> Result<(), OutputError> {
    let series: Vec<Series> = c
        .trainings
        .iter()
        .enumerate()
        .map(|(k, t)| {
            let reward: Vec<f64> = t.rows.iter().map(|r| r.reward).collect();
            let points = t
                .rows
                .iter()
                .enumerate()
                .map(|(i, r)| {
                    let w = &reward[(i + 1).saturating_sub(SMOOTHING)..=i];
                    (r.episode as f64, w.iter().sum::<f64>() / w.len() as f64)
                })
                .collect();
            Series {
                label: format!("{}, σ_e = {}", t.algorithm, t.sigma_e),
                points,
                color: PALETTE[k % PALETTE.len()],
                width: 2,
                error_bars: vec![],
                dashed: t.algorithm != "MADDPG",
            }
        })
        .collect();
    let ys = range(series.iter().flat_map(|s| s.points.iter().map(|p| p.1)));
    let xs = range(series.iter().flat_map(|s| s.points.iter().map(|p| p.0)));
    let chart = Chart {
        title: "Reward per episode (moving mean of 10)".into(),
        x_label: "episode".into(),
        y_label: "episode reward".into(),
        x_range: xs,
        y_range: (ys.0 - 0.05 * (ys.1 - ys.0), ys.1 + 0.05 * (ys.1 - ys.0)),
        series,
        square: false,
    };
    save(&chart, stem)
}
