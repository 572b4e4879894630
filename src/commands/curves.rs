//! `ntnsim curves`: the learning curves of training folders on one chart.

use std::path::PathBuf;

use clap::Args;
use ntnsim_experiment::output::OutputError;
use ntnsim_experiment::plot::with_suffix;
use ntnsim_experiment::train::{plot_curves, read_curve};

use super::{Failure, bad, blamed, say};

#[derive(Args, Debug)]
pub(crate) struct CurvesArgs {
    /// Folders written by `ntnsim train`.
    #[arg(required = true)]
    folders: Vec<PathBuf>,
    /// The chart's path without extension (.png and .svg are written).
    #[arg(long)]
    out: PathBuf,
    /// Replace an existing chart.
    #[arg(long)]
    force: bool,
}

pub(crate) fn execute(a: CurvesArgs, quiet: bool) -> Result<(), Failure> {
    let curves = a
        .folders
        .iter()
        .map(|f| read_curve(f))
        .collect::<Result<Vec<_>, _>>()
        .map_err(|e| bad(e.to_string()))?;
    // A missing folder for the chart is made, as `channel --plot` makes its own.
    if let Some(parent) = a.out.parent().filter(|p| !p.as_os_str().is_empty())
        && !parent.is_dir()
    {
        std::fs::create_dir_all(parent).map_err(|e| bad(format!("{}: {e}", parent.display())))?;
    }
    for ext in [".png", ".svg"] {
        let file = with_suffix(&a.out, ext);
        if file.is_dir() {
            return Err(bad(format!(
                "{}: is a folder, not a chart; give --out another name",
                file.display()
            )));
        }
        if std::fs::symlink_metadata(&file).is_ok() && !a.force {
            return Err(blamed(OutputError::Exists(file)));
        }
    }
    plot_curves(&curves, &a.out).map_err(blamed)?;
    say(quiet, format!("{0}.png, {0}.svg\n", a.out.display()));
    Ok(())
}
