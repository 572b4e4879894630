//! `paired.csv`: a sweep seeded per replication (`seeds: PerReplication`) compared point by
//! point. Every combination of axis values ran on the same seeds, so its difference from the
//! first combination is paired replication by replication: the mean difference and the
//! standard error of the differences (common random numbers), beside each combination's own
//! mean and standard error.

use std::path::PathBuf;

use super::{SweepRecord, value_text};
use crate::output::{Listing, OutputError, csv_bytes, write_atomic};
use crate::stats::{mean_se, paired_difference};

/// One combination's line.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
struct PairedRow {
    combination: String,
    replications: usize,
    mean_slot_aoi: f64,
    std_error: f64,
    difference_from_first: f64,
    difference_std_error: f64,
    difference_percent: f64,
}

/// The combinations of `records` (in index order, replications innermost), each one's slot AoI
/// per replication.
fn combinations(records: &[SweepRecord], axes: &[String]) -> Vec<(String, Vec<f64>)> {
    let mut out: Vec<(String, Vec<f64>)> = Vec::new();
    for r in records {
        let label: Vec<String> = axes
            .iter()
            .zip(&r.point.values)
            .map(|(a, v)| format!("{a}={}", value_text(v)))
            .collect();
        let label = label.join(" ");
        let aoi = r.summary.mean_slot_aoi;
        match out.last_mut() {
            Some((l, xs)) if *l == label => xs.push(aoi),
            _ => out.push((label, vec![aoi])),
        }
    }
    out
}

/// Writes `paired.csv` into `folder` (records must be the whole sweep, in index order) and
/// returns its path; a sweep of no runs has none.
pub(crate) fn write_paired(
    folder: &mut dyn Listing,
    records: &[SweepRecord],
    axes: &[String],
) -> Result<Option<PathBuf>, OutputError> {
    let combos = combinations(records, axes);
    let Some((_, first)) = combos.first() else {
        return Ok(None);
    };
    let (first_mean, _) = mean_se(first);
    let rows: Vec<PairedRow> = combos
        .iter()
        .map(|(label, xs)| {
            let (mean, se) = mean_se(xs);
            let (d, d_se) = paired_difference(xs, first);
            PairedRow {
                combination: label.clone(),
                replications: xs.len(),
                mean_slot_aoi: mean,
                std_error: se,
                difference_from_first: d,
                difference_std_error: d_se,
                difference_percent: 100.0 * d / first_mean,
            }
        })
        .collect();
    let path = folder.file("paired.csv")?;
    write_atomic(&path, &csv_bytes(&rows, &path)?)?;
    Ok(Some(path))
}
