//! `ntnsim run`: one scenario, its result folder, and what it printed.

use std::path::{Path, PathBuf};
use std::time::Instant;

use clap::Args;
use ntnsim_agents::PolicySpec;
use ntnsim_engine::Record;
use ntnsim_experiment::output::{OutputError, refuse_existing};
use ntnsim_experiment::progress::Progress;
use ntnsim_experiment::run::folder::RunWriter;
use ntnsim_experiment::run::{RunSink, SlotRow, Summary, run_streaming};

use super::{Failure, ScenarioArgs, blamed, default_out, parse_policy, say};
use crate::progress::Bar;

/// Runs shorter than this many slots show no bar.
const BAR_FROM_SLOTS: u64 = 10_000;

#[derive(Args, Debug)]
pub(crate) struct RunArgs {
    #[command(flatten)]
    scenario: ScenarioArgs,
    /// The result folder (default: results/<scenario name>).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Replace an existing result folder.
    #[arg(long)]
    force: bool,
    #[arg(long, value_parser = parse_policy, help = super::policy_help())]
    policy: Option<PolicySpec>,
}

pub(crate) fn execute(a: RunArgs, quiet: bool) -> Result<(), Failure> {
    let mut s = a.scenario.load()?;
    if let Some(p) = a.policy {
        s.policy = p;
    }
    let out = a.out.clone().unwrap_or_else(|| default_out(&s));
    refuse_existing(&out, a.force).map_err(blamed)?;
    let start = Instant::now();
    let mut writer = RunWriter::new(&out, a.force, &s).map_err(blamed)?;
    // A long run shows how far it is (the rows stream to disk; an interrupted run leaves no
    // result folder, and its staging folder is cleared by the next run to the same place).
    let bar = Bar::slots(quiet || s.world.horizon_slots < BAR_FROM_SLOTS);
    bar.start(s.world.horizon_slots, 0);
    let record = writer.wants_rows();
    let mut sink = Watched {
        writer: &mut writer,
        bar: &bar,
    };
    let sink: Option<&mut dyn RunSink> = if record { Some(&mut sink) } else { None };
    let result = run_streaming(&s, s.seed, sink);
    bar.finish();
    let result = result.map_err(blamed)?;
    let folder = writer.finish(&s, &result).map_err(blamed)?;
    if result.trace_dropped > 0 {
        eprintln!(
            "note: trace.jsonl holds the first {} events; {} more were not recorded (raise record.trace_limit)",
            result.trace_kept, result.trace_dropped
        );
    }
    let wall_s = start.elapsed().as_secs_f64();
    say(
        quiet,
        render(&s.name, &result.summary, wall_s, &folder, s.record.plots),
    );
    Ok(())
}

/// The run's folder, a slot of the bar per slot.
struct Watched<'a> {
    writer: &'a mut RunWriter,
    bar: &'a Bar,
}

impl RunSink for Watched<'_> {
    fn slot(&mut self, rows: &[SlotRow]) -> Result<(), OutputError> {
        self.bar.advance(1);
        self.writer.slot(rows)
    }

    fn events(&mut self, events: &[Record]) -> Result<(), OutputError> {
        self.writer.events(events)
    }
}

/// A finished run, with the folder it wrote.
fn render(name: &str, m: &Summary, wall_s: f64, folder: &Path, plots: bool) -> String {
    let mut out = format!(
        "{name}: {} slots with the {} policy, seed {}\n",
        m.slots, m.policy, m.seed
    );
    out += &format!("  mean slot AoI        {:.3} slots\n", m.mean_slot_aoi);
    out += &format!("  mean continuous AoI  {:.3} s\n", m.mean_continuous_aoi_s);
    out += &format!(
        "  tasks completed      {} of {}\n",
        m.tasks_completed, m.tasks_generated
    );
    out += &format!("  fingerprint          {}\n", m.fingerprint);
    out += &format!("  wall time            {wall_s:.2} s\n");
    out += &format!(
        "results in {}/ (summary.json, slots.csv, scenario.ron)\n",
        folder.display()
    );
    if plots {
        out += &format!(
            "plots in {0}/aoi.png and {0}/trajectories.png (and .svg)\n",
            folder.display()
        );
    }
    out
}
