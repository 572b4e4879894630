//! `ntnsim sweep`: a scenario's sweep (or one shard of it) into its folder, resumably.

use ntnsim_experiment::threads::MAX_THREADS;
use std::path::{Path, PathBuf};
use std::time::Instant;

use clap::Args;
use ntnsim_experiment::sweep::plan::{Plan, plan};
use ntnsim_experiment::sweep::{Shard, run_sweep};

use super::{Failure, ScenarioArgs, bad, blamed, default_out, print_json, say};
use crate::progress::Bar;

#[derive(Args, Debug)]
pub(crate) struct SweepArgs {
    #[command(flatten)]
    scenario: ScenarioArgs,
    /// The sweep folder (default: results/<scenario name>); an unfinished one is resumed.
    #[arg(long)]
    out: Option<PathBuf>,
    /// Worker threads (default: every core). Results do not depend on it.
    #[arg(long, value_parser = clap::builder::RangedU64ValueParser::<usize>::new().range(1..=MAX_THREADS as u64))]
    threads: Option<usize>,
    /// Run only shard i of n (runs whose index is i mod n), e.g. 0/4.
    #[arg(long)]
    shard: Option<String>,
    /// Replace a folder that holds another sweep.
    #[arg(long)]
    force: bool,
    /// Run nothing into a folder: count the runs, time a few of them here (one thread), and
    /// print the CPU time the sweep needs and the job-array sizes for 10-minute and 1-hour tasks.
    #[arg(long, conflicts_with_all = ["shard", "force", "out"])]
    plan: bool,
    /// With --plan, how many runs to time (spread over the sweep, its first and last included).
    #[arg(long, default_value_t = 5, requires = "plan", value_parser = clap::builder::RangedU64ValueParser::<usize>::new().range(1..=1000))]
    plan_samples: usize,
    /// With --plan, print JSON instead of text.
    #[arg(long, requires = "plan")]
    json: bool,
}

pub(crate) fn execute(a: SweepArgs, quiet: bool) -> Result<(), Failure> {
    let s = a.scenario.load()?;
    if s.sweep.is_none() {
        return Err(bad(format!(
            "{}: has no sweep section; use `ntnsim run`",
            a.scenario.scenario.display()
        )));
    }
    if a.plan {
        let p = plan(&s, a.plan_samples).map_err(blamed)?;
        if a.json {
            return print_json(&p);
        }
        say(quiet, render_plan(&p));
        return Ok(());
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

/// A sweep's plan: its size, the timed runs, the CPU time, and array sizes.
fn render_plan(p: &Plan) -> String {
    let timed: Vec<String> = p
        .timed_indices
        .iter()
        .zip(&p.timed_s)
        .map(|(i, t)| format!("run {i}: {t:.3} s"))
        .collect();
    let most = p.timed_slots.iter().max().copied().unwrap_or(0);
    let mut text = format!(
        "{}: {} runs; timed here, one thread each (over at most their first {most} slots, \
         in proportion to their horizon): {}\n",
        p.scenario,
        p.runs,
        timed.join(", ")
    );
    text += &format!(
        "estimated CPU time: {:.0} s ({:.2} h) at {:.3} s a run\n",
        p.estimated_cpu_s,
        p.estimated_cpu_s / 3600.0,
        p.mean_run_s
    );
    for s in &p.suggestions {
        if s.tasks == 1 {
            text += &format!(
                "tasks of about {:.0} min: one is enough, no array (about {:.0} s)\n",
                s.target_task_s / 60.0,
                s.longest_task_s
            );
            continue;
        }
        text += &format!(
            "tasks of about {:.0} min: --array=0-{} and --shard ${{SLURM_ARRAY_TASK_ID}}/{} \
             (the longest about {:.0} s)\n",
            s.target_task_s / 60.0,
            s.tasks - 1,
            s.tasks,
            s.longest_task_s
        );
    }
    text
}
