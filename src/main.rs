//! The `ntnsim` command line.

use std::process::ExitCode;

use clap::{Args, Parser, Subcommand};

/// Deterministic discrete-event simulator of hierarchical NOMA non-terrestrial networks.
#[derive(Parser, Debug)]
#[command(name = "ntnsim", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Measure speed (events, rates, slots per second).
    #[command(subcommand)]
    Bench(BenchCommand),
}

#[derive(Subcommand, Debug)]
enum BenchCommand {
    /// The hold model (Jones 1986): pop the earliest of N pending events, push one Exp(1) later.
    ///
    /// Example: ntnsim bench hold --pending 100000 --events 20000000 --runs 5 --json
    Hold(HoldArgs),
}

#[derive(Args, Debug)]
struct HoldArgs {
    /// Events pending throughout.
    #[arg(long, default_value_t = 1000)]
    pending: u32,
    /// Events delivered per timed run.
    #[arg(long, default_value_t = 10_000_000)]
    events: u64,
    /// Timed runs; the median is reported.
    #[arg(long, default_value_t = 5)]
    runs: usize,
    /// Master seed of the delays.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Print one JSON object instead of text.
    #[arg(long)]
    json: bool,
}

/// Exit codes: 0 success, 1 failure, 2 bad input.
fn main() -> ExitCode {
    let cli = Cli::parse();
    match run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(Failure::BadInput(e)) => {
            eprintln!("error: {e:#}");
            ExitCode::from(2)
        }
        Err(Failure::Failed(e)) => {
            eprintln!("error: {e:#}");
            ExitCode::from(1)
        }
    }
}

enum Failure {
    BadInput(anyhow::Error),
    Failed(anyhow::Error),
}

fn run(cli: Cli) -> Result<(), Failure> {
    match cli.command {
        Command::Bench(BenchCommand::Hold(a)) => {
            let report = ntnsim::bench::hold::run(a.pending, a.events, a.runs, a.seed).map_err(
                |e| match e {
                    ntnsim::bench::hold::HoldError::Argument(_) => Failure::BadInput(e.into()),
                    other => Failure::Failed(other.into()),
                },
            )?;
            if a.json {
                let line = serde_json::to_string(&report).map_err(|e| Failure::Failed(e.into()))?;
                println!("{line}");
            } else {
                println!(
                    "hold: {} pending, {} events x {} runs: median {:.3} s, {:.2} M events/s ({} CPUs, {})",
                    report.pending,
                    report.events,
                    report.runs,
                    report.seconds,
                    report.events_per_sec / 1e6,
                    report.machine.cpus,
                    report.machine.arch,
                );
            }
            Ok(())
        }
    }
}
