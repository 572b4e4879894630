//! `ntnsim plot`: the plots of a run's, a sweep's or a generalist training's folder redrawn
//! from its files.

use std::path::PathBuf;

use clap::Args;

use super::{Failure, blamed, say};

#[derive(Args, Debug)]
pub(crate) struct PlotArgs {
    /// A result folder (a run's, a sweep's, a generalist training's).
    results: PathBuf,
}

pub(crate) fn execute(a: PlotArgs, quiet: bool) -> Result<(), Failure> {
    let files = if a.results.join("sweep.ron").exists() {
        ntnsim_experiment::sweep::refresh(&a.results).map_err(blamed)?
    } else if a.results.join("curve.csv").exists() && a.results.join("suite.ron").exists() {
        ntnsim_experiment::suite::training::replot(&a.results).map_err(blamed)?
    } else {
        ntnsim_experiment::run::folder::replot(&a.results).map_err(blamed)?
    };
    for f in files {
        say(quiet, format!("{}\n", f.display()));
    }
    Ok(())
}
