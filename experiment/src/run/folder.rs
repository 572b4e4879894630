//! A run's result folder: the resolved scenario, the summary, the per-slot table streamed as
//! the run goes, the trace and the plots, staged and moved into place whole; and the plots of
//! such a folder redrawn from its files (`ntnsim plot`).

use std::path::{Path, PathBuf};

use super::RunOutput;
use super::plots::{PlotSampler, TrackPoint, plot_run};
use super::rows::SlotRow;
use crate::output::{OutputError, StagedFolder, io_at};
use crate::scenario::Scenario;

/// The files of a run folder.
pub const RUN_FILES: [&str; 3] = ["scenario.ron", "summary.json", "slots.csv"];

/// A run's folder being written: the per-slot rows stream into `slots.csv` as the run goes,
/// the rest is written by [`RunWriter::finish`], which moves the folder into place.
pub struct RunWriter {
    folder: StagedFolder,
    csv: Option<csv::Writer<std::io::BufWriter<std::fs::File>>>,
    plots: Option<PlotSampler>,
}

impl RunWriter {
    /// Starts the folder `target` (an existing one is replaced only if `force` and ntnsim's).
    pub fn new(target: &Path, force: bool, scenario: &Scenario) -> Result<RunWriter, OutputError> {
        let folder = StagedFolder::new(target, force)?;
        let csv = if scenario.record.per_slot {
            let path = folder.path("slots.csv");
            let file = std::fs::File::create(&path).map_err(io_at(&path))?;
            Some(csv::Writer::from_writer(std::io::BufWriter::new(file)))
        } else {
            None
        };
        let plots = scenario.record.plots.then(PlotSampler::default);
        Ok(RunWriter { folder, csv, plots })
    }

    /// Whether the run should hand over its per-slot rows at all.
    pub fn wants_rows(&self) -> bool {
        self.csv.is_some() || self.plots.is_some()
    }

    /// One slot's rows.
    pub fn slot(&mut self, rows: &[SlotRow]) -> Result<(), OutputError> {
        if let Some(w) = self.csv.as_mut() {
            for r in rows {
                w.serialize(r).map_err(|source| OutputError::Csv {
                    path: self.folder.path("slots.csv"),
                    source,
                })?;
            }
        }
        if let Some(p) = self.plots.as_mut() {
            rows.iter().for_each(|r| p.push(TrackPoint::from(r)));
        }
        Ok(())
    }

    /// Writes the scenario, the summary, the trace and the plots, and moves the folder into
    /// place.
    pub fn finish(mut self, scenario: &Scenario, out: &RunOutput) -> Result<PathBuf, OutputError> {
        let folder = &self.folder;
        if let Some(w) = self.csv.take() {
            let path = folder.path("slots.csv");
            let file = w
                .into_inner()
                .map_err(|e| io_at(&path)(e.into_error()))?
                .into_inner()
                .map_err(|e| io_at(&path)(e.into_error()))?;
            file.sync_all().map_err(io_at(&path))?;
        }
        folder.write("scenario.ron", scenario.to_ron().as_bytes())?;
        let json_error = |name: &str, e: serde_json::Error| OutputError::Io {
            path: folder.path(name),
            source: e.into(),
        };
        let mut summary = serde_json::to_string_pretty(&out.summary)
            .map_err(|e| json_error("summary.json", e))?;
        summary.push('\n');
        folder.write("summary.json", summary.as_bytes())?;
        if scenario.record.trace {
            let mut lines = Vec::new();
            for r in &out.trace {
                serde_json::to_writer(&mut lines, r).map_err(|e| json_error("trace.jsonl", e))?;
                lines.push(b'\n');
            }
            folder.write("trace.jsonl", &lines)?;
        }
        if let Some(p) = &self.plots {
            plot_run(p.points(), &scenario.world.area, &|name| folder.path(name))?;
        }
        self.folder.commit()
    }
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
    let mut points = PlotSampler::default();
    for row in reader.deserialize() {
        points.push(row.map_err(|source| OutputError::Csv {
            path: csv_path.clone(),
            source,
        })?);
    }
    plot_run(points.points(), &scenario.world.area, &|name| {
        folder.join(name)
    })?;
    Ok(
        ["aoi.png", "aoi.svg", "trajectories.png", "trajectories.svg"]
            .iter()
            .map(|n| folder.join(n))
            .collect(),
    )
}
