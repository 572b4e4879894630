//! `ntnsim bench …`: the benchmarks of `ntnsim-bench`, their flags and their printed lines
//! (`--json`: the same report as one JSON object).

mod scale;

use clap::{Args, Subcommand};
use ntnsim_bench::hold::HoldReport;
use ntnsim_bench::noma::{NomaReport, NumpyJob, NumpyReference};
use ntnsim_bench::slots::{SlotsReport, SlotsSetup};
use ntnsim_bench::torch::{Reference, Script};
use ntnsim_bench::train::TrainBenchReport;
use ntnsim_models::world::Timing;

use super::{Failure, blamed, print_json};

#[derive(Subcommand, Debug)]
pub(crate) enum BenchCommand {
    /// The hold model (Jones 1986): pop the earliest of N pending events, push one Exp(1) later.
    ///
    /// Example: ntnsim bench hold --pending 100000 --events 20000000 --runs 5 --json
    #[command(verbatim_doc_comment)]
    Hold(HoldArgs),
    /// The uplink NOMA rate computation, all users scheduled up to the caps.
    ///
    /// SIC, intra- and inter-cell interference; 2 subchannels per user, 4 users per subchannel.
    ///
    /// Examples:
    ///   ntnsim bench noma --users 1000 --uavs 8 --subchannels 32 --json
    ///   ntnsim bench noma --users 40 --uavs 2 --subchannels 8 --reference numpy
    #[command(verbatim_doc_comment)]
    Noma(NomaArgs),
    /// Milliseconds per full MADDPG update (every agent's critic and actor, soft updates).
    ///
    /// Examples:
    ///   ntnsim bench train --batch 8 --json   (the paper scenario's shapes)
    ///   ntnsim bench train --batch 256 --obs 64 --act 16 --agents 1
    #[command(verbatim_doc_comment)]
    Train(TrainBenchArgs),
    /// Environment slots per second on the paper scenario at a given size, policy included.
    ///
    /// Example: ntnsim bench slots --users 1000 --uavs 8 --subchannels 32 --policy greedy --json
    #[command(verbatim_doc_comment)]
    Slots(SlotsArgs),
    /// The scaling study of docs/performance.md, as CSV, JSON and plots.
    ///
    /// Slots/s and peak memory against users (each point a `bench slots` child), events/s
    /// against pending events.
    ///
    /// Examples:
    ///   ntnsim bench scale --out results/scale
    ///   ntnsim bench scale --users 10,100,1000 --policy greedy --pending 1000 --out results/quick
    #[command(verbatim_doc_comment)]
    Scale(scale::ScaleArgs),
}

pub(crate) fn execute(command: BenchCommand) -> Result<(), Failure> {
    match command {
        BenchCommand::Hold(a) => {
            let r = ntnsim_bench::hold::run(a.pending, a.events, a.runs, a.seed).map_err(blamed)?;
            report(a.json, &r, hold)
        }
        BenchCommand::Noma(a) => {
            let s = &a.size;
            let python = std::env::var("NTNSIM_NUMPY_PYTHON")
                .unwrap_or_else(|_| ntnsim_bench::noma::DEFAULT_PYTHON.to_owned());
            let numpy = a.reference.map(|NomaReferenceArg::Numpy| NumpyJob {
                python: &python,
                calls: a.reference_calls,
            });
            let r =
                ntnsim_bench::noma::run(s.users, s.uavs, s.subchannels, (a.calls, a.runs), numpy)
                    .map_err(blamed)?;
            report(a.json, &r, noma)
        }
        BenchCommand::Slots(a) => {
            let r = ntnsim_bench::slots::run(&a.setup(), a.slots, a.runs).map_err(blamed)?;
            report(a.json, &r, slots)
        }
        BenchCommand::Scale(a) => scale::execute(a),
        BenchCommand::Train(a) => {
            let shapes = a.obs.zip(a.act).zip(a.agents).map(|((o, x), k)| (o, x, k));
            let python = std::env::var("NTNSIM_TORCH_PYTHON")
                .unwrap_or_else(|_| ntnsim_bench::torch::DEFAULT_PYTHON.to_owned());
            let torch = a.reference.map(|r| match r {
                ReferenceArg::Torch => (python.as_str(), Script::Maddpg),
                ReferenceArg::TorchTuned => (python.as_str(), Script::Tuned),
            });
            let setup = ntnsim_bench::train::TrainSetup {
                batch: a.batch,
                shapes,
                shared_hidden: a.shared,
                autograd: a.autograd,
            };
            let r = ntnsim_bench::train::run(&setup, a.updates, a.runs, torch).map_err(blamed)?;
            report(a.json, &r, train)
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

#[derive(Args, Debug)]
pub(crate) struct TrainBenchArgs {
    /// Mini-batch size.
    #[arg(long, default_value_t = 8, value_parser = clap::builder::RangedU64ValueParser::<usize>::new().range(1..=65536))]
    batch: usize,
    /// Observation size of every agent (with --act and --agents; default: the paper's agents).
    #[arg(long, requires_all = ["act", "agents"])]
    #[arg(value_parser = clap::builder::RangedU64ValueParser::<usize>::new().range(1..=65536))]
    obs: Option<usize>,
    /// Action size of every agent.
    #[arg(long, requires_all = ["obs", "agents"])]
    #[arg(value_parser = clap::builder::RangedU64ValueParser::<usize>::new().range(1..=65536))]
    act: Option<usize>,
    /// Number of agents.
    #[arg(long, requires_all = ["obs", "act"])]
    #[arg(value_parser = clap::builder::RangedU64ValueParser::<usize>::new().range(1..=1024))]
    agents: Option<usize>,
    /// The shared (per-entity) networks of `paper_shared.ron`, this many units wide, over the
    /// paper scenario's agents (instead of the paper's MLPs).
    #[arg(long, conflicts_with_all = ["obs", "reference"])]
    #[arg(value_parser = clap::builder::RangedU64ValueParser::<usize>::new().range(1..=1024))]
    shared: Option<usize>,
    /// Run the paper's MLPs' update on candle's autograd, as before the hand-written passes
    /// (the same update, rounded in another order), to time the two in one sitting.
    #[arg(long, conflicts_with = "shared")]
    autograd: bool,
    /// Updates per timed run.
    #[arg(long, default_value_t = 20, value_parser = clap::value_parser!(u64).range(1..=1_000_000))]
    updates: u64,
    /// Timed runs; the median is reported.
    #[arg(long, default_value_t = 3, value_parser = clap::builder::RangedU64ValueParser::<usize>::new().range(1..=1000))]
    runs: usize,
    /// Time the same update in PyTorch next, in this invocation (under NTNSIM_TORCH_PYTHON,
    /// else /usr/bin/python3; skipped, with the reason, where torch is missing).
    #[arg(long, value_enum)]
    reference: Option<ReferenceArg>,
    /// Print one JSON object instead of text.
    #[arg(long)]
    json: bool,
}

/// The references `bench train` can time beside ntnsim.
#[derive(clap::ValueEnum, Clone, Copy, Debug)]
pub(crate) enum ReferenceArg {
    /// PyTorch (Debian's python3-torch): the update as ntnsim's is written
    /// (bench/reference/torch_maddpg.py).
    Torch,
    /// PyTorch with its fast paths on: foreach Adam and soft updates, gradients set to None,
    /// the critic frozen in the actor's backward pass (bench/reference/torch_ddpg.py --all).
    TorchTuned,
}

/// The reference `bench noma` can time beside ntnsim.
#[derive(clap::ValueEnum, Clone, Copy, Debug)]
pub(crate) enum NomaReferenceArg {
    /// The same rates in vectorised numpy (bench/reference/numpy_noma.py), under
    /// $NTNSIM_NUMPY_PYTHON or python3, checked against ntnsim's link by link.
    Numpy,
}

/// A world's size for the benchmarks (the paper scenario otherwise).
#[derive(Args, Debug)]
pub(crate) struct SizeArgs {
    /// Ground users.
    #[arg(long, default_value_t = 40, value_parser = clap::builder::RangedU64ValueParser::<usize>::new().range(1..=100000))]
    users: usize,
    /// UAV base stations.
    #[arg(long, default_value_t = 2, value_parser = clap::builder::RangedU64ValueParser::<usize>::new().range(1..=1024))]
    uavs: usize,
    /// Subchannels per UAV.
    #[arg(long, default_value_t = 8, value_parser = clap::builder::RangedU64ValueParser::<usize>::new().range(1..=1024))]
    subchannels: usize,
}

#[derive(Args, Debug)]
pub(crate) struct SlotsArgs {
    #[command(flatten)]
    size: SizeArgs,
    /// Any policy `run` takes: a built-in name, full_power+NAME, or a policy folder.
    #[arg(long, default_value = "greedy")]
    policy: String,
    /// Event timing instead of the paper's slotted one.
    #[arg(long)]
    event: bool,
    /// Play the dense action vectors and observations (as a learner or Python sees the
    /// environment) even for a policy with the sparse path (greedy, the classical schedulers).
    #[arg(long)]
    dense: bool,
    /// Slots per timed run.
    #[arg(long, default_value_t = 20_000, value_parser = clap::value_parser!(u64).range(1..=1_000_000_000))]
    slots: u64,
    /// Timed runs; the median is reported.
    #[arg(long, default_value_t = 3, value_parser = clap::builder::RangedU64ValueParser::<usize>::new().range(1..=1000))]
    runs: usize,
    /// Print one JSON object instead of text.
    #[arg(long)]
    json: bool,
}

impl SlotsArgs {
    fn setup(&self) -> SlotsSetup {
        let s = &self.size;
        SlotsSetup {
            size: (s.users, s.uavs, s.subchannels),
            policy: self.policy.clone(),
            timing: if self.event {
                Timing::Event
            } else {
                Timing::Slotted
            },
            dense: self.dense,
        }
    }
}

#[derive(Args, Debug)]
pub(crate) struct NomaArgs {
    #[command(flatten)]
    size: SizeArgs,
    /// Solver calls per timed run.
    #[arg(long, default_value_t = 200_000, value_parser = clap::value_parser!(u64).range(1..=1_000_000_000))]
    calls: u64,
    /// Time this reference on the same links in the same invocation, or say why it cannot.
    #[arg(long, value_enum)]
    reference: Option<NomaReferenceArg>,
    /// The reference's calls per timed run (a numpy call costs about a hundred of ntnsim's).
    #[arg(long, default_value_t = 2_000, requires = "reference", value_parser = clap::value_parser!(u64).range(1..=1_000_000_000))]
    reference_calls: u64,
    /// Timed runs; the median is reported.
    #[arg(long, default_value_t = 5, value_parser = clap::builder::RangedU64ValueParser::<usize>::new().range(1..=1000))]
    runs: usize,
    /// Print one JSON object instead of text.
    #[arg(long)]
    json: bool,
}

#[derive(Args, Debug)]
pub(crate) struct HoldArgs {
    /// Events pending throughout.
    #[arg(long, default_value_t = 1000, value_parser = clap::value_parser!(u32).range(1..=10_000_000))]
    pending: u32,
    /// Events delivered per timed run.
    #[arg(long, default_value_t = 10_000_000, value_parser = clap::value_parser!(u64).range(1..=100_000_000_000))]
    events: u64,
    /// Timed runs; the median is reported.
    #[arg(long, default_value_t = 5, value_parser = clap::builder::RangedU64ValueParser::<usize>::new().range(1..=1000))]
    runs: usize,
    /// Master seed of the delays.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Print one JSON object instead of text.
    #[arg(long)]
    json: bool,
}

/// `bench hold`.
pub(crate) fn hold(r: &HoldReport) -> String {
    format!(
        "hold: {} pending, {} events x {} runs: median {:.3} s, {:.2} M events/s; BinaryHeap in the same runs {:.2} M events/s ({:.2}x) ({} CPUs, {})\n",
        r.pending,
        r.events,
        r.runs,
        r.seconds,
        r.events_per_sec / 1e6,
        r.binary_heap_events_per_sec / 1e6,
        r.speedup_over_binary_heap,
        r.machine.cpus,
        r.machine.arch,
    )
}

/// `bench noma`.
fn noma(r: &NomaReport) -> String {
    let reference = match &r.reference {
        None => String::new(),
        Some(NumpyReference::Measured(n)) => format!(
            "; numpy {} in the same invocation {:.0} calls/s ({:.1}x), its results within {:.1e} of ntnsim's, {} outage flags differ",
            n.numpy, n.calls_per_sec, n.speedup, n.max_relative_difference, n.outages_differ
        ),
        Some(NumpyReference::Skipped(why)) => format!("; numpy reference skipped: {why}"),
    };
    format!(
        "noma: {} users, {} UAVs, {} subchannels, {} links: median {:.0} ns/call, {:.0} calls/s{reference} ({} CPUs, {})\n",
        r.users,
        r.uavs,
        r.subchannels,
        r.links,
        r.ns_per_call,
        r.calls_per_sec,
        r.machine.cpus,
        r.machine.arch,
    )
}

/// `bench slots`.
fn slots(r: &SlotsReport) -> String {
    format!(
        "slots: {} users, {} UAVs, {} subchannels, {} policy, {} timing, {} path: median {:.0} slots/s, peak memory {} ({} CPUs, {})\n",
        r.users,
        r.uavs,
        r.subchannels,
        r.policy,
        r.timing,
        r.path,
        r.slots_per_sec,
        r.peak_rss_bytes.map_or("unknown".to_owned(), |b| format!(
            "{:.1} MiB",
            b as f64 / 1048576.0
        )),
        r.machine.cpus,
        r.machine.arch,
    )
}

/// `bench train`.
fn train(r: &TrainBenchReport) -> String {
    let reference = match &r.reference {
        None => String::new(),
        Some(Reference::Measured(t)) => format!(
            "; PyTorch {} ({}) in the same invocation {:.2} ms at its fastest, {} thread(s) ({:.2}x)",
            t.torch,
            t.script,
            t.ms_per_update,
            t.threads,
            r.speedup_over_reference.unwrap_or(f64::NAN)
        ),
        Some(Reference::Skipped(why)) => format!("; PyTorch reference skipped: {why}"),
    };
    format!(
        "train: {} networks, batch {}, agents (obs, act) {:?}: median {:.2} ms per MADDPG update, weights {}{reference} ({} CPUs)\n",
        r.networks,
        r.batch,
        r.obs_sizes.iter().zip(&r.act_sizes).collect::<Vec<_>>(),
        r.ms_per_update,
        r.weights_digest,
        r.machine.cpus
    )
}
