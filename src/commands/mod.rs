//! The commands: one module each, holding its flags, its call into the library and the text
//! it prints. What they share is here: the subcommand table, the scenario flags, and how an
//! error becomes an exit code ([`Failure`], decided by each error's [`Blame`]).

mod bench;
mod bound;
mod channel;
mod check;
mod compare;
mod curves;
mod export;
mod merge;
mod plot;
mod reproduce;
mod run;
mod suite;
mod sweep;
mod train;
mod train_generalist;

#[cfg(test)]
mod examples;

use std::path::{Path, PathBuf};

use clap::{Args, Parser, Subcommand};
use ntnsim_agents::PolicySpec;
use ntnsim_experiment::blame::Blame;
use ntnsim_experiment::scenario::Scenario;

/// Deterministic discrete-event simulator of hierarchical NOMA non-terrestrial networks.
///
/// Exit codes: 0 success, 2 bad input (scenario, arguments, an existing result folder),
/// 1 failure.
#[derive(Parser, Debug)]
#[command(name = "ntnsim", version, about, long_about = None)]
pub(crate) struct Cli {
    /// Print nothing but errors and warnings.
    #[arg(long, short, global = true)]
    pub(crate) quiet: bool,
    #[command(subcommand)]
    pub(crate) command: Command,
}

#[derive(Subcommand, Debug)]
pub(crate) enum Command {
    /// Run one scenario and write its result folder.
    ///
    /// Examples:
    ///   ntnsim run scenarios/paper.ron
    ///   ntnsim run scenarios/paper.ron --seed 7 --set world.uavs.count=3 --out results/three
    #[command(verbatim_doc_comment)]
    Run(run::RunArgs),
    /// Run a scenario's sweep (its axes × replications) in parallel, resumably.
    ///
    /// Examples:
    ///   ntnsim sweep scenarios/fig_hap_cpu.ron --threads 2
    ///   ntnsim sweep scenarios/fig_hap_cpu.ron --shard 0/4 --out shards/0   (one of 4 machines)
    #[command(verbatim_doc_comment)]
    Sweep(sweep::SweepArgs),
    /// Join shard folders of one sweep into one folder.
    ///
    /// Example: ntnsim merge shards/0 shards/1 shards/2 shards/3 --out results/fig_hap_cpu
    #[command(verbatim_doc_comment)]
    Merge(merge::MergeArgs),
    /// Validate a scenario and print it with every default filled in.
    ///
    /// Example: ntnsim check scenarios/paper.ron --set world.timing=Event
    #[command(verbatim_doc_comment)]
    Check(check::CheckArgs),
    /// Print the lower bound on the mean slot AoI that no policy beats on any seed.
    ///
    /// What it rests on, and its proof: docs/bound.md.
    ///
    /// Example: ntnsim bound scenarios/paper.ron --set world.users.count=20
    #[command(verbatim_doc_comment)]
    Bound(bound::BoundArgs),
    /// Print the scenario's channel at one geometry, or at each elevation of the tables.
    ///
    /// LoS probability, path loss with and without a line of sight, shadow fading, clutter
    /// and atmospheric losses, the mean gain; --plot draws every model side by side.
    ///
    /// Examples:
    ///   ntnsim channel scenarios/ntn_3gpp_urban.ron --elevation-deg 30 --json
    ///   ntnsim channel scenarios/paper.ron --distance-m 500 --height-m 250
    ///   ntnsim channel scenarios/ntn_3gpp_ka_rain.ron --link uav-hap --plot results/backhaul
    #[command(verbatim_doc_comment)]
    Channel(channel::ChannelArgs),
    /// Compare policies on the same (paired) seeds, beside the lower bound.
    ///
    /// Mean slot AoI ± standard error, the paired difference from the first policy ± its
    /// standard error, and the distance to the bound.
    ///
    /// Examples:
    ///   ntnsim compare scenarios/paper.ron --seeds 100
    ///   ntnsim compare scenarios/paper.ron --policy greedy --policy max_age --policy paper-maddpg
    #[command(verbatim_doc_comment)]
    Compare(compare::CompareArgs),
    /// Hold policies against every classical scheduler in every regime of a suite.
    ///
    /// A suite names worlds (small and large networks, Fixed mode, radio- and compute-limited);
    /// on paired held-out seeds it gives each regime's best classical scheduler, each policy's
    /// paired difference from it and a verdict (below, level, above).
    ///
    /// Examples:
    ///   ntnsim suite suites/regimes.ron --policy generalist --policy paper-shared
    ///   ntnsim suite suites/regimes.ron --policy generalist --regime fixed --markdown
    #[command(verbatim_doc_comment)]
    Suite(suite::SuiteArgs),
    /// Reproduce the paper's section V as REPORT.md; --calibrate chooses the setup.
    ///
    /// Every figure (per user count, with the paper's methods and the classical schedulers, in
    /// the calibrated reproduction setup, with MODEL.md's and the paper's literal setups as
    /// sensitivity rows), the trajectory and convergence figures, the table of AoI gaps and a
    /// claims table with rule-based verdicts. Resumable: run it again and it continues where it
    /// stopped.
    ///
    /// Examples:
    ///   ntnsim reproduce --calibrate --report docs/calibration   (about 2 minutes on 2 cores)
    ///   ntnsim reproduce --report docs/reproduction       (the committed report; about 50 minutes on 2 cores)
    ///   ntnsim reproduce --quick --out /tmp/repro         (seconds: the whole path, tiny)
    #[command(verbatim_doc_comment)]
    Reproduce(reproduce::ReproduceArgs),
    /// Train MADDPG or P2P-VFRL on a scenario, with checkpoints and a learning curve.
    ///
    /// Examples:
    ///   ntnsim train scenarios/train_small.ron --episodes 200 --select-every 5 --out runs/maddpg
    ///   ntnsim train scenarios/train_small.ron --episodes 400 --resume runs/maddpg/final \
    ///     --out runs/maddpg
    ///   ntnsim run scenarios/train_small.ron --policy runs/maddpg/policy
    ///
    ///   ntnsim train scenarios/paper_full.ron --episodes 24 --select-every 2 --out runs/full
    ///
    /// A scenario's `learn: (guide: Some((...)))` trains from a demonstrator, greedy or the
    /// resource optimiser (a learned reordering of its priorities, a residual correction of
    /// its actions, or TD3+BC cloning; see docs/learning.md). scenarios/paper_full.ron trains
    /// the full-action learners over the optimiser (docs/full-action.md).
    #[command(verbatim_doc_comment)]
    Train(train::TrainArgs),
    /// Train one learned index over every `train: true` regime of a suite.
    ///
    /// The index is a small network that ranks every decision of the shared plan, trained by
    /// evolution strategies and selected on each regime's validation seeds against its best
    /// classical scheduler.
    ///
    /// Examples:
    ///   ntnsim train-generalist suites/regimes.ron --out runs/generalist
    ///   ntnsim train-generalist suites/regimes.ron --out runs/generalist --resume --generations 800
    ///   ntnsim suite suites/regimes.ron --policy runs/generalist
    #[command(verbatim_doc_comment)]
    TrainGeneralist(train_generalist::TrainGeneralistArgs),
    /// Keep only the actors of a checkpoint: a policy to run or ship, about a sixth of the size.
    ///
    /// Example: ntnsim export runs/maddpg/checkpoints/episode-00040 --out policies/maddpg
    #[command(verbatim_doc_comment)]
    Export(export::ExportArgs),
    /// Draw the learning curves of training folders on one chart, with the baselines' levels.
    ///
    /// The paper's reward figure.
    ///
    /// Example: ntnsim curves results/maddpg results/vfrl --out results/learning_curves
    #[command(verbatim_doc_comment)]
    Curves(curves::CurvesArgs),
    /// Redraw the plots of a result folder (a run's or a sweep's).
    ///
    /// Example: ntnsim plot results/paper
    #[command(verbatim_doc_comment)]
    Plot(plot::PlotArgs),
    /// Measure speed (events, rates, slots per second).
    #[command(subcommand)]
    #[command(verbatim_doc_comment)]
    Bench(bench::BenchCommand),
}

impl Command {
    /// Runs the command.
    pub(crate) fn execute(self, quiet: bool) -> Result<(), Failure> {
        match self {
            Command::Run(a) => run::execute(a, quiet),
            Command::Sweep(a) => sweep::execute(a, quiet),
            Command::Merge(a) => merge::execute(a, quiet),
            Command::Check(a) => check::execute(a),
            Command::Bound(a) => bound::execute(a),
            Command::Channel(a) => channel::execute(a, quiet),
            Command::Compare(a) => compare::execute(a, quiet),
            Command::Suite(a) => suite::execute(a, quiet),
            Command::TrainGeneralist(a) => train_generalist::execute(a, quiet),
            Command::Reproduce(a) => reproduce::execute(a, quiet),
            Command::Train(a) => train::execute(a, quiet),
            Command::Export(a) => export::execute(a, quiet),
            Command::Curves(a) => curves::execute(a, quiet),
            Command::Plot(a) => plot::execute(a, quiet),
            Command::Bench(b) => bench::execute(b),
        }
    }
}

/// The flags of every command that reads a scenario.
#[derive(Args, Debug)]
pub(crate) struct ScenarioArgs {
    /// The scenario file (RON).
    pub(crate) scenario: PathBuf,
    /// Override any field: --set world.users.count=20 (JSON values; bare words are strings).
    #[arg(long = "set", value_name = "PATH=VALUE")]
    pub(crate) sets: Vec<String>,
    /// Override the master seed.
    #[arg(long)]
    pub(crate) seed: Option<u64>,
    /// Refuse a world whose estimated memory exceeds this many MiB (default: this machine's).
    #[arg(long, value_name = "MIB", value_parser = clap::value_parser!(u64).range(1..))]
    pub(crate) max_memory: Option<u64>,
}

impl ScenarioArgs {
    /// Loads, overrides and validates the scenario.
    pub(crate) fn load(&self) -> Result<Scenario, Failure> {
        let limit = self
            .max_memory
            .map_or_else(ntnsim_experiment::memory::limit_bytes, |mib| {
                u128::from(mib) << 20
            });
        ntnsim_experiment::scenario::resolve(&self.scenario, &self.sets, self.seed, limit)
            .map_err(blamed)
    }
}

/// `--policy`'s parser: the registry's.
pub(crate) fn parse_policy(argument: &str) -> Result<PolicySpec, String> {
    PolicySpec::parse(argument).map_err(|e| e.to_string())
}

/// `--policy`'s help: every built-in, from the registry.
pub(crate) fn policy_help() -> String {
    format!(
        "Override the policy: {}; full_power+NAME (Baseline 1 over any policy), or a checkpoint folder",
        ntnsim_agents::Registry::STANDARD.help()
    )
}

/// A run's default result folder: `results/<scenario name>`.
pub(crate) fn default_out(s: &Scenario) -> PathBuf {
    Path::new("results").join(&s.name)
}

/// An error and whose it is (exit code 2 for bad input, 1 for a failure).
pub(crate) struct Failure {
    pub(crate) error: anyhow::Error,
    pub(crate) bad_input: bool,
}

/// Any library error: its [`Blame`] says the exit code.
pub(crate) fn blamed<E: Blame + std::error::Error + Send + Sync + 'static>(e: E) -> Failure {
    Failure {
        bad_input: e.is_bad_input(),
        error: e.into(),
    }
}

/// An argument the library does not check, refused by the command itself.
pub(crate) fn bad(message: String) -> Failure {
    Failure {
        error: anyhow::anyhow!(message),
        bad_input: true,
    }
}

/// A failure of the command line's own (printing).
pub(crate) fn failed(e: impl Into<anyhow::Error>) -> Failure {
    Failure {
        error: e.into(),
        bad_input: false,
    }
}

/// Prints `text` unless `--quiet`.
pub(crate) fn say(quiet: bool, text: String) {
    if !quiet {
        print!("{text}");
    }
}

/// Prints a report as one line of JSON.
pub(crate) fn print_json(value: &impl serde::Serialize) -> Result<(), Failure> {
    let line = serde_json::to_string(value).map_err(failed)?;
    println!("{line}");
    Ok(())
}
