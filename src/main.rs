//! The `ntnsim` command line.

use std::process::ExitCode;

// candle's autograd and optimiser allocate many small tensors per step; mimalloc roughly
// halves a training step against the system allocator (measured: see `ntnsim bench train`).
#[global_allocator]
static GLOBAL: mimalloc::MiMalloc = mimalloc::MiMalloc;

use std::path::{Path, PathBuf};
use std::time::Instant;

use clap::{Args, Parser, Subcommand};
use ntnsim::scenario::{PolicySpec, Scenario, ScenarioError};

/// Deterministic discrete-event simulator of hierarchical NOMA non-terrestrial networks.
///
/// Exit codes: 0 success, 2 bad input (scenario, arguments, an existing result folder),
/// 1 failure.
#[derive(Parser, Debug)]
#[command(name = "ntnsim", version, about, long_about = None)]
struct Cli {
    /// Print nothing but errors.
    #[arg(long, short, global = true)]
    quiet: bool,
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Run one scenario and write its result folder.
    ///
    /// Examples:
    ///   ntnsim run scenarios/paper.ron
    ///   ntnsim run scenarios/paper.ron --seed 7 --set world.uavs.count=3 --out results/three
    Run(RunArgs),
    /// Run a scenario's sweep (its axes × replications) in parallel, resumably.
    ///
    /// Examples:
    ///   ntnsim sweep scenarios/fig_hap_cpu.ron --threads 2
    ///   ntnsim sweep scenarios/fig_hap_cpu.ron --shard 0/4 --out shards/0   (one of 4 machines)
    Sweep(SweepArgs),
    /// Join shard folders of one sweep into one folder.
    ///
    /// Example: ntnsim merge shards/0 shards/1 shards/2 shards/3 --out results/fig_hap_cpu
    Merge(MergeArgs),
    /// Validate a scenario and print it with every default filled in.
    ///
    /// Example: ntnsim check scenarios/paper.ron --set world.timing=Event
    Check(CheckArgs),
    /// Train MADDPG or P2P-VFRL on a scenario, with checkpoints and a learning curve.
    ///
    /// Examples:
    ///   ntnsim train scenarios/train_small.ron --algo maddpg --episodes 200 --select-every 5 --out runs/maddpg
    ///   ntnsim train scenarios/train_small.ron --episodes 400 --out runs/maddpg --resume runs/maddpg/final
    ///   ntnsim run scenarios/train_small.ron --policy runs/maddpg/policy
    ///
    /// A scenario's `learn: (guide: Some((...)))` trains from the greedy baseline's
    /// demonstrations (a learned reordering of greedy's CPU queues, a residual correction of
    /// greedy's actions, or TD3+BC cloning; see README).
    Train(TrainArgs),
    /// Keep only the actors of a checkpoint: a policy to run or ship, about a sixth of the size.
    ///
    /// Example: ntnsim export runs/maddpg/checkpoints/episode-00040 --out policies/maddpg
    Export(ExportArgs),
    /// Draw the learning curves of training folders on one chart, with the baselines' levels
    /// (the paper's reward figure).
    ///
    /// Example: ntnsim curves results/maddpg results/vfrl --out results/learning_curves
    Curves(CurvesArgs),
    /// Redraw the plots of a result folder (a run's or a sweep's).
    ///
    /// Example: ntnsim plot results/paper
    Plot(PlotArgs),
    /// Measure speed (events, rates, slots per second).
    #[command(subcommand)]
    Bench(BenchCommand),
}

#[derive(Args, Debug)]
struct ScenarioArgs {
    /// The scenario file (RON).
    scenario: PathBuf,
    /// Override any field: --set world.users.count=20 (JSON values; bare words are strings).
    #[arg(long = "set", value_name = "PATH=VALUE")]
    sets: Vec<String>,
    /// Override the master seed.
    #[arg(long)]
    seed: Option<u64>,
}

#[derive(Args, Debug)]
struct RunArgs {
    #[command(flatten)]
    scenario: ScenarioArgs,
    /// The result folder (default: results/<scenario name>).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Replace an existing result folder.
    #[arg(long)]
    force: bool,
    /// Override the policy: greedy, random, full_power, or a checkpoint folder.
    #[arg(long)]
    policy: Option<String>,
}

#[derive(Args, Debug)]
struct SweepArgs {
    #[command(flatten)]
    scenario: ScenarioArgs,
    /// The sweep folder (default: results/<scenario name>); an unfinished one is resumed.
    #[arg(long)]
    out: Option<PathBuf>,
    /// Worker threads (default: every core). Results do not depend on it.
    #[arg(long)]
    threads: Option<usize>,
    /// Run only shard i of n (runs whose index is i mod n), e.g. 0/4.
    #[arg(long)]
    shard: Option<String>,
    /// Replace a folder that holds another sweep.
    #[arg(long)]
    force: bool,
}

#[derive(Args, Debug)]
struct MergeArgs {
    /// The shard folders.
    #[arg(required = true)]
    shards: Vec<PathBuf>,
    /// The merged folder.
    #[arg(long)]
    out: PathBuf,
    /// Replace an existing folder.
    #[arg(long)]
    force: bool,
}

#[derive(Args, Debug)]
struct TrainArgs {
    #[command(flatten)]
    scenario: ScenarioArgs,
    /// maddpg or vfrl (P2P-VFRL).
    #[arg(long, default_value = "maddpg")]
    algo: String,
    /// Episodes to train in all (a resumed run continues up to this number).
    #[arg(long, default_value_t = 100)]
    episodes: u64,
    /// The output folder (default: results/<scenario name>-<algo>).
    #[arg(long)]
    out: Option<PathBuf>,
    /// A checkpoint every this many episodes (0: only the final one).
    #[arg(long, default_value_t = 10)]
    checkpoint_every: u64,
    /// Continue from a checkpoint folder.
    #[arg(long)]
    resume: Option<PathBuf>,
    /// Episodes for the final evaluation against the baselines.
    #[arg(long, default_value_t = 3)]
    eval_episodes: u64,
    /// Score the actors on validation seeds every this many episodes and keep the best in
    /// OUT/best, which then is the evaluated policy (0: never; the last actors are).
    #[arg(long, default_value_t = 0)]
    select_every: u64,
    /// Validation episodes per score.
    #[arg(long, default_value_t = 3)]
    select_episodes: u64,
    /// Train into an existing folder.
    #[arg(long)]
    force: bool,
}

#[derive(Args, Debug)]
struct CurvesArgs {
    /// Folders written by `ntnsim train`.
    #[arg(required = true)]
    folders: Vec<PathBuf>,
    /// The chart's path without extension (.png and .svg are written).
    #[arg(long)]
    out: PathBuf,
}

#[derive(Args, Debug)]
struct ExportArgs {
    /// A full checkpoint folder (final/, best/ or checkpoints/episode-N/).
    checkpoint: PathBuf,
    /// The policy folder to write.
    #[arg(long)]
    out: PathBuf,
    /// Replace an existing folder.
    #[arg(long)]
    force: bool,
}

#[derive(Args, Debug)]
struct CheckArgs {
    #[command(flatten)]
    scenario: ScenarioArgs,
}

#[derive(Args, Debug)]
struct PlotArgs {
    /// A result folder.
    results: PathBuf,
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
    /// Milliseconds per full MADDPG update (every agent's critic and actor, soft updates).
    ///
    /// Example: ntnsim bench train --batch 8 --json   (the paper scenario's shapes)
    ///          ntnsim bench train --batch 256 --obs 64 --act 16 --agents 1
    Train(TrainBenchArgs),
    /// Environment slots per second on the paper scenario at a given size, policy included.
    ///
    /// Example: ntnsim bench slots --users 1000 --uavs 8 --subchannels 32 --policy greedy --json
    Slots(SlotsArgs),
}

#[derive(Args, Debug)]
struct TrainBenchArgs {
    /// Mini-batch size.
    #[arg(long, default_value_t = 8)]
    batch: usize,
    /// Observation size of every agent (with --act and --agents; default: the paper's agents).
    #[arg(long, requires_all = ["act", "agents"])]
    obs: Option<usize>,
    /// Action size of every agent.
    #[arg(long, requires_all = ["obs", "agents"])]
    act: Option<usize>,
    /// Number of agents.
    #[arg(long, requires_all = ["obs", "act"])]
    agents: Option<usize>,
    /// Updates per timed run.
    #[arg(long, default_value_t = 20)]
    updates: u64,
    /// Timed runs; the median is reported.
    #[arg(long, default_value_t = 3)]
    runs: usize,
    /// Print one JSON object instead of text.
    #[arg(long)]
    json: bool,
}

/// A world's size for the benchmarks (the paper scenario otherwise).
#[derive(Args, Debug)]
struct SizeArgs {
    /// Ground users.
    #[arg(long, default_value_t = 40)]
    users: usize,
    /// UAV base stations.
    #[arg(long, default_value_t = 2)]
    uavs: usize,
    /// Subchannels per UAV.
    #[arg(long, default_value_t = 8)]
    subchannels: usize,
}

#[derive(Args, Debug)]
struct SlotsArgs {
    #[command(flatten)]
    size: SizeArgs,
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
    #[command(flatten)]
    size: SizeArgs,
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
    let quiet = cli.quiet;
    match cli.command {
        Command::Run(a) => run_scenario(a, quiet),
        Command::Sweep(a) => sweep(a, quiet),
        Command::Merge(a) => merge(a, quiet),
        Command::Check(a) => check(a),
        Command::Plot(a) => plot(a, quiet),
        Command::Train(a) => train(a, quiet),
        Command::Export(a) => export(a, quiet),
        Command::Curves(a) => curves(a, quiet),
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
        Command::Bench(BenchCommand::Train(a)) => {
            let shapes = a.obs.zip(a.act).zip(a.agents).map(|((o, x), k)| (o, x, k));
            let report = ntnsim::bench::train::run(a.batch, shapes, a.updates, a.runs)
                .map_err(|e| bad(anyhow::anyhow!(e)))?;
            if a.json {
                return print_json(&report);
            }
            println!(
                "train: batch {}, agents (obs, act) {:?}: median {:.2} ms per MADDPG update, weights {} ({} CPUs)",
                report.batch,
                report
                    .obs_sizes
                    .iter()
                    .zip(&report.act_sizes)
                    .collect::<Vec<_>>(),
                report.ms_per_update,
                report.weights_digest,
                report.machine.cpus
            );
            Ok(())
        }
        Command::Bench(BenchCommand::Noma(a)) => {
            use ntnsim::bench::noma::{NomaBenchError, run};
            let report = run(
                a.size.users,
                a.size.uavs,
                a.size.subchannels,
                a.calls,
                a.runs,
            )
            .map_err(|e| match e {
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
        a.size.users,
        a.size.uavs,
        a.size.subchannels,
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

fn bad(e: impl Into<anyhow::Error>) -> Failure {
    Failure::BadInput(e.into())
}

fn failed(e: impl Into<anyhow::Error>) -> Failure {
    Failure::Failed(e.into())
}

fn output_failure(e: ntnsim::output::OutputError) -> Failure {
    match e {
        ntnsim::output::OutputError::Exists(_) => bad(e),
        other => failed(other),
    }
}

/// Loads, overrides and validates a scenario.
fn load(a: &ScenarioArgs) -> Result<Scenario, Failure> {
    let file = a.scenario.display().to_string();
    let mut s = Scenario::load(&a.scenario).map_err(bad)?;
    s = s.apply_sets(&a.sets).map_err(|e| match e {
        ScenarioError::Override(m) => bad(anyhow::anyhow!("{file}: --set {m}")),
        other => bad(other),
    })?;
    if let Some(seed) = a.seed {
        s.seed = seed;
    }
    s.validate(&file).map_err(bad)?;
    Ok(s)
}

fn default_out(s: &Scenario) -> PathBuf {
    Path::new("results").join(&s.name)
}

fn run_scenario(a: RunArgs, quiet: bool) -> Result<(), Failure> {
    let mut s = load(&a.scenario)?;
    if let Some(p) = &a.policy {
        s.policy = PolicySpec::from_arg(p);
    }
    let out = a.out.clone().unwrap_or_else(|| default_out(&s));
    if out.exists() && !a.force {
        return Err(output_failure(ntnsim::output::OutputError::Exists(out)));
    }
    let start = Instant::now();
    let result = ntnsim::run::run(
        &s,
        s.seed,
        s.record.per_slot || s.record.plots || s.record.trace,
    )
    .map_err(run_failure)?;
    let folder = ntnsim::report::write_run(&out, a.force, &s, &result).map_err(output_failure)?;
    if !quiet {
        let m = &result.summary;
        println!(
            "{}: {} slots with the {} policy, seed {}",
            s.name, m.slots, m.policy, m.seed
        );
        println!("  mean slot AoI        {:.3} slots", m.mean_slot_aoi);
        println!("  mean continuous AoI  {:.3} s", m.mean_continuous_aoi_s);
        println!(
            "  tasks completed      {} of {}",
            m.tasks_completed, m.tasks_generated
        );
        println!("  fingerprint          {}", m.fingerprint);
        println!(
            "  wall time            {:.2} s",
            start.elapsed().as_secs_f64()
        );
        println!(
            "results in {}/ (summary.json, slots.csv, scenario.ron)",
            folder.display()
        );
        if s.record.plots {
            println!(
                "plots in {0}/aoi.png and {0}/trajectories.png (and .svg)",
                folder.display()
            );
        }
    }
    Ok(())
}

fn sweep_failure(e: ntnsim::sweep::SweepError) -> Failure {
    use ntnsim::sweep::SweepError;
    match e {
        SweepError::Scenario(_) | SweepError::Mismatch(_) => bad(e),
        SweepError::Output(o) => output_failure(o),
        other => failed(other),
    }
}

fn sweep(a: SweepArgs, quiet: bool) -> Result<(), Failure> {
    let s = load(&a.scenario)?;
    if s.sweep.is_none() {
        return Err(bad(anyhow::anyhow!(
            "{}: has no sweep section; use `ntnsim run`",
            a.scenario.scenario.display()
        )));
    }
    let shard = a
        .shard
        .as_deref()
        .map(str::parse)
        .transpose()
        .map_err(|e: String| bad(anyhow::anyhow!(e)))?;
    if a.threads == Some(0) {
        return Err(bad(anyhow::anyhow!("--threads must be at least 1")));
    }
    let out = a.out.clone().unwrap_or_else(|| default_out(&s));
    let start = Instant::now();
    let (done, found) = ntnsim::sweep::run_sweep(&s, &out, shard, a.threads, quiet, a.force)
        .map_err(sweep_failure)?;
    if !quiet {
        if found > 0 {
            println!("resumed: {found} runs were already done");
        }
        println!(
            "{}: {done} runs in {:.1} s",
            s.name,
            start.elapsed().as_secs_f64()
        );
        println!(
            "results in {}/sweep.csv (one row per run), plot in {}/sweep.png",
            out.display(),
            out.display()
        );
    }
    Ok(())
}

fn merge(a: MergeArgs, quiet: bool) -> Result<(), Failure> {
    let total = ntnsim::sweep::merge(&a.shards, &a.out, a.force).map_err(sweep_failure)?;
    if !quiet {
        println!(
            "merged {total} runs from {} shards into {}/",
            a.shards.len(),
            a.out.display()
        );
    }
    Ok(())
}

fn check(a: CheckArgs) -> Result<(), Failure> {
    let s = load(&a.scenario)?;
    print!("{}", s.to_ron());
    Ok(())
}

fn plot(a: PlotArgs, quiet: bool) -> Result<(), Failure> {
    let files = if a.results.join("sweep.ron").exists() {
        ntnsim::sweep::refresh(&a.results).map_err(sweep_failure)?
    } else {
        ntnsim::report::replot(&a.results).map_err(output_failure)?
    };
    if !quiet {
        for f in files {
            println!("{}", f.display());
        }
    }
    Ok(())
}

fn run_failure(e: ntnsim::run::RunError) -> Failure {
    use ntnsim::run::RunError;
    match e {
        RunError::Env(ntnsim::models::world::EnvError::Config(_)) | RunError::Checkpoint(_) => {
            bad(e)
        }
        other => failed(other),
    }
}

fn curves(a: CurvesArgs, quiet: bool) -> Result<(), Failure> {
    let curves = a
        .folders
        .iter()
        .map(|f| ntnsim::curves::read_curve(f))
        .collect::<Result<Vec<_>, _>>()
        .map_err(bad)?;
    ntnsim::curves::plot_curves(&curves, &a.out).map_err(output_failure)?;
    if !quiet {
        println!("{0}.png, {0}.svg", a.out.display());
    }
    Ok(())
}

fn export(a: ExportArgs, quiet: bool) -> Result<(), Failure> {
    use ntnsim::agents::learned::checkpoint;
    if a.out.exists() && !a.force {
        return Err(output_failure(ntnsim::output::OutputError::Exists(a.out)));
    }
    let loaded = checkpoint::load(&a.checkpoint).map_err(bad)?;
    let m = loaded.trainer().map_err(bad)?;
    let meta = &loaded.meta;
    checkpoint::save_contents(
        &a.out,
        &m,
        &meta.scenario_digest,
        meta.episode,
        meta.seed,
        checkpoint::Contents::Actors,
    )
    .map_err(failed)?;
    if !quiet {
        println!(
            "policy of {} (episode {}) in {}",
            a.checkpoint.display(),
            meta.episode,
            a.out.display()
        );
    }
    Ok(())
}

fn train(a: TrainArgs, quiet: bool) -> Result<(), Failure> {
    use ntnsim::agents::learned::config::Algorithm;
    use ntnsim::train::{TrainError, TrainOptions};
    let s = load(&a.scenario)?;
    let algorithm = match a.algo.as_str() {
        "maddpg" => Algorithm::Maddpg,
        "vfrl" => Algorithm::Vfrl,
        other => {
            return Err(bad(anyhow::anyhow!(
                "--algo must be maddpg or vfrl, got {other:?}"
            )));
        }
    };
    let out = a
        .out
        .clone()
        .unwrap_or_else(|| Path::new("results").join(format!("{}-{}", s.name, a.algo)));
    if out.exists() && !a.force && a.resume.is_none() {
        return Err(output_failure(ntnsim::output::OutputError::Exists(out)));
    }
    let opts = TrainOptions {
        algorithm,
        episodes: a.episodes,
        out: out.clone(),
        checkpoint_every: a.checkpoint_every,
        resume: a.resume.clone(),
        eval_episodes: a.eval_episodes,
        select_every: a.select_every,
        select_episodes: a.select_episodes,
        quiet,
    };
    let start = Instant::now();
    let report = ntnsim::train::train(&s, &opts).map_err(|e| match e {
        TrainError::Input(_) | TrainError::Checkpoint(_) => bad(e),
        TrainError::Env(ntnsim::models::world::EnvError::Config(_)) => bad(e),
        TrainError::Output(o) => output_failure(o),
        other => failed(other),
    })?;
    if !quiet {
        println!(
            "{:?}: {} episodes in {:.1} s ({:.0} steps/s)",
            report.algorithm,
            report.episodes,
            start.elapsed().as_secs_f64(),
            report.steps_per_sec
        );
        println!(
            "  mean slot AoI, trained policy  {:.3}  ({}/, episode {})",
            report.learned_mean_slot_aoi, report.policy, report.policy_episode
        );
        println!(
            "  last actors                    {:.3}",
            report.last_mean_slot_aoi
        );
        println!(
            "  greedy                         {:.3}",
            report.greedy_mean_slot_aoi
        );
        println!(
            "  random                         {:.3}",
            report.random_mean_slot_aoi
        );
        println!(
            "results in {0}/ (episodes.csv, learning_curve.png, evaluation.json); policy in {0}/{1}",
            out.display(),
            report.policy
        );
    }
    Ok(())
}
