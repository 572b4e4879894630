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
    /// The uplink NOMA rate computation (SIC, intra- and inter-cell interference), all users
    /// scheduled up to the caps (2 subchannels per user, 4 users per subchannel).
    ///
    /// Example: ntnsim bench noma --users 1000 --uavs 8 --subchannels 32 --json
    Noma(NomaArgs),
    /// Environment slots per second on the paper scenario at a given size, policy included.
    ///
    /// Example: ntnsim bench slots --users 1000 --uavs 8 --subchannels 32 --policy greedy --json
    Slots(SlotsArgs),
}

#[derive(Args, Debug)]
struct SlotsArgs {
    /// Ground users.
    #[arg(long, default_value_t = 40)]
    users: usize,
    /// UAV base stations.
    #[arg(long, default_value_t = 2)]
    uavs: usize,
    /// Subchannels per UAV.
    #[arg(long, default_value_t = 8)]
    subchannels: usize,
    /// greedy, random or full_power.
    #[arg(long, default_value = "greedy")]
    policy: String,
    /// Event timing instead of the paper's slotted one.
    #[arg(long)]
    event: bool,
    /// Slots per timed run.
    #[arg(long, default_value_t = 20_000)]
    slots: u64,
    /// Timed runs; the median is reported.
    #[arg(long, default_value_t = 3)]
    runs: usize,
    /// Print one JSON object instead of text.
    #[arg(long)]
    json: bool,
}

#[derive(Args, Debug)]
struct NomaArgs {
    /// Ground users.
    #[arg(long, default_value_t = 40)]
    users: usize,
    /// UAV base stations.
    #[arg(long, default_value_t = 2)]
    uavs: usize,
    /// Subchannels per UAV.
    #[arg(long, default_value_t = 8)]
    subchannels: usize,
    /// Solver calls per timed run.
    #[arg(long, default_value_t = 200_000)]
    calls: u64,
    /// Timed runs; the median is reported.
    #[arg(long, default_value_t = 5)]
    runs: usize,
    /// Print one JSON object instead of text.
    #[arg(long)]
    json: bool,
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
                print_json(&report)?;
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
        Command::Bench(BenchCommand::Slots(a)) => bench_slots(a),
        Command::Bench(BenchCommand::Noma(a)) => {
            use ntnsim::bench::noma::{NomaBenchError, run};
            let report =
                run(a.users, a.uavs, a.subchannels, a.calls, a.runs).map_err(|e| match e {
                    NomaBenchError::Argument(_) => Failure::BadInput(e.into()),
                    other => Failure::Failed(other.into()),
                })?;
            if a.json {
                print_json(&report)?;
            } else {
                println!(
                    "noma: {} users, {} UAVs, {} subchannels, {} links: median {:.0} ns/call, {:.0} calls/s ({} CPUs, {})",
                    report.users,
                    report.uavs,
                    report.subchannels,
                    report.links,
                    report.ns_per_call,
                    report.calls_per_sec,
                    report.machine.cpus,
                    report.machine.arch,
                );
            }
            Ok(())
        }
    }
}

fn bench_slots(a: SlotsArgs) -> Result<(), Failure> {
    use ntnsim::bench::slots::{SlotsBenchError, run};
    use ntnsim::models::world::Timing;
    let timing = if a.event {
        Timing::Event
    } else {
        Timing::Slotted
    };
    let report = run(
        a.users,
        a.uavs,
        a.subchannels,
        &a.policy,
        timing,
        a.slots,
        a.runs,
    )
    .map_err(|e| match e {
        SlotsBenchError::Argument(_) => Failure::BadInput(e.into()),
        SlotsBenchError::Env(ntnsim::models::world::EnvError::Config(_)) => {
            Failure::BadInput(e.into())
        }
        other => Failure::Failed(other.into()),
    })?;
    if a.json {
        return print_json(&report);
    }
    println!(
        "slots: {} users, {} UAVs, {} subchannels, {} policy, {} timing: median {:.0} slots/s ({} CPUs, {})",
        report.users,
        report.uavs,
        report.subchannels,
        report.policy,
        report.timing,
        report.slots_per_sec,
        report.machine.cpus,
        report.machine.arch,
    );
    Ok(())
}

fn print_json(value: &impl serde::Serialize) -> Result<(), Failure> {
    let line = serde_json::to_string(value).map_err(|e| Failure::Failed(e.into()))?;
    println!("{line}");
    Ok(())
}
