//! Learning curves: the paper's reward figure drawn from training folders' records
//! (`ntnsim curves`, and each training's own `learning_curve.png`).

use std::path::Path;

use ntnsim_agents::learned::config::Algorithm;
use plotters::style::RGBColor;

use super::records::Curve;
use crate::output::{Listing, OutputError};
use crate::plot::{Chart, PALETTE, Series, range, save, save_in};

/// Episodes in the moving mean of the learning curves.
const SMOOTHING_EPISODES: usize = 10;

/// The paper's reward figure: each run's mean slot AoI per episode (a moving mean over
/// `SMOOTHING_EPISODES`), each trained policy's evaluated level, and the baselines' levels
/// (those of the first evaluated run's seeds), into `stem`.png/.svg.
pub fn plot_curves(curves: &[Curve], stem: &Path) -> Result<(), OutputError> {
    save(&curves_chart(curves), stem)
}

/// [`plot_curves`] as `stem.png` and `stem.svg` of a result folder, listed in its manifest.
pub(crate) fn save_curves(
    curves: &[Curve],
    folder: &mut dyn Listing,
    stem: &str,
) -> Result<(), OutputError> {
    save_in(folder, stem, &curves_chart(curves))
}

/// The chart of [`plot_curves`].
fn curves_chart(curves: &[Curve]) -> Chart {
    let mut series = Vec::new();
    let mut ys = Vec::new();
    let episodes = curves
        .iter()
        .flat_map(|c| c.rows.iter().map(|r| r.episode as f64));
    let (x0, x1) = range(episodes);
    let level = |y, label, color, width| level_series(y, label, color, width, (x0, x1));
    // Red and green are the baselines'; each run has one other colour for its curve and,
    // thinner, its trained policy's level.
    let run_colors = [0, 3, 4, 5, 6, 7];
    for (k, c) in curves.iter().enumerate() {
        let color = PALETTE[run_colors[k % run_colors.len()]];
        for s in run_series(c, color, (x0, x1)) {
            ys.extend(s.points.iter().map(|p| p.1));
            series.push(s);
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
        if let Some(v) = r.max_age_mean_slot_aoi {
            ys.push(v);
            let mut s = level(v, "MaxAge".into(), RGBColor(40, 40, 40), 2);
            s.dashed = true;
            series.push(s);
        }
    }
    // A search's "episodes" are generations (each many episodes).
    let searched = curves
        .iter()
        .filter_map(|c| c.report.as_ref())
        .any(|r| r.algorithm == Algorithm::Search);
    let x_label = if searched {
        "episode (a search: generation)"
    } else {
        "episode"
    };
    let (lo, hi) = range(ys.into_iter());
    Chart {
        title: "Learning curves".into(),
        x_label: x_label.into(),
        y_label: "mean slot AoI (slots)".into(),
        x_range: (x0, x1),
        y_range: ((lo - 0.05 * (hi - lo)).max(0.0), hi + 0.05 * (hi - lo)),
        series,
        square: false,
    }
}

/// A horizontal level across the chart.
fn level_series(
    y: f64,
    label: String,
    color: RGBColor,
    width: u32,
    (x0, x1): (f64, f64),
) -> Series {
    Series {
        label,
        points: vec![(x0, y), (x1, y)],
        color,
        width,
        error_bars: vec![],
        dashed: false,
    }
}

/// One run's lines: its training curve (a moving mean), its validation scores and its
/// trained policy's evaluated level.
fn run_series(c: &Curve, color: RGBColor, xs: (f64, f64)) -> Vec<Series> {
    let mut out = Vec::new();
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
    out.push(Series {
        label: format!("{} training ({SMOOTHING_EPISODES}-episode mean)", c.label),
        points,
        color,
        width: 2,
        error_bars: vec![],
        dashed: false,
    });
    // The selection's scores, on the validation seeds (comparable with one another and
    // with greedy's validation level, unlike the training episodes' own seeds).
    let validation: Vec<(f64, f64)> = c
        .rows
        .iter()
        .filter_map(|r| Some((r.episode as f64, r.validation_mean_slot_aoi?)))
        .collect();
    if !validation.is_empty() {
        out.push(Series {
            label: format!("{} validation", c.label),
            points: validation,
            color,
            width: 1,
            error_bars: vec![],
            dashed: false,
        });
    }
    if let Some(r) = &c.report {
        out.push(level_series(
            r.learned_mean_slot_aoi,
            format!("{} trained policy (evaluation)", c.label),
            color,
            1,
            xs,
        ));
    }
    out
}
