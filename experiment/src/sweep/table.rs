//! `sweep.csv`: one row per run of a sweep — its index, replication, seed, axis values and
//! the summary's results — rebuilt from the run records in index order, with `paired.csv`
//! and the plot where the sweep has them.

use std::path::{Path, PathBuf};

use serde_json::{Value, json};

use super::records::read_records;
use super::{SweepError, SweepRecord, value_text};
use crate::output::{FolderKind, Listing, OutputError, ResultFolder, write_atomic};
use crate::run::Summary;
use crate::scenario::{Scenario, SeedScheme};

/// A results column of `sweep.csv`: its name and how it reads the typed summary.
type Column = (&'static str, fn(&Summary) -> Value);

/// The results columns of `sweep.csv`.
const COLUMNS: [Column; 12] = [
    ("mean_slot_aoi", |s| json!(s.mean_slot_aoi)),
    ("mean_continuous_aoi_s", |s| json!(s.mean_continuous_aoi_s)),
    ("mean_peak_aoi_s", |s| json!(s.mean_peak_aoi_s)),
    ("tasks_generated", |s| json!(s.tasks_generated)),
    ("tasks_completed", |s| json!(s.tasks_completed)),
    ("terminated", |s| json!(s.terminated)),
    ("outages", |s| json!(s.outages)),
    ("fixed_failures", |s| json!(s.fixed_failures)),
    ("mean_user_power_fraction", |s| {
        json!(s.mean_user_power_fraction)
    }),
    ("mean_backhaul_power_fraction", |s| {
        json!(s.mean_backhaul_power_fraction)
    }),
    ("slots", |s| json!(s.slots)),
    ("fingerprint", |s| json!(s.fingerprint)),
];

/// The axes' paths of `base`'s sweep, outermost first.
pub(crate) fn axis_paths(base: &Scenario) -> Vec<String> {
    base.sweep
        .as_ref()
        .map(|s| s.axes.iter().map(|a| a.path.clone()).collect())
        .unwrap_or_default()
}

/// Writes `sweep.csv`, `paired.csv` (a sweep seeded per replication) and the plot (a sweep
/// with axes that records plots) into `folder`; returns the files written.
pub(crate) fn write_table(
    base: &Scenario,
    folder: &mut dyn Listing,
    records: &[SweepRecord],
) -> Result<Vec<PathBuf>, SweepError> {
    let axes = axis_paths(base);
    let path = folder.file("sweep.csv")?;
    let csv_err = |source| OutputError::Csv {
        path: path.clone(),
        source,
    };
    let mut w = csv::Writer::from_writer(Vec::new());
    let mut header = vec!["index".to_owned(), "replication".into(), "seed".into()];
    header.extend(axes.iter().cloned());
    header.extend(COLUMNS.iter().map(|(name, _)| (*name).to_owned()));
    w.write_record(&header).map_err(csv_err)?;
    for r in records {
        let mut row = vec![
            r.point.index.to_string(),
            r.point.replication.to_string(),
            r.point.seed.to_string(),
        ];
        row.extend(r.point.values.iter().map(value_text));
        row.extend(
            COLUMNS
                .iter()
                .map(|(_, column)| value_text(&column(&r.summary))),
        );
        w.write_record(&row).map_err(csv_err)?;
    }
    let bytes = w.into_inner().map_err(|e| OutputError::Io {
        path: path.clone(),
        source: e.into_error(),
    })?;
    write_atomic(&path, &bytes)?;
    let mut written = vec![path];
    if base
        .sweep
        .as_ref()
        .is_some_and(|s| s.seeds == SeedScheme::PerReplication)
    {
        written.extend(super::paired::write_paired(folder, records, &axes)?);
    }
    if base.record.plots && !axes.is_empty() {
        written.extend(super::plot::plot_sweep(&axes, records, folder)?);
    }
    Ok(written)
}

/// Rebuilds `sweep.csv` (and `paired.csv`, the plot) of a sweep folder from its run files;
/// returns the files written.
pub fn refresh(folder: &Path) -> Result<Vec<PathBuf>, SweepError> {
    let mut sweep = ResultFolder::open(folder, FolderKind::Sweep)?;
    let stamp = folder.join("sweep.ron");
    let text = std::fs::read_to_string(&stamp).map_err(|e| OutputError::Input {
        path: stamp.clone(),
        reason: format!("a sweep folder's description: {e}"),
    })?;
    let base = Scenario::parse(&text, &stamp.display().to_string())?;
    let records = read_records(folder, &base)?;
    write_table(&base, &mut sweep, &records)
}
