//! The `ntnsim` command line: the flags ([`args`]) and their dispatch to the library; what
//! each command prints is `ntnsim::render`'s, whose error is the user's is `ntnsim::exit`'s.

mod args;

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use clap::Parser;
use ntnsim::exit::Blame;
use ntnsim::scenario::Scenario;

use ntnsim::models::bound::{BoundInputs, lower_bound};

use args::{
    BenchCommand, Cli, Command, CompareArgs, CurvesArgs, ExportArgs, PlotArgs, ReproduceArgs,
    RunArgs, ScenarioArgs, SweepArgs, TrainArgs,
};

// candle's autograd and optimiser allocate many small tensors per step; mimalloc roughly
// halves a training step against the system allocator (measured: see `ntnsim bench train`).
#[global_allocator]
static GLOBAL: mimalloc::MiMalloc = mimalloc::MiMalloc;

/// Exit codes: 0 success, 1 failure, 2 bad input.
fn main() -> ExitCode {
    // SAFETY: the first statement of `main`, before any thread is spawned.
    unsafe { ntnsim::threads::settle_thread_count() };
    let cli = Cli::parse();
    match run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(Failure { error, bad_input }) => {
            eprintln!("error: {}", message(&error));
            ExitCode::from(if bad_input { 2 } else { 1 })
        }
    }
}

/// The error and its causes on one line, each cause once: a cause whose text the message
/// already holds (an I/O error its path's message quotes) is not repeated.
fn message(error: &anyhow::Error) -> String {
    let mut text = error.to_string();
    for cause in error.chain().skip(1) {
        let cause = cause.to_string();
        if !text.contains(&cause) {
            text = format!("{text}: {cause}");
        }
    }
    text
}

/// An error and whose it is (exit code 2 for bad input, 1 for a failure).
struct Failure {
    error: anyhow::Error,
    bad_input: bool,
}

/// Any library error: its [`Blame`] says the exit code.
fn blamed<E: Blame + std::error::Error + Send + Sync + 'static>(e: E) -> Failure {
    Failure {
        bad_input: e.is_bad_input(),
        error: e.into(),
    }
}

fn bad(e: impl Into<anyhow::Error>) -> Failure {
    Failure {
        error: e.into(),
        bad_input: true,
    }
}

fn failed(e: impl Into<anyhow::Error>) -> Failure {
    Failure {
        error: e.into(),
        bad_input: false,
    }
}

fn say(quiet: bool, text: String) {
    if !quiet {
        print!("{text}");
    }
}

fn print_json(value: &impl serde::Serialize) -> Result<(), Failure> {
    let line = serde_json::to_string(value).map_err(failed)?;
    println!("{line}");
    Ok(())
}

fn run(cli: Cli) -> Result<(), Failure> {
    let quiet = cli.quiet;
    match cli.command {
        Command::Run(a) => run_scenario(a, quiet),
        Command::Sweep(a) => sweep(a, quiet),
        Command::Merge(a) => {
            let total = ntnsim::sweep::merge(&a.shards, &a.out, a.force).map_err(blamed)?;
            let (n, out) = (a.shards.len(), a.out.display());
            say(
                quiet,
                format!("merged {total} runs from {n} shards into {out}/\n"),
            );
            Ok(())
        }
        Command::Check(a) => {
            print!("{}", load(&a.scenario)?.to_ron());
            Ok(())
        }
        Command::Bound(a) => {
            let scenario = load(&a.scenario)?;
            let b = lower_bound(&BoundInputs::of(&scenario.world));
            if a.json {
                return print_json(&b);
            }
            print!("{}", ntnsim::render::bound(&scenario.name, &b));
            Ok(())
        }
        Command::Compare(a) => compare(a, quiet),
        Command::Reproduce(a) => reproduce(a, quiet),
        Command::Plot(a) => plot(a, quiet),
        Command::Train(a) => train(a, quiet),
        Command::Export(a) => export(a, quiet),
        Command::Curves(a) => curves(a, quiet),
        Command::Bench(b) => bench(b),
    }
}

/// The commit of the working folder's repository (`git`), with a mark if its tracked files
/// changed since; "unknown" outside one.
fn commit() -> String {
    let git = |args: &[&str]| {
        std::process::Command::new("git")
            .args(args)
            .output()
            .ok()
            .filter(|o| o.status.success())
            .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_owned())
    };
    match git(&["rev-parse", "--short=12", "HEAD"]) {
        Some(head) => match git(&["status", "--porcelain", "--untracked-files=no"]) {
            Some(changes) if !changes.is_empty() => format!("{head} (with uncommitted changes)"),
            _ => head,
        },
        None => "unknown".to_owned(),
    }
}

fn reproduce(a: ReproduceArgs, quiet: bool) -> Result<(), Failure> {
    let opts = ntnsim::reproduce::Options {
        out: a.out,
        report: a.report,
        quick: a.quick,
        threads: a.threads.map(|n| n as usize),
        learned: a.learned,
        trainings: a.trainings,
        replications: a.replications,
        force: a.force,
        quiet,
        provenance: ntnsim::reproduce::Provenance {
            command: std::env::args().collect::<Vec<_>>().join(" "),
            commit: commit(),
        },
    };
    let outcome = ntnsim::reproduce::reproduce(&opts).map_err(blamed)?;
    say(
        quiet,
        format!(
            "{} runs done now, {} found done\nreport: {}",
            outcome.runs.0,
            outcome.runs.1,
            outcome.report.join("REPORT.md").display()
        ),
    );
    Ok(())
}

fn compare(a: CompareArgs, quiet: bool) -> Result<(), Failure> {
    let scenario = load(&a.scenario)?;
    let policies = if a.policies.is_empty() {
        ntnsim::compare::default_policies()
    } else {
        a.policies
    };
    let work = || ntnsim::compare::compare(&scenario, &policies, a.first_seed, a.seeds);
    let jobs = policies.len() * a.seeds as usize;
    let threads = a.threads.map(|n| (n as usize).min(jobs.max(1)));
    let c = ntnsim::threads::install(threads, work)
        .map_err(|e| bad(anyhow::anyhow!(e)))?
        .map_err(blamed)?;
    if a.json {
        return print_json(&c);
    }
    say(quiet, ntnsim::render::comparison(&c));
    Ok(())
}

fn bench(command: BenchCommand) -> Result<(), Failure> {
    use ntnsim::bench;
    use ntnsim::render;
    match command {
        BenchCommand::Hold(a) => {
            let r = bench::hold::run(a.pending, a.events, a.runs, a.seed).map_err(blamed)?;
            report(a.json, &r, render::hold)
        }
        BenchCommand::Noma(a) => {
            let s = &a.size;
            let r = bench::noma::run(s.users, s.uavs, s.subchannels, a.calls, a.runs)
                .map_err(blamed)?;
            report(a.json, &r, render::noma)
        }
        BenchCommand::Slots(a) => {
            use ntnsim::models::world::Timing;
            let timing = if a.event {
                Timing::Event
            } else {
                Timing::Slotted
            };
            let s = &a.size;
            let setup = bench::slots::SlotsSetup {
                size: (s.users, s.uavs, s.subchannels),
                policy: a.policy.clone(),
                timing,
                dense: a.dense,
            };
            let r = bench::slots::run(&setup, a.slots, a.runs).map_err(blamed)?;
            report(a.json, &r, render::slots)
        }
        BenchCommand::Scale(a) => {
            let setup = bench::scale::ScaleSetup {
                users: a.users.clone(),
                uavs: a.uavs,
                subchannels: a.subchannels,
                policies: a.policies.clone(),
                pending: a.pending.clone(),
                hold_events: a.events,
                runs: a.runs,
                user_slots: a.user_slots,
                out: a.out.clone(),
                force: a.force,
            };
            let r = bench::scale::run(&setup).map_err(blamed)?;
            print!("{}", render::scale(&r, &a.out));
            Ok(())
        }
        BenchCommand::Train(a) => {
            let shapes = a.obs.zip(a.act).zip(a.agents).map(|((o, x), k)| (o, x, k));
            let r = bench::train::run(a.batch, shapes, a.updates, a.runs)
                .map_err(|e| bad(anyhow::anyhow!(e)))?;
            report(a.json, &r, render::train_bench)
        }
    }
}

/// A benchmark's report, as JSON or as text.
fn report<R: serde::Serialize>(json: bool, r: &R, text: fn(&R) -> String) -> Result<(), Failure> {
    if json {
        return print_json(r);
    }
    print!("{}", text(r));
    Ok(())
}

/// Loads, overrides and validates a scenario.
fn load(a: &ScenarioArgs) -> Result<Scenario, Failure> {
    let limit = a
        .max_memory
        .map_or_else(ntnsim::memory::limit_bytes, |mib| u128::from(mib) << 20);
    ntnsim::load::resolve(&a.scenario, &a.sets, a.seed, limit).map_err(bad)
}

fn default_out(s: &Scenario) -> PathBuf {
    Path::new("results").join(&s.name)
}

/// Refuses an existing folder unless forced and ntnsim's to replace.
fn refuse_existing(out: &Path, force: bool) -> Result<(), Failure> {
    ntnsim::output::refuse_existing(out, force).map_err(blamed)
}

fn run_scenario(a: RunArgs, quiet: bool) -> Result<(), Failure> {
    let mut s = load(&a.scenario)?;
    if let Some(p) = a.policy {
        s.policy = p;
    }
    let out = a.out.clone().unwrap_or_else(|| default_out(&s));
    refuse_existing(&out, a.force)?;
    let start = Instant::now();
    let mut writer = ntnsim::report::RunWriter::new(&out, a.force, &s).map_err(blamed)?;
    // A long run shows how far it is (the rows stream to disk; an interrupted run leaves no
    // result folder, and its staging folder is cleared by the next run to the same place).
    let bar = if quiet || s.world.horizon_slots < 10_000 {
        indicatif::ProgressBar::hidden()
    } else {
        indicatif::ProgressBar::new(s.world.horizon_slots)
    };
    let record = writer.wants_rows() || s.record.trace;
    let mut sink = |rows: &[ntnsim::run::SlotRow]| {
        bar.inc(1);
        writer.slot(rows)
    };
    let sink: Option<&mut ntnsim::run::RowSink<'_>> = if record { Some(&mut sink) } else { None };
    let result = ntnsim::run::run_streaming(&s, s.seed, sink).map_err(blamed)?;
    bar.finish_and_clear();
    let folder = writer.finish(&s, &result).map_err(blamed)?;
    if result.trace_dropped > 0 {
        eprintln!(
            "note: trace.jsonl holds the first {} events; {} more were not recorded (raise record.trace_limit)",
            result.trace.len(),
            result.trace_dropped
        );
    }
    let wall_s = start.elapsed().as_secs_f64();
    let text = ntnsim::render::run(&s.name, &result.summary, wall_s, &folder, s.record.plots);
    say(quiet, text);
    Ok(())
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
    let (done, found) =
        ntnsim::sweep::run_sweep(&s, &out, shard, a.threads, quiet, a.force).map_err(blamed)?;
    let wall_s = start.elapsed().as_secs_f64();
    say(
        quiet,
        ntnsim::render::sweep(&s.name, done, found, wall_s, &out),
    );
    Ok(())
}

fn plot(a: PlotArgs, quiet: bool) -> Result<(), Failure> {
    let files = if a.results.join("sweep.ron").exists() {
        ntnsim::sweep::refresh(&a.results).map_err(blamed)?
    } else {
        ntnsim::report::replot(&a.results).map_err(blamed)?
    };
    for f in files {
        say(quiet, format!("{}\n", f.display()));
    }
    Ok(())
}

fn curves(a: CurvesArgs, quiet: bool) -> Result<(), Failure> {
    let curves = a
        .folders
        .iter()
        .map(|f| ntnsim::curves::read_curve(f))
        .collect::<Result<Vec<_>, _>>()
        .map_err(bad)?;
    if let Some(parent) = a.out.parent().filter(|p| !p.as_os_str().is_empty())
        && !parent.is_dir()
    {
        return Err(bad(anyhow::anyhow!(
            "{}: no such folder for the chart (create it first)",
            parent.display()
        )));
    }
    for ext in ["png", "svg"] {
        let file = a.out.with_extension(ext);
        if file.exists() && !a.force {
            return Err(blamed(ntnsim::output::OutputError::Exists(file)));
        }
    }
    ntnsim::curves::plot_curves(&curves, &a.out).map_err(blamed)?;
    say(quiet, format!("{0}.png, {0}.svg\n", a.out.display()));
    Ok(())
}

fn export(a: ExportArgs, quiet: bool) -> Result<(), Failure> {
    use ntnsim::agents::learned::checkpoint;
    refuse_existing(&a.out, a.force)?;
    let loaded = checkpoint::load(&a.checkpoint).map_err(blamed)?;
    if loaded.meta.actors_only {
        return Err(bad(anyhow::anyhow!(
            "{}: is already a policy (its actors alone): nothing to export; copy the folder",
            a.checkpoint.display()
        )));
    }
    let m = loaded.trainer().map_err(blamed)?;
    let meta = &loaded.meta;
    let (digest, episode, seed) = (&meta.scenario_digest, meta.episode, meta.seed);
    let actors = checkpoint::Contents::Actors;
    checkpoint::save_contents(&a.out, &m, digest, episode, seed, actors).map_err(failed)?;
    ntnsim::output::mark(&a.out).map_err(blamed)?;
    let (from, to) = (a.checkpoint.display(), a.out.display());
    say(
        quiet,
        format!("policy of {from} (episode {episode}) in {to}\n"),
    );
    Ok(())
}

fn train(a: TrainArgs, quiet: bool) -> Result<(), Failure> {
    use ntnsim::train::TrainOptions;
    let s = load(&a.scenario)?;
    let out = a
        .out
        .clone()
        .unwrap_or_else(|| Path::new("results").join(format!("{}-{}", s.name, a.algo.name())));
    // Resuming writes on into the training's own folder; anything else is a new folder.
    if a.resume.is_none() || a.force {
        refuse_existing(&out, a.force)?;
    }
    let opts = TrainOptions {
        algorithm: a.algo.algorithm(),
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
    let report = ntnsim::train::train(&s, &opts).map_err(blamed)?;
    let wall_s = start.elapsed().as_secs_f64();
    say(quiet, ntnsim::render::train(&report, wall_s, &out));
    Ok(())
}
