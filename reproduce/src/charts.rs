//! The reproduction's figures, on the paper's axes: x the figure's parameter, one line per
//! user count (10/20/30/40, one colour each), the best classical scheduler solid and greedy
//! (or Baseline 2, in the task-size figure) dashed, the shipped MADDPG and its Baseline 1 at
//! the user count it was trained for; 95 % intervals over the paired seeds.

use std::path::Path;

use ntnsim_experiment::output::OutputError;
use ntnsim_experiment::plot::{Chart, PALETTE, Series, range, save};

use super::claims::CLAIMS_POLICY;
use super::figures::{Figure, LEARNED_USERS, Setup, USER_COUNTS};
use super::results::{Cell, Results, mean_interval};

/// The lines a figure draws: (policy, mode, dashed, users).
fn variants(figure: &Figure) -> Vec<(&'static str, &'static str, bool, Vec<u32>)> {
    let all = USER_COUNTS.to_vec();
    let learned = vec![LEARNED_USERS];
    if figure.modes {
        vec![
            (CLAIMS_POLICY, "Elastic", false, all.clone()),
            (CLAIMS_POLICY, "Fixed", true, all),
            ("maddpg", "Elastic", false, learned.clone()),
            ("maddpg", "Fixed", true, learned),
        ]
    } else {
        let mut v = vec![
            (CLAIMS_POLICY, "Elastic", false, all.clone()),
            ("greedy", "Elastic", true, all),
            ("maddpg", "Elastic", false, learned.clone()),
        ];
        if figure.baseline1 {
            v.push(("full_power+maddpg", "Elastic", true, learned));
        }
        v
    }
}

/// Whether x spans more than a factor 50 (drawn as log10 x).
fn logarithmic(xs: &[f64]) -> bool {
    let (lo, hi) = range(xs.iter().copied());
    lo > 0.0 && hi / lo > 50.0
}

fn label(policy: &str, mode: &str, users: u32, modes: bool) -> String {
    let scheme = if !modes {
        String::new()
    } else if mode == "Fixed" {
        ", Fixed (Baseline 2)".to_owned()
    } else {
        ", Elastic".to_owned()
    };
    format!("{users} users, {policy}{scheme}")
}

/// The chart of `figure` in `setup`, drawn to `stem.png` and `stem.svg`.
pub fn draw_figure(
    results: &Results,
    figure: &Figure,
    setup: Setup,
    stem: &Path,
) -> Result<(), OutputError> {
    let mut series = Vec::new();
    let xs_all = figure.values_in(setup);
    let log = logarithmic(xs_all);
    let to_x = |x: f64| if log { x.log10() } else { x };
    for (policy, mode, dashed, users) in variants(figure) {
        for u in users {
            let at = Cell::new(figure.id, setup, u, policy).in_mode(mode);
            let points: Vec<(f64, f64, f64)> = results
                .xs(&at)
                .into_iter()
                .filter_map(|x| {
                    let (m, h) = mean_interval(results.cell(&at, x)?);
                    Some((to_x(x), m, h))
                })
                .collect();
            if points.is_empty() {
                continue;
            }
            let learned = policy.contains("maddpg");
            let color = if learned {
                PALETTE[4 + usize::from(dashed)]
            } else {
                PALETTE[USER_COUNTS.iter().position(|&c| c == u).unwrap_or(0)]
            };
            series.push(Series {
                label: label(policy, mode, u, figure.modes),
                points: points.iter().map(|p| (p.0, p.1)).collect(),
                color,
                width: if learned { 3 } else { 2 },
                error_bars: points.iter().map(|p| (p.0, p.1 - p.2, p.1 + p.2)).collect(),
                dashed,
            });
        }
    }
    let (lo, hi) = range(
        series
            .iter()
            .flat_map(|s| s.error_bars.iter().flat_map(|e| [e.1, e.2])),
    );
    let xs = range(xs_all.iter().map(|&x| to_x(x)));
    let pad = (xs.1 - xs.0).abs() * 0.05;
    let chart = Chart {
        title: format!("{} ({} setup)", figure.id, setup.name()),
        x_label: if log {
            format!("log10 of {}", figure.axis_label)
        } else {
            figure.axis_label.to_owned()
        },
        y_label: "mean slot AoI (slots), 95 % CI".into(),
        x_range: (xs.0 - pad, xs.1 + pad),
        y_range: ((lo - 0.05 * (hi - lo)).max(0.0), hi + 0.05 * (hi - lo)),
        series,
        square: false,
    };
    save(&chart, stem)
}
