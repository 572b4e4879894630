//! `ntnsim sweep`: a scenario's sweep (or one shard of it) into its folder, resumably.

use std::path::{Path, PathBuf};
use std::time::Instant;

use clap::Args;
use ntnsim_experiment::sweep::{Shard, run_sweep};

use super::{Failure, ScenarioArgs, bad, blamed, default_out, say};
use crate::progress::Bar;

#[derive(Args, Debug)]
pub(crate) struct SweepArgs {
    #[command(flatten)]
    scenario: ScenarioArgs,
    /// The sweep folder (default: results/<scenario name>); an unfinished one is resumed.
    #[arg(long)]
    out: Option<PathBuf>,
    /// Worker threads (default: every core). Results do not depend on it.
    #[arg(long, value_parser = clap::builder::RangedU64ValueParser::<usize>::new().range(1..=1024))]
    threads: Option<usize>,
    /// Run only shard i of n (runs whose index is i mod n), e.g. 0/4.
    #[arg(long)]
    shard: Option<String>,
    /// Replace a folder that holds another sweep.
    #[arg(long)]
    force: bool,
}

pub(crate) fn execute(a: SweepArgs, quiet: bool) -> Result<(), Failure> {
    let s = a.scenario.load()?;
    if s.sweep.is_none() {
        return Err(bad(format!(
            "{}: has no sweep section; use `ntnsim run`",
            a.scenario.scenario.display()
        )));
    }
    let shard: Option<Shard> = a
        .shard
        .as_deref()
        .map(str::parse)
        .transpose()
        .map_err(bad)?;
    let out = a.out.clone().unwrap_or_else(|| default_out(&s));
    let start = Instant::now();
    let bar = Bar::runs(quiet);
    let (done, found) = run_sweep(&s, &out, shard, a.threads, a.force, &bar).map_err(blamed)?;
    let wall_s = start.elapsed().as_secs_f64();
    say(quiet, render(&s.name, done, found, wall_s, &out));
    Ok(())
}

/// A finished sweep (or shard of one).
fn render(name: &str, done: usize, found: usize, wall_s: f64, out: &Path) -> String {
    let mut text = String::new();
    if found > 0 {
        text += &format!("resumed: {found} runs were already done\n");
    }
    text += &format!("{name}: {done} runs in {wall_s:.1} s\n");
    text += &format!(
        "results in {}/sweep.csv (one row per run), plot in {}/sweep.png\n",
        out.display(),
        out.display()
    );
    text
}
