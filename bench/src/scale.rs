//! `ntnsim bench scale`: the scaling study of `docs/performance.md`.
//!
//! Slots per second and peak memory against the number of users, for each policy and timing;
//! and the kernel's events per second against the pending events, beside `std`'s binary heap
//! in the same runs. Writes `scale.csv`, `hold.csv`, `scale.json` (every point, the machine,
//! and the fitted exponents) and the plots `slots`, `memory` and `hold` (`.png`, `.svg`).
//!
//! Each slots point must have its own peak memory, so the caller measures it — the command
//! line runs each in a child `ntnsim bench slots` — through the `measure` it passes to
//! [`run`].

use std::path::PathBuf;

use ntnsim_agents::PolicySpec;
use ntnsim_experiment::output::{FolderKind, OutputError, StagedFolder, csv_bytes, io_at};
use ntnsim_experiment::plot::{Chart, LIGHT_GREY, PALETTE, Series, range, save_in};
use ntnsim_models::world::Timing;
use serde::Serialize;

use super::MachineInfo;
use super::hold::{self, HoldReport};
use super::slots::{SlotsReport, SlotsSetup};

/// What the study measures.
#[derive(Debug, Clone)]
pub struct ScaleSetup {
    /// The user counts.
    pub users: Vec<usize>,
    /// UAVs and subchannels, the same at every user count.
    pub uavs: usize,
    /// Subchannels per UAV.
    pub subchannels: usize,
    /// Policies, as `--policy` takes them.
    pub policies: Vec<String>,
    /// The pending-event counts of the hold model.
    pub pending: Vec<u32>,
    /// Events per timed hold run (at least 4 × the pending count).
    pub hold_events: u64,
    /// Timed runs per point (the median is kept).
    pub runs: usize,
    /// Roughly how many user-slots each timed run plays (slots = this / users, within
    /// 10..=20 000).
    pub user_slots: u64,
    /// Where the files go.
    pub out: PathBuf,
    /// Replace `out` if ntnsim wrote it.
    pub force: bool,
}

/// One `bench slots` point.
#[derive(Debug, Clone, Serialize)]
pub struct SlotsPoint {
    /// The policy.
    pub policy: String,
    /// `Slotted` or `Event`.
    pub timing: String,
    /// `sparse` or `dense`.
    pub path: String,
    /// Users.
    pub users: usize,
    /// Slots per timed run.
    pub slots: u64,
    /// Median slots per second.
    pub slots_per_sec: f64,
    /// Microseconds per slot, per user.
    pub us_per_user_slot: f64,
    /// The child's peak resident memory, MiB.
    pub peak_rss_mib: Option<f64>,
}

/// The whole study.
#[derive(Debug, Clone, Serialize)]
pub struct ScaleReport {
    /// Every slots point.
    pub slots: Vec<SlotsPoint>,
    /// Every hold point.
    pub hold: Vec<HoldReport>,
    /// Per policy and timing, the least-squares slope of log(seconds per slot) against
    /// log(users) over the points from 1000 users on: 1 is linear work.
    pub exponents: Vec<(String, f64)>,
    /// The machine.
    pub machine: MachineInfo,
}

/// One slots point to measure: a `bench slots` setup, its slots per timed run, its runs.
#[derive(Debug, Clone)]
pub struct SlotsJob {
    /// What to play.
    pub setup: SlotsSetup,
    /// Slots per timed run.
    pub slots: u64,
    /// Timed runs.
    pub runs: usize,
}

/// Errors of the study.
#[derive(Debug, thiserror::Error)]
pub enum ScaleError {
    /// An argument is out of its range or names no policy.
    #[error("{0}")]
    Argument(String),
    /// A slots point could not be measured.
    #[error("{job}: {message}")]
    Point {
        /// The point.
        job: String,
        /// What went wrong.
        message: String,
    },
    /// The hold model.
    #[error(transparent)]
    Hold(#[from] hold::HoldError),
    /// Writing the files.
    #[error(transparent)]
    Output(#[from] OutputError),
}

/// Runs the study, each slots point through `measure`, and writes its files.
pub fn run(
    setup: &ScaleSetup,
    measure: &mut dyn FnMut(&SlotsJob) -> Result<SlotsReport, String>,
) -> Result<ScaleReport, ScaleError> {
    for policy in &setup.policies {
        PolicySpec::parse(policy).map_err(|e| ScaleError::Argument(format!("--policy: {e}")))?;
    }
    check_distinct("--users", &setup.users)?;
    check_distinct("--pending", &setup.pending)?;
    check_distinct("--policy", &setup.policies)?;
    // Refused before anything is measured; staged beside --out and moved into place whole.
    let mut folder = StagedFolder::new(&setup.out, setup.force, FolderKind::Scale)?;
    let mut slots = Vec::new();
    for policy in &setup.policies {
        for timing in [Timing::Slotted, Timing::Event] {
            for &users in &setup.users {
                slots.push(slots_point(setup, policy, timing, users, measure)?);
            }
        }
    }
    let mut hold_points = Vec::new();
    for &pending in &setup.pending {
        let events = setup.hold_events.max(4 * u64::from(pending));
        hold_points.push(hold::run(pending, events, setup.runs, 1)?);
    }
    let report = ScaleReport {
        exponents: exponents(&slots),
        slots,
        hold: hold_points,
        machine: MachineInfo::current(),
    };
    write(&report, &mut folder)?;
    folder.commit()?;
    Ok(report)
}

/// Refuses a list that names a value twice (its points would be measured twice and drawn
/// on top of each other).
fn check_distinct<T: PartialEq + std::fmt::Debug>(
    flag: &str,
    values: &[T],
) -> Result<(), ScaleError> {
    for (i, v) in values.iter().enumerate() {
        if values[..i].contains(v) {
            return Err(ScaleError::Argument(format!(
                "{flag}: {v:?} is given twice"
            )));
        }
    }
    Ok(())
}

/// One point, measured by `measure`.
fn slots_point(
    setup: &ScaleSetup,
    policy: &str,
    timing: Timing,
    users: usize,
    measure: &mut dyn FnMut(&SlotsJob) -> Result<SlotsReport, String>,
) -> Result<SlotsPoint, ScaleError> {
    let job = SlotsJob {
        setup: SlotsSetup {
            size: (users, setup.uavs, setup.subchannels),
            policy: policy.to_owned(),
            timing,
            dense: false,
        },
        slots: (setup.user_slots / users as u64).clamp(10, 20_000),
        runs: setup.runs,
    };
    let r = measure(&job).map_err(|message| ScaleError::Point {
        job: format!("{policy}, {timing:?} timing, {users} users"),
        message,
    })?;
    Ok(SlotsPoint {
        policy: policy.to_owned(),
        timing: r.timing,
        path: r.path,
        users,
        slots: job.slots,
        slots_per_sec: r.slots_per_sec,
        us_per_user_slot: 1e6 / r.slots_per_sec / users as f64,
        peak_rss_mib: r.peak_rss_bytes.map(|b| b as f64 / 1048576.0),
    })
}

/// The label of a point's line.
fn line_of(p: &SlotsPoint) -> String {
    format!("{} {}", p.policy, p.timing.to_lowercase())
}

/// The least-squares slope of `ln(1/slots_per_sec)` on `ln(users)` per line, from 1000 users.
fn exponents(points: &[SlotsPoint]) -> Vec<(String, f64)> {
    let mut lines: Vec<String> = points.iter().map(line_of).collect();
    lines.dedup();
    lines
        .into_iter()
        .filter_map(|line| {
            let xy: Vec<(f64, f64)> = points
                .iter()
                .filter(|p| line_of(p) == line && p.users >= 1000)
                .map(|p| ((p.users as f64).ln(), -p.slots_per_sec.ln()))
                .collect();
            slope(&xy).map(|s| (line, s))
        })
        .collect()
}

/// The least-squares slope through `xy`; `None` under two distinct x.
pub fn slope(xy: &[(f64, f64)]) -> Option<f64> {
    let n = xy.len() as f64;
    let mx = xy.iter().map(|p| p.0).sum::<f64>() / n;
    let my = xy.iter().map(|p| p.1).sum::<f64>() / n;
    let sxx: f64 = xy.iter().map(|p| (p.0 - mx).powi(2)).sum();
    let sxy: f64 = xy.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    (xy.len() >= 2 && sxx > 0.0).then(|| sxy / sxx)
}

/// The CSV files, the JSON report and the three plots.
fn write(report: &ScaleReport, out: &mut StagedFolder) -> Result<(), OutputError> {
    write_csv(out, "scale.csv", &report.slots)?;
    let hold_rows: Vec<HoldRow> = report
        .hold
        .iter()
        .map(|h| HoldRow {
            pending: h.pending,
            events_per_sec: h.events_per_sec,
            binary_heap_events_per_sec: h.binary_heap_events_per_sec,
            speedup: h.speedup_over_binary_heap,
        })
        .collect();
    write_csv(out, "hold.csv", &hold_rows)?;
    let json = serde_json::to_vec_pretty(report)
        .map_err(|e| io_at(out.dir())(std::io::Error::other(e)))?;
    out.write("scale.json", &json)?;
    plot_slots(report, out)?;
    plot_hold(report, out)
}

/// One row of `hold.csv`.
#[derive(Serialize)]
struct HoldRow {
    pending: u32,
    events_per_sec: f64,
    binary_heap_events_per_sec: f64,
    speedup: f64,
}

/// `rows` as the CSV file `name` of the folder, with a header, written whole.
fn write_csv<T: Serialize>(
    out: &mut StagedFolder,
    name: &str,
    rows: &[T],
) -> Result<(), OutputError> {
    let bytes = csv_bytes(rows, &out.dir().join(name))?;
    out.write(name, &bytes)
}

/// One log-log line per policy and timing of `value` against users.
fn user_series(report: &ScaleReport, value: impl Fn(&SlotsPoint) -> Option<f64>) -> Vec<Series> {
    let mut lines: Vec<String> = report.slots.iter().map(line_of).collect();
    lines.dedup();
    lines
        .iter()
        .enumerate()
        .map(|(k, line)| Series {
            label: line.clone(),
            points: report
                .slots
                .iter()
                .filter(|p| &line_of(p) == line)
                .filter_map(|p| Some(((p.users as f64).log10(), value(p)?.log10())))
                .collect(),
            color: PALETTE[(k / 2) % PALETTE.len()],
            width: 2,
            error_bars: Vec::new(),
            dashed: k % 2 == 1,
        })
        .collect()
}

/// A chart over `series` with ranges padded around the points.
fn chart(title: &str, x_label: &str, y_label: &str, series: Vec<Series>) -> Chart {
    let xs = range(series.iter().flat_map(|s| s.points.iter().map(|p| p.0)));
    let ys = range(series.iter().flat_map(|s| s.points.iter().map(|p| p.1)));
    let (px, py) = (0.05 * (xs.1 - xs.0).max(0.1), 0.08 * (ys.1 - ys.0).max(0.1));
    Chart {
        title: title.into(),
        x_label: x_label.into(),
        y_label: y_label.into(),
        x_range: (xs.0 - px, xs.1 + px),
        y_range: (ys.0 - py, ys.1 + py),
        series,
        square: false,
    }
}

fn plot_slots(report: &ScaleReport, out: &mut StagedFolder) -> Result<(), OutputError> {
    let mut series = user_series(report, |p| Some(p.slots_per_sec));
    // The slope of linear work (slots/s ∝ 1/users), through the first line's largest point.
    if let Some(&(x, y)) = series.first().and_then(|s| s.points.last()) {
        let x0 = series[0].points.first().map_or(x - 1.0, |p| p.0);
        series.push(Series {
            label: "linear in users (slope -1)".into(),
            points: vec![(x0, y + (x - x0)), (x, y)],
            color: LIGHT_GREY,
            width: 1,
            error_bars: Vec::new(),
            dashed: true,
        });
    }
    let c = chart(
        "Environment slots per second against users",
        "log10 users",
        "log10 slots per second",
        series,
    );
    save_in(out, "slots", &c)?;
    let c = chart(
        "Peak memory against users",
        "log10 users",
        "log10 peak resident memory (MiB)",
        user_series(report, |p| p.peak_rss_mib),
    );
    save_in(out, "memory", &c)
}

fn plot_hold(report: &ScaleReport, out: &mut StagedFolder) -> Result<(), OutputError> {
    let line = |label: &str, k: usize, v: &dyn Fn(&HoldReport) -> f64| Series {
        label: label.into(),
        points: report
            .hold
            .iter()
            .map(|h| (f64::from(h.pending).log10(), (v(h) / 1e6).log10()))
            .collect(),
        color: PALETTE[k],
        width: 2,
        error_bars: Vec::new(),
        dashed: k == 1,
    };
    let series = vec![
        line("ntnsim kernel (ladder queue)", 0, &|h| h.events_per_sec),
        line("std BinaryHeap, same runs", 1, &|h| {
            h.binary_heap_events_per_sec
        }),
    ];
    let c = chart(
        "Hold model: events per second against pending events",
        "log10 pending events",
        "log10 million events per second",
        series,
    );
    save_in(out, "hold", &c)
}
