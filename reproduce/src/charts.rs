//! The reproduction's figures, on the paper's axes: one panel per user count (10/20/30/40),
//! one line per policy in one style across every figure ([`style`]: a colour a policy, dashed
//! for its baseline version — Baseline 1 over it, or its Fixed mode), and bars that are the
//! 95 % interval of the paired change from the first x (the seeds are paired, so the change is
//! what the bars should show), the figure's caption as its title.

use std::path::Path;

use ntnsim_experiment::output::OutputError;
use ntnsim_experiment::plot::panels::{LegendEntry, Panels, save_panels};
use ntnsim_experiment::plot::{Chart, PALETTE, Rgb as RGBColor, Series, range};

use super::convergence::{Case, Convergence, Levels, SIGMAS};
use super::figures::{Figure, Setup, USER_COUNTS};
use super::results::{Cell, Results, mean_interval};

/// The colour of a policy (its Baseline 1 version shares it, dashed).
fn colour(policy: &str) -> RGBColor {
    let base = policy.strip_prefix("full_power+").unwrap_or(policy);
    match base {
        "max_age" => PALETTE[0],
        "greedy" => RGBColor(120, 120, 120),
        "generalist" => PALETTE[2],
        "optimiser" => PALETTE[3],
        "maddpg" => PALETTE[1],
        "p2p-vfrl" => PALETTE[4],
        _ => PALETTE[5],
    }
}

/// A policy's place in the legend: the classical ones, the ES policy, the paper's methods,
/// then their Baseline 1.
fn rank(policy: &str) -> (bool, usize) {
    let base = policy.strip_prefix("full_power+").unwrap_or(policy);
    let order = [
        "max_age",
        "greedy",
        "generalist",
        "optimiser",
        "maddpg",
        "p2p-vfrl",
    ];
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

/// The line's points, each with the 95 % interval of its mean.
fn line(results: &Results, at: &Cell<'_>, to_x: &dyn Fn(f64) -> f64) -> Vec<(f64, f64, f64, f64)> {
    results
        .xs(at)
        .into_iter()
        .filter_map(|x| {
            let (m, h) = mean_interval(results.cell(at, x)?);
            Some((to_x(x), m, m - h, m + h))
        })
        .collect()
}

/// One y range for every panel of a figure (user counts compared on one scale, as the paper
/// draws them), at least a tenth of its top wide, so that noise is not drawn as a trend.
fn shared_y_range(panels: &[Chart]) -> (f64, f64) {
    let (lo, hi) = range(panels.iter().flat_map(|c| {
        c.series
            .iter()
            .flat_map(|s| s.error_bars.iter().flat_map(|e| [e.1, e.2]))
    }));
    let span = (hi - lo).max(0.1 * hi.abs());
    let mid = (lo + hi) / 2.0;
    let (lo, hi) = (mid - span / 2.0, mid + span / 2.0);
    ((lo - 0.05 * span).max(0.0), hi + 0.05 * span)
}

/// A line of `(x, y, low, high)` points with its bars.
fn with_bars(points: &[(f64, f64, f64, f64)], color: RGBColor, dashed: bool) -> Series {
    Series {
        label: String::new(),
        points: points.iter().map(|p| (p.0, p.1)).collect(),
        color,
        width: 2,
        error_bars: points.iter().map(|p| (p.0, p.2, p.3)).collect(),
        dashed,
    }
}

/// The chart of `figure` in `setup`, drawn to `stem.png` and `stem.svg`.
pub fn draw_figure(
    results: &Results,
    figure: &Figure,
    setup: Setup,
    stem: &Path,
) -> Result<(), OutputError> {
    let xs_all = figure.values;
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
                add_once(&mut legend, label, color, dashed);
                series.push(with_bars(&points, color, dashed));
            }
        }
        if series.is_empty() {
            continue;
        }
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
            y_range: (0.0, 1.0),
            series,
            square: false,
        });
    }
    let y = shared_y_range(&panels);
    for panel in &mut panels {
        panel.y_range = y;
    }
    let p = Panels {
        title: format!("{} ({} setup)", figure.caption(), setup.name()),
        panels,
        columns: 2,
        legend,
    };
    save_panels(&p, stem)
}

/// Adds `entry` to the legend unless it is there.
fn add_once(legend: &mut Vec<LegendEntry>, label: String, color: RGBColor, dashed: bool) {
    if !legend.iter().any(|e| e.label == label) {
        legend.push(LegendEntry {
            label,
            color,
            dashed,
        });
    }
}

/// A case's reward per slot on its trainings' validation seeds at each training episode that
/// scored them (`−` the mean slot AoI: the mean of `−(1/M) Σ_m A_m(t)` over the slots),
/// the mean over its trainings, bars their lowest and highest.
fn case_line(case: &Case, legend: &mut Vec<LegendEntry>) -> Series {
    let scored = |episode: u64| -> Option<Vec<f64>> {
        (case.trainings.iter())
            .map(|t| t.validation.iter().find(|v| v.episode == episode))
            .map(|v| v.map(|v| -v.mean_slot_aoi))
            .collect()
    };
    let first = case
        .trainings
        .first()
        .map_or(&[][..], |t| &t.validation[..]);
    let points: Vec<(f64, f64, f64, f64)> = (first.iter())
        .filter_map(|v| {
            let rewards = scored(v.episode)?;
            let (lo, hi) = range(rewards.iter().copied());
            let mean = rewards.iter().sum::<f64>() / rewards.len() as f64;
            Some((v.episode as f64, mean, lo, hi))
        })
        .collect();
    let color = colour(if case.algorithm == "MADDPG" {
        "maddpg"
    } else {
        "p2p-vfrl"
    });
    let label = format!(
        "{} ({} training seeds)",
        case.algorithm,
        case.trainings.len()
    );
    add_once(legend, label, color, false);
    with_bars(&points, color, false)
}

/// MaxAge's, greedy's and random's reward per slot on the same validation seeds (the mean over
/// the trainings' seeds), dashed, from `first` to `last` training episode.
fn level_lines(
    levels: &Levels,
    (first, last): (f64, f64),
    legend: &mut Vec<LegendEntry>,
) -> Vec<Series> {
    let names = ["max_age", "greedy", "random"];
    (0..names.len())
        .map(|k| {
            let n = levels.validation.len().max(1) as f64;
            let level = -levels.validation.iter().map(|(_, v)| v[k]).sum::<f64>() / n;
            let color = if names[k] == "random" {
                RGBColor(0, 0, 0)
            } else {
                colour(names[k])
            };
            add_once(legend, format!("{} (same seeds)", names[k]), color, true);
            Series {
                label: String::new(),
                points: vec![(first, level), (last, level)],
                color,
                width: 1,
                error_bars: vec![],
                dashed: true,
            }
        })
        .collect()
}

/// The convergence figure, as the paper draws it: one panel per CSI error, each method's
/// reward per slot over its training episodes, scored on fixed validation seeds (so a point
/// moves with the actors, not with a training episode's world), and MaxAge's, greedy's and
/// random's on the same seeds (dashed).
pub fn draw_convergence(c: &Convergence, stem: &Path) -> Result<(), OutputError> {
    let mut legend: Vec<LegendEntry> = Vec::new();
    let mut panels = Vec::new();
    for (_, sigma_e) in SIGMAS {
        let mut series: Vec<Series> = c
            .cases
            .iter()
            .filter(|k| k.sigma_e == sigma_e)
            .map(|case| case_line(case, &mut legend))
            .collect();
        let Some(levels) = c.levels_at(sigma_e) else {
            continue;
        };
        let xs = || series.iter().flat_map(|s| s.points.iter().map(|p| p.0));
        let (first, last) = (xs().fold(f64::INFINITY, f64::min), xs().fold(1.0, f64::max));
        let first = first.min(last);
        series.extend(level_lines(levels, (first, last), &mut legend));
        let (lo, hi) = range(series.iter().flat_map(|s| {
            s.points
                .iter()
                .map(|p| p.1)
                .chain(s.error_bars.iter().flat_map(|e| [e.1, e.2]))
        }));
        panels.push(Chart {
            title: format!("σ_e = {sigma_e}"),
            x_label: "training episode".into(),
            y_label: "reward per slot, validation seeds".into(),
            x_range: (first - 0.5, last + 0.5),
            y_range: (lo - 0.05 * (hi - lo), (hi + 0.05 * (hi - lo)).min(0.0)),
            series,
            square: false,
        });
    }
    let p = Panels {
        title: format!(
            "Numerical assessment of reward of MADDPG and P2P-VFRL approaches over learning episodes ({})",
            c.scenario
        ),
        panels,
        columns: 3,
        legend,
    };
    save_panels(&p, stem)
}
