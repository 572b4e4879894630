//! The paper's Fig. `trajectory`: the UAV-BSs' tracks and four users' over one episode of the
//! reproduction setup with 20 users and 2 UAVs (the paper's example), with the HAP, each
//! track's start and end, played by the paper's MADDPG where the report has it (a full-action
//! learner: its velocity is its own output) — else MaxAge — on the report's first seed.

use std::collections::BTreeMap;
use std::path::Path;

use ntnsim_engine::SeedPlan;
use ntnsim_experiment::output::OutputError;
use ntnsim_experiment::plot::{Chart, PALETTE, Rgb as RGBColor, Series, range, save};
use ntnsim_experiment::run::{Entity, RunSink, SlotRow, run_streaming};
use ntnsim_experiment::scenario::PolicySpec;

use crate::ReproduceError;
use crate::figures::{REPORT_MASTER, Setup};

/// The paper's example: 20 users, of which 4 are drawn.
pub const USERS: u32 = 20;
/// The users drawn.
pub const DRAWN: u32 = 4;

/// Collects the tracks of the UAVs and of the first [`DRAWN`] users.
#[derive(Default)]
struct Tracks(BTreeMap<(bool, u32), Vec<(f64, f64)>>);

impl RunSink for Tracks {
    fn slot(&mut self, rows: &[SlotRow]) -> Result<(), OutputError> {
        for r in rows {
            let uav = r.entity == Entity::Uav;
            if uav || r.id < DRAWN {
                self.0.entry((uav, r.id)).or_default().push((r.x_m, r.y_m));
            }
        }
        Ok(())
    }
}

/// A marker: one point drawn as a dot with a vertical bar of half-height `bar` (zero: a dot).
fn marker(label: &str, at: (f64, f64), bar: f64, color: RGBColor) -> Series {
    Series {
        label: label.to_owned(),
        points: vec![at],
        color,
        width: 1,
        error_bars: vec![(at.0, at.1 - bar, at.1 + bar)],
        dashed: false,
    }
}

/// The tracks and the HAP on the square around them: UAVs thick, users dashed, each its own
/// colour, each track's start a dot and its end a bar, the HAP a black dot.
fn chart(tracks: &BTreeMap<(bool, u32), Vec<(f64, f64)>>, hap: (f64, f64)) -> Chart {
    let all = || tracks.values().flatten().copied().chain([hap]);
    let (x0, x1) = range(all().map(|p| p.0));
    let (y0, y1) = range(all().map(|p| p.1));
    let side = (x1 - x0).max(y1 - y0).max(1.0) * 1.1;
    let (cx, cy) = ((x0 + x1) / 2.0, (y0 + y1) / 2.0);
    let mut series: Vec<Series> = Vec::new();
    for (&(uav, id), points) in tracks {
        let color = PALETTE[(id as usize + if uav { 0 } else { 2 }) % PALETTE.len()];
        series.push(Series {
            label: if uav {
                format!("UAV {id}")
            } else {
                format!("user {id}")
            },
            points: points.clone(),
            color,
            width: if uav { 3 } else { 2 },
            error_bars: Vec::new(),
            dashed: !uav,
        });
        if let (Some(&start), Some(&end)) = (points.first(), points.last()) {
            series.push(marker("", start, 0.0, color));
            series.push(marker("", end, side / 60.0, color));
        }
    }
    series.push(marker("HAP", hap, 0.0, RGBColor(0, 0, 0)));
    Chart {
        title: String::new(),
        x_label: "x (m)".into(),
        y_label: "y (m)".into(),
        x_range: (cx - side / 2.0, cx + side / 2.0),
        y_range: (cy - side / 2.0, cy + side / 2.0),
        series,
        square: true,
    }
}

/// Plays the episode with `policy` and draws it to `stem.png` / `stem.svg`; returns the
/// policy's name and the seed.
pub fn draw(
    policy: PolicySpec,
    horizon_slots: Option<u64>,
    stem: &Path,
) -> Result<(String, u64), ReproduceError> {
    let mut s = Setup::Calibrated.scenario()?;
    s = s.with_override("world.users.count", USERS.into())?;
    if let Some(h) = horizon_slots {
        s.world.horizon_slots = h;
    }
    s.policy = policy;
    let seed = SeedPlan::new(REPORT_MASTER).replication(0);
    let mut tracks = Tracks::default();
    run_streaming(&s, seed, Some(&mut tracks))?;
    let [hx, hy, _] = s.world.hap.position_m;
    let mut chart = chart(&tracks.0, (hx, hy));
    chart.title = format!(
        "UAV-BSs' and users' tracks ({} UAVs, {USERS} users, {DRAWN} drawn; dot: start, bar: end)",
        s.world.uavs.count
    );
    save(&chart, stem)?;
    Ok((crate::results::policy_label(&s.policy), seed))
}
