//! A run's result folder: the resolved scenario, the summary, the per-slot table and plots.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::Deserialize;

use crate::output::{OutputError, StagedFolder, csv_bytes, io_at};
use crate::plot::{Chart, LIGHT_GREY, PALETTE, Series, range, save};
use crate::run::{Entity, RunOutput};
use crate::scenario::Scenario;

/// The files of a run folder.
pub const RUN_FILES: [&str; 3] = ["scenario.ron", "summary.json", "slots.csv"];

/// Writes a run's folder at `target` (atomically; an existing one only if `force`).
pub fn write_run(
    target: &Path,
    force: bool,
    scenario: &Scenario,
    out: &RunOutput,
) -> Result<PathBuf, OutputError> {
    let folder = StagedFolder::new(target, force)?;
    folder.write("scenario.ron", scenario.to_ron().as_bytes())?;
    let mut summary = serde_json::to_string_pretty(&out.summary).map_err(|e| OutputError::Io {
        path: folder.path("summary.json"),
        source: e.into(),
    })?;
    summary.push('\n');
    folder.write("summary.json", summary.as_bytes())?;
    if scenario.record.per_slot {
        let path = folder.path("slots.csv");
        folder.write("slots.csv", &csv_bytes(&out.rows, &path)?)?;
    }
    if scenario.record.trace {
        let mut lines = Vec::new();
        for r in &out.trace {
            serde_json::to_writer(&mut lines, r).map_err(|e| OutputError::Io {
                path: folder.path("trace.jsonl"),
                source: e.into(),
            })?;
            lines.push(b'\n');
        }
        folder.write("trace.jsonl", &lines)?;
    }
    if scenario.record.plots {
        let points: Vec<TrackPoint> = out.rows.iter().map(TrackPoint::from).collect();
        plot_run(&points, &scenario.world.area, &|name| folder.path(name))?;
    }
    folder.commit()
}

/// The part of a per-slot row the plots need.
#[derive(Debug, Clone, Deserialize)]
pub struct TrackPoint {
    /// The slot.
    pub slot: u64,
    /// `user` or `uav`.
    pub entity: Entity,
    /// The id.
    pub id: u32,
    /// x, m.
    pub x_m: f64,
    /// y, m.
    pub y_m: f64,
    /// The slot AoI (users).
    pub slot_aoi: Option<u64>,
}

impl From<&crate::run::SlotRow> for TrackPoint {
    fn from(r: &crate::run::SlotRow) -> Self {
        TrackPoint {
            slot: r.slot,
            entity: r.entity,
            id: r.id,
            x_m: r.x_m,
            y_m: r.y_m,
            slot_aoi: r.slot_aoi,
        }
    }
}

/// Draws `aoi` and `trajectories` (PNG and SVG) from per-slot points; `path(name)` says where.
pub fn plot_run(
    points: &[TrackPoint],
    area: &ntnsim_models::geometry::Area,
    path: &dyn Fn(&str) -> PathBuf,
) -> Result<(), OutputError> {
    let mut per_slot: BTreeMap<u64, (f64, u64)> = BTreeMap::new();
    let mut users: BTreeMap<u32, Vec<(f64, f64)>> = BTreeMap::new();
    let mut tracks: BTreeMap<(bool, u32), Vec<(f64, f64)>> = BTreeMap::new();
    for p in points {
        let is_uav = p.entity == Entity::Uav;
        tracks
            .entry((is_uav, p.id))
            .or_default()
            .push((p.x_m, p.y_m));
        if let Some(a) = p.slot_aoi {
            let e = per_slot.entry(p.slot).or_insert((0.0, 0));
            e.0 += a as f64;
            e.1 += 1;
            users
                .entry(p.id)
                .or_default()
                .push((p.slot as f64, a as f64));
        }
    }
    let mean: Vec<(f64, f64)> = per_slot
        .iter()
        .map(|(s, (sum, n))| (*s as f64, sum / *n as f64))
        .collect();
    let mut series: Vec<Series> = users
        .values()
        .take(12)
        .map(|pts| Series {
            label: String::new(),
            points: pts.clone(),
            color: LIGHT_GREY,
            width: 1,
            error_bars: vec![],
        })
        .collect();
    series.push(Series {
        label: "mean over users".into(),
        points: mean.clone(),
        color: PALETTE[0],
        width: 3,
        error_bars: vec![],
    });
    let all_y = users.values().flatten().map(|p| p.1);
    let aoi = Chart {
        title: "Age of information".into(),
        x_label: "slot".into(),
        y_label: "slot AoI (slots)".into(),
        x_range: range(mean.iter().map(|p| p.0)),
        y_range: (0.0, range(all_y).1.max(1.0)),
        series,
        square: false,
    };
    save(&aoi, &path("aoi"))?;
    plot_trajectories(&tracks, area, &path("trajectories"))
}

/// Every user's track in grey and every UAV's in its colour, on the area, into `stem`.
fn plot_trajectories(
    tracks: &BTreeMap<(bool, u32), Vec<(f64, f64)>>,
    area: &ntnsim_models::geometry::Area,
    stem: &Path,
) -> Result<(), OutputError> {
    let mut series = Vec::new();
    for ((is_uav, id), pts) in tracks {
        if *is_uav {
            series.push(Series {
                label: format!("uav{id}"),
                points: pts.clone(),
                color: PALETTE[*id as usize % PALETTE.len()],
                width: 3,
                error_bars: vec![],
            });
        } else {
            series.push(Series {
                label: String::new(),
                points: pts.clone(),
                color: LIGHT_GREY,
                width: 1,
                error_bars: vec![],
            });
        }
    }
    // Users first, UAVs on top.
    series.sort_by_key(|s| !s.label.is_empty());
    let map = Chart {
        title: "Trajectories (users grey, UAVs in colour)".into(),
        x_label: "x (m)".into(),
        y_label: "y (m)".into(),
        x_range: (0.0, area.width_m),
        y_range: (0.0, area.height_m),
        series,
        square: true,
    };
    save(&map, stem)
}

/// Redraws the plots of a run folder from its files (`ntnsim plot`).
pub fn replot(folder: &Path) -> Result<Vec<PathBuf>, OutputError> {
    let scenario_path = folder.join("scenario.ron");
    let text = std::fs::read_to_string(&scenario_path).map_err(io_at(&scenario_path))?;
    let scenario = Scenario::parse(&text, &scenario_path.display().to_string()).map_err(|e| {
        OutputError::Plot {
            path: scenario_path.clone(),
            message: e.to_string(),
        }
    })?;
    let csv_path = folder.join("slots.csv");
    let mut reader = csv::Reader::from_path(&csv_path).map_err(|source| OutputError::Csv {
        path: csv_path.clone(),
        source,
    })?;
    let mut points = Vec::new();
    for row in reader.deserialize() {
        points.push(row.map_err(|source| OutputError::Csv {
            path: csv_path.clone(),
            source,
        })?);
    }
    plot_run(&points, &scenario.world.area, &|name| folder.join(name))?;
    Ok(
        ["aoi.png", "aoi.svg", "trajectories.png", "trajectories.svg"]
            .iter()
            .map(|n| folder.join(n))
            .collect(),
    )
}
