//! The plot of a sweep folder (`sweep.png`/`.svg`): mean slot AoI against the first axis, one
//! line per combination of the others, with 95 % intervals over replications.

use std::collections::BTreeMap;
use std::path::PathBuf;

use super::{SweepError, SweepRecord, value_text};
use crate::output::Listing;
use crate::plot::{Chart, PALETTE, Series, range, save_in};
use crate::stats::mean_ci95;

/// AoI against the first axis, one line per combination of the others, with 95 % intervals
/// over replications; returns the files drawn.
pub(crate) fn plot_sweep(
    axes: &[String],
    records: &[SweepRecord],
    folder: &mut dyn Listing,
) -> Result<Vec<PathBuf>, SweepError> {
    let mut groups: BTreeMap<String, BTreeMap<String, (f64, Vec<f64>)>> = BTreeMap::new();
    for (i, r) in records.iter().enumerate() {
        let x_value = &r.point.values[0];
        let x = x_value.as_f64().unwrap_or(i as f64);
        let label: Vec<String> = axes
            .iter()
            .zip(&r.point.values)
            .skip(1)
            .map(|(a, v)| format!("{a} = {}", value_text(v)))
            .collect();
        let aoi = r.summary.mean_slot_aoi;
        let e = groups
            .entry(label.join(", "))
            .or_default()
            .entry(value_text(x_value))
            .or_insert((x, vec![]));
        e.1.push(aoi);
    }
    let mut series = Vec::new();
    for (k, (label, pts)) in groups.iter().enumerate() {
        let mut points: Vec<(f64, f64, f64)> = pts
            .values()
            .map(|(x, ys)| {
                let (m, h) = mean_ci95(ys);
                (*x, m, h)
            })
            .collect();
        points.sort_by(|a, b| a.0.total_cmp(&b.0));
        series.push(Series {
            label: if label.is_empty() {
                "mean slot AoI".into()
            } else {
                label.clone()
            },
            points: points.iter().map(|p| (p.0, p.1)).collect(),
            color: PALETTE[k % PALETTE.len()],
            width: 2,
            error_bars: points.iter().map(|p| (p.0, p.1 - p.2, p.1 + p.2)).collect(),
            dashed: false,
        });
    }
    let ys = series
        .iter()
        .flat_map(|s| s.error_bars.iter().flat_map(|e| [e.1, e.2]));
    let (lo, hi) = range(ys);
    let xs = range(series.iter().flat_map(|s| s.points.iter().map(|p| p.0)));
    let pad = (xs.1 - xs.0).abs() * 0.05;
    let chart = Chart {
        title: format!("AoI against {}", axes[0]),
        x_label: axes[0].clone(),
        y_label: "mean slot AoI (slots), 95 % CI".into(),
        x_range: (xs.0 - pad, xs.1 + pad),
        y_range: ((lo - 0.05 * (hi - lo)).max(0.0), hi + 0.05 * (hi - lo)),
        series,
        square: false,
    };
    save_in(folder, "sweep", &chart)?;
    Ok(vec![folder.file("sweep.png")?, folder.file("sweep.svg")?])
}
