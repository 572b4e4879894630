//! A run's plots: the AoI of every user and their mean against the slot (`aoi`), and the
//! trajectories of users and UAVs on the area (`trajectories`), from the per-slot rows,
//! sampled so that a plot's memory does not grow with the horizon.

use std::collections::BTreeMap;

use serde::Deserialize;

use super::rows::{Entity, SlotRow};
use crate::output::{Listing, OutputError};
use crate::plot::{Chart, LIGHT_GREY, PALETTE, Series, range, save_in};

/// The most slots a run's plots draw: longer runs are sampled every `k`-th slot, `k` a power of
/// two that doubles as the run goes, so a plot's memory does not grow with the horizon.
pub(crate) const MAX_PLOT_SLOTS: u64 = 4096;
/// The most points (entity × slot) kept for the plots, whatever the number of users.
pub(crate) const MAX_PLOT_POINTS: usize = 1 << 20;

/// The plotted points of a run, sampled to at most `MAX_PLOT_SLOTS` slots and
/// `MAX_PLOT_POINTS` points.
#[derive(Debug, Default)]
pub struct PlotSampler {
    points: Vec<TrackPoint>,
    stride: u64,
    slots: u64,
}

impl PlotSampler {
    /// Keeps `point` if its slot is sampled.
    pub fn push(&mut self, point: TrackPoint) {
        if !point.slot.is_multiple_of(self.stride.max(1)) {
            return;
        }
        let new_slot = self.points.last().is_none_or(|p| p.slot != point.slot);
        if new_slot {
            self.slots += 1;
            while self.slots > MAX_PLOT_SLOTS || self.points.len() > MAX_PLOT_POINTS {
                self.stride = self.stride.max(1) * 2;
                let stride = self.stride;
                self.points.retain(|p| p.slot.is_multiple_of(stride));
                let mut kept: Vec<u64> = self.points.iter().map(|p| p.slot).collect();
                kept.dedup();
                self.slots = kept.len() as u64 + u64::from(point.slot.is_multiple_of(stride));
            }
            if !point.slot.is_multiple_of(self.stride.max(1)) {
                return;
            }
        }
        self.points.push(point);
    }

    /// The kept points, in order.
    pub fn points(&self) -> &[TrackPoint] {
        &self.points
    }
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

impl From<&SlotRow> for TrackPoint {
    fn from(r: &SlotRow) -> Self {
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

/// The charts of a run, `aoi` and `trajectories`, from its per-slot points.
pub(crate) fn run_charts(
    points: &[TrackPoint],
    area: &ntnsim_models::geometry::Area,
) -> [(&'static str, Chart); 2] {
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
            dashed: false,
        })
        .collect();
    series.push(Series {
        label: "mean over users".into(),
        points: mean.clone(),
        color: PALETTE[0],
        width: 3,
        error_bars: vec![],
        dashed: false,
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
    [
        ("aoi", aoi),
        ("trajectories", trajectories_chart(&tracks, area)),
    ]
}

/// Draws a run's charts (PNG and SVG) into its folder, each listed in its manifest first.
pub fn plot_run(
    points: &[TrackPoint],
    area: &ntnsim_models::geometry::Area,
    folder: &mut dyn Listing,
) -> Result<(), OutputError> {
    for (stem, chart) in run_charts(points, area) {
        save_in(folder, stem, &chart)?;
    }
    Ok(())
}

/// The map of the tracks (keyed by whether a UAV's, and the id): users in grey, UAVs in
/// colour on top, on the area. `ntnsim run`'s `trajectories.png` and the Python env's
/// `render()` draw it.
pub fn trajectories_chart(
    tracks: &BTreeMap<(bool, u32), Vec<(f64, f64)>>,
    area: &ntnsim_models::geometry::Area,
) -> Chart {
    let mut series = Vec::new();
    for ((is_uav, id), pts) in tracks {
        let (label, color, width) = if *is_uav {
            (format!("uav{id}"), PALETTE[*id as usize % PALETTE.len()], 3)
        } else {
            (String::new(), LIGHT_GREY, 1)
        };
        series.push(Series {
            label,
            points: pts.clone(),
            color,
            width,
            error_bars: vec![],
            dashed: false,
        });
    }
    // Users first, UAVs on top.
    series.sort_by_key(|s| !s.label.is_empty());
    Chart {
        title: "Trajectories (users grey, UAVs in colour)".into(),
        x_label: "x (m)".into(),
        y_label: "y (m)".into(),
        x_range: (0.0, area.width_m),
        y_range: (0.0, area.height_m),
        series,
        square: true,
    }
}
