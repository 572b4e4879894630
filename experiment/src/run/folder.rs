//! A run's result folder: the resolved scenario, the summary, the per-slot table streamed as
//! the run goes, the trace and the plots, staged and moved into place whole; and the plots of
//! such a folder redrawn from its files (`ntnsim plot`).

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use ntnsim_engine::Record;

use super::RunOutput;
use super::plots::{PlotSampler, TrackPoint, plot_run};
use super::rows::{RunSink, SlotRow};
use crate::output::{FolderKind, OutputError, ResultFolder, StagedFolder, io_at};
use crate::scenario::Scenario;

/// A run's folder being written: the per-slot rows stream into `slots.csv` as the run goes,
/// the rest is written by [`RunWriter::finish`], which moves the folder into place.
pub struct RunWriter {
    folder: StagedFolder,
    /// `slots.csv`, streamed.
    csv: Option<(PathBuf, csv::Writer<BufWriter<File>>)>,
    /// `trace.jsonl`, streamed.
    trace: Option<(PathBuf, BufWriter<File>)>,
    plots: Option<PlotSampler>,
}

/// A file of the staging folder, listed, created for streaming.
fn streamed(
    folder: &mut StagedFolder,
    name: &str,
) -> Result<(PathBuf, BufWriter<File>), OutputError> {
    let path = folder.file(name)?;
    let file = File::create(&path).map_err(io_at(&path))?;
    Ok((path, BufWriter::new(file)))
}

/// Flushes a streamed file to the disk.
fn close(path: &Path, w: BufWriter<File>) -> Result<(), OutputError> {
    let file = w.into_inner().map_err(|e| io_at(path)(e.into_error()))?;
    file.sync_all().map_err(io_at(path))
}

impl RunWriter {
    /// Starts the folder `target` (an existing one is replaced only if `force` and ntnsim's).
    pub fn new(target: &Path, force: bool, scenario: &Scenario) -> Result<RunWriter, OutputError> {
        let mut folder = StagedFolder::new(target, force, FolderKind::Run)?;
        let csv = match scenario.record.per_slot {
            true => {
                let (path, w) = streamed(&mut folder, "slots.csv")?;
                Some((path, csv::Writer::from_writer(w)))
            }
            false => None,
        };
        let trace = match scenario.record.trace {
            true => Some(streamed(&mut folder, "trace.jsonl")?),
            false => None,
        };
        let plots = scenario.record.plots.then(PlotSampler::default);
        Ok(RunWriter {
            folder,
            csv,
            trace,
            plots,
        })
    }

    /// Whether the run should hand over what it records at all.
    pub fn wants_rows(&self) -> bool {
        self.csv.is_some() || self.plots.is_some() || self.trace.is_some()
    }
}

impl RunSink for RunWriter {
    fn events(&mut self, events: &[Record]) -> Result<(), OutputError> {
        if let Some((path, w)) = self.trace.as_mut() {
            for r in events {
                serde_json::to_writer(&mut *w, r).map_err(|e| io_at(path)(e.into()))?;
                w.write_all(b"\n").map_err(io_at(path))?;
            }
        }
        Ok(())
    }

    fn slot(&mut self, rows: &[SlotRow]) -> Result<(), OutputError> {
        if let Some((path, w)) = self.csv.as_mut() {
            for r in rows {
                w.serialize(r).map_err(|source| OutputError::Csv {
                    path: path.clone(),
                    source,
                })?;
            }
        }
        if let Some(p) = self.plots.as_mut() {
            rows.iter().for_each(|r| p.push(TrackPoint::from(r)));
        }
        Ok(())
    }
}

impl RunWriter {
    /// Writes the scenario, the summary and the plots, closes the streamed files, and moves
    /// the folder into place.
    pub fn finish(mut self, scenario: &Scenario, out: &RunOutput) -> Result<PathBuf, OutputError> {
        if let Some((path, w)) = self.csv.take() {
            let w = w.into_inner().map_err(|e| io_at(&path)(e.into_error()))?;
            close(&path, w)?;
        }
        if let Some((path, w)) = self.trace.take() {
            close(&path, w)?;
        }
        let folder = &mut self.folder;
        folder.write("scenario.ron", scenario.to_ron().as_bytes())?;
        let mut summary =
            serde_json::to_string_pretty(&out.summary).map_err(|e| OutputError::Io {
                path: PathBuf::from("summary.json"),
                source: e.into(),
            })?;
        summary.push('\n');
        folder.write("summary.json", summary.as_bytes())?;
        if let Some(p) = &self.plots {
            plot_run(p.points(), &scenario.world.area, folder)?;
        }
        self.folder.commit()
    }
}

/// Redraws the plots of a run folder from its files (`ntnsim plot`); returns the files drawn.
pub fn replot(folder: &Path) -> Result<Vec<PathBuf>, OutputError> {
    let mut run = ResultFolder::open(folder, FolderKind::Run)?;
    let not_a_run = |path: &Path, reason: String| OutputError::Input {
        path: path.to_owned(),
        reason,
    };
    let scenario_path = folder.join("scenario.ron");
    let text = std::fs::read_to_string(&scenario_path)
        .map_err(|e| not_a_run(&scenario_path, format!("a run folder's scenario: {e}")))?;
    let scenario = Scenario::parse(&text, &scenario_path.display().to_string())
        .map_err(|e| not_a_run(&scenario_path, e.to_string()))?;
    let csv_path = folder.join("slots.csv");
    let mut reader = csv::Reader::from_path(&csv_path).map_err(|e| {
        not_a_run(
            &csv_path,
            format!("no per-slot table to draw from (record.per_slot was off?): {e}"),
        )
    })?;
    let mut points = PlotSampler::default();
    for row in reader.deserialize() {
        points.push(row.map_err(|e| not_a_run(&csv_path, format!("not ntnsim's slots.csv: {e}")))?);
    }
    if points.points().is_empty() {
        return Err(not_a_run(&csv_path, "holds no rows to draw".into()));
    }
    plot_run(points.points(), &scenario.world.area, &mut run)?;
    Ok(
        ["aoi.png", "aoi.svg", "trajectories.png", "trajectories.svg"]
            .iter()
            .map(|n| folder.join(n))
            .collect(),
    )
}
