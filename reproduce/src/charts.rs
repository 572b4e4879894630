//! The reproduction's figures, on the paper's axes: one panel per user count (10/20/30/40),
//! one line per policy in one style across every figure ([`style`]: a colour a policy, dashed
//! for its baseline version — Baseline 1 over it, or its Fixed mode), and bars that are the
//! 95 % interval of the paired change from the first x (the seeds are paired, so the change is
//! what the bars should show), the figure's caption as its title.

use std::path::Path;

use ntnsim_experiment::output::OutputError;
use ntnsim_experiment::plot::panels::{LegendEntry, Panels, save_panels};
use ntnsim_experiment::plot::{Chart, PALETTE, Rgb as RGBColor, Series, range};
use ntnsim_experiment::stats::paired_difference;

use super::figures::{Figure, Setup, USER_COUNTS};
use super::results::{Cell, Results, RunStats, mean_interval};

/// The colour of a policy (its Baseline 1 version shares it, dashed).
fn colour(policy: &str) -> RGBColor {
    let base = policy.strip_prefix("full_power+").unwrap_or(policy);
    match base {
        "max_age" => PALETTE[0],
        "greedy" => RGBColor(120, 120, 120),
        "generalist" => PALETTE[2],
        "maddpg" => PALETTE[1],
        "p2p-vfrl" => PALETTE[4],
        _ => PALETTE[5],
    }
}

/// A policy's place in the legend: the classical ones, the ES policy, the paper's methods,
/// then their Baseline 1.
fn rank(policy: &str) -> (bool, usize) {
    let base = policy.strip_prefix("full_power+").unwrap_or(policy);
    let order = ["max_age", "greedy", "generalist", "maddpg", "p2p-vfrl"];
    (
        policy.starts_with("full_power+"),
        order.iter().position(|&p| p == base).unwrap_or(order.len()),
    )
}

/// How a line is drawn: its colour, whether dashed, its legend text.
pub fn style(policy: &str, mode: &str) -> (RGBColor, bool, String) {
    let baseline1 = policy.starts_with("full_power+");
    let fixed = mode == "Fixed";
    let label = match (baseline1, fixed) {
        (true, _) => format!("{} (Baseline 1)", policy),
        (false, true) => format!("{policy}, Fixed (Baseline 2)"),
        (false, false) => policy.to_owned(),
    };
    (colour(policy), baseline1 || fixed, label)
}

/// Whether x spans more than a factor 50 (drawn as log10 x).
fn logarithmic(xs: &[f64]) -> bool {
    let (lo, hi) = range(xs.iter().copied());
    lo > 0.0 && hi / lo > 50.0
}

/// The line's points and, for each, the 95 % interval of its paired change from the first
/// point, around the point.
fn line(results: &Results, at: &Cell<'_>, to_x: &dyn Fn(f64) -> f64) -> Vec<(f64, f64, f64, f64)> {
    let cells: Vec<(f64, &[RunStats])> = results
        .xs(at)
        .into_iter()
        .filter_map(|x| Some((x, results.cell(at, x)?)))
        .collect();
    let Some(&(_, first)) = cells.first() else {
        return vec![];
    };
    let aoi = |runs: &[RunStats]| runs.iter().map(|r| r.aoi).collect::<Vec<f64>>();
    cells
        .iter()
        .map(|&(x, runs)| {
            let (m, _) = mean_interval(runs);
            let (_, se) = paired_difference(&aoi(runs), &aoi(first));
            (to_x(x), m, m - 1.96 * se, m + 1.96 * se)
        })
        .collect()
}

/// The chart of `figure` in `setup`, drawn to `stem.png` and `stem.svg`.
pub fn draw_figure(
    results: &Results,
    figure: &Figure,
    setup: Setup,
    stem: &Path,
) -> Result<(), OutputError> {
    let xs_all = figure.values_in(setup);
    let log = logarithmic(xs_all);
    let to_x = |x: f64| if log { x.log10() } else { x };
    let modes: &[&str] = if figure.modes {
        &["Elastic", "Fixed"]
    } else {
        &["Elastic"]
    };
    let mut policies = results.policies(figure.id, setup);
    policies.sort_by_key(|p| rank(p));
    let mut legend = Vec::new();
    let mut panels = Vec::new();
    for u in USER_COUNTS {
        let mut series = Vec::new();
        for policy in &policies {
            for &mode in modes {
                let points = line(
                    results,
                    &Cell::new(figure.id, setup, u, policy).in_mode(mode),
                    &to_x,
                );
                if points.is_empty() {
                    continue;
                }
                let (color, dashed, label) = style(policy, mode);
                if !legend.iter().any(|e: &LegendEntry| e.label == label) {
                    legend.push(LegendEntry {
                        label: label.clone(),
                        color,
                        dashed,
                    });
                }
                series.push(Series {
                    label: String::new(),
                    points: points.iter().map(|p| (p.0, p.1)).collect(),
                    color,
                    width: 2,
                    error_bars: points.iter().map(|p| (p.0, p.2, p.3)).collect(),
                    dashed,
                });
            }
        }
        if series.is_empty() {
            continue;
        }
        let (lo, hi) = range(
            series
                .iter()
                .flat_map(|s| s.error_bars.iter().flat_map(|e| [e.1, e.2])),
        );
        let xs = range(xs_all.iter().map(|&x| to_x(x)));
        let pad = (xs.1 - xs.0).abs() * 0.05;
        panels.push(Chart {
            title: format!("{u} users"),
            x_label: if log {
                format!("log10 of {}", figure.axis_label)
            } else {
                figure.axis_label.to_owned()
            },
            y_label: "mean slot AoI (slots)".into(),
            x_range: (xs.0 - pad, xs.1 + pad),
            y_range: ((lo - 0.05 * (hi - lo)).max(0.0), hi + 0.05 * (hi - lo)),
            series,
            square: false,
        });
    }
    let p = Panels {
        title: format!("{} ({} setup)", figure.caption(), setup.name()),
        panels,
        columns: 2,
        legend,
    };
    save_panels(&p, stem)
}
