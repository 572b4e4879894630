//! The command line's flags and subcommands (clap), for `main.rs` to dispatch.

use std::path::PathBuf;

use clap::{Args, Parser, Subcommand, ValueEnum};
use ntnsim::agents::learned::config::Algorithm;
use ntnsim::scenario::PolicySpec;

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
    /// Print the lower bound on the mean slot AoI that no policy beats on any seed, and what
    /// it rests on (the proof: docs/bound.md).
    ///
    /// Example: ntnsim bound scenarios/paper.ron --set world.users.count=20
    Bound(BoundArgs),
    /// Compare policies on the same (paired) seeds: mean slot AoI ± standard error, the paired
    /// difference from the first policy ± its standard error, and the distance to the bound.
    ///
    /// Examples:
    ///   ntnsim compare scenarios/paper.ron --seeds 100
    ///   ntnsim compare scenarios/paper.ron --policy greedy --policy max_age --policy policies/paper-maddpg
    Compare(CompareArgs),
    /// Reproduce the paper's section V: every figure (per user count, with the policies the
    /// paper compares, in the paper's literal setup, MODEL.md's and ntnsim's regimes), the
    /// convergence figure, the table of AoI gaps and a claims table, written to REPORT.md.
    /// Resumable: run it again and it continues where it stopped.
    ///
    /// Examples:
    ///   ntnsim reproduce                                  (about 10 minutes on 2 cores)
    ///   ntnsim reproduce --report docs/reproduction       (the committed report)
    ///   ntnsim reproduce --quick --out /tmp/repro         (seconds: the whole path, tiny)
    Reproduce(ReproduceArgs),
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

#[derive(Args, Debug)]
pub(crate) struct RunArgs {
    #[command(flatten)]
    pub(crate) scenario: ScenarioArgs,
    /// The result folder (default: results/<scenario name>).
    #[arg(long)]
    pub(crate) out: Option<PathBuf>,
    /// Replace an existing result folder.
    #[arg(long)]
    pub(crate) force: bool,
    /// Override the policy: greedy, random, full_power, or a checkpoint folder.
    #[arg(long, value_parser = PolicySpec::parse_arg)]
    pub(crate) policy: Option<PolicySpec>,
}

#[derive(Args, Debug)]
pub(crate) struct SweepArgs {
    #[command(flatten)]
    pub(crate) scenario: ScenarioArgs,
    /// The sweep folder (default: results/<scenario name>); an unfinished one is resumed.
    #[arg(long)]
    pub(crate) out: Option<PathBuf>,
    /// Worker threads (default: every core). Results do not depend on it.
    #[arg(long, value_parser = clap::builder::RangedU64ValueParser::<usize>::new().range(1..=1024))]
    pub(crate) threads: Option<usize>,
    /// Run only shard i of n (runs whose index is i mod n), e.g. 0/4.
    #[arg(long)]
    pub(crate) shard: Option<String>,
    /// Replace a folder that holds another sweep.
    #[arg(long)]
    pub(crate) force: bool,
}

#[derive(Args, Debug)]
pub(crate) struct MergeArgs {
    /// The shard folders.
    #[arg(required = true)]
    pub(crate) shards: Vec<PathBuf>,
    /// The merged folder.
    #[arg(long)]
    pub(crate) out: PathBuf,
    /// Replace an existing folder.
    #[arg(long)]
    pub(crate) force: bool,
}

#[derive(Args, Debug)]
pub(crate) struct TrainArgs {
    #[command(flatten)]
    pub(crate) scenario: ScenarioArgs,
    /// The algorithm.
    #[arg(long, value_enum, default_value_t = AlgoArg::Maddpg)]
    pub(crate) algo: AlgoArg,
    /// Episodes to train in all (a resumed run continues up to this number).
    #[arg(long, default_value_t = 100, value_parser = clap::value_parser!(u64).range(1..=10_000_000))]
    pub(crate) episodes: u64,
    /// The output folder (default: results/<scenario name>-<algo>).
    #[arg(long)]
    pub(crate) out: Option<PathBuf>,
    /// A checkpoint every this many episodes (0: only the final one).
    #[arg(long, default_value_t = 10)]
    pub(crate) checkpoint_every: u64,
    /// Continue from a checkpoint folder.
    #[arg(long)]
    pub(crate) resume: Option<PathBuf>,
    /// Episodes for the final evaluation against the baselines.
    #[arg(long, default_value_t = 3, value_parser = clap::value_parser!(u64).range(1..=100_000))]
    pub(crate) eval_episodes: u64,
    /// Score the actors on validation seeds every this many episodes and keep the best in
    /// OUT/best, which then is the evaluated policy (0: never; the last actors are).
    #[arg(long, default_value_t = 0)]
    pub(crate) select_every: u64,
    /// Validation episodes per score.
    #[arg(long, default_value_t = 3, value_parser = clap::value_parser!(u64).range(1..=100_000))]
    pub(crate) select_episodes: u64,
    /// Train into an existing folder.
    #[arg(long)]
    pub(crate) force: bool,
}

/// `--algo`'s values.
#[derive(Clone, Copy, Debug, ValueEnum)]
pub(crate) enum AlgoArg {
    /// MADDPG (the paper's).
    Maddpg,
    /// P2P-VFRL (MADDPG with peer averaging of the actors).
    Vfrl,
    /// Evolution strategies over the actors (no critic; each "episode" is a generation of
    /// `learn.search.population` antithetic pairs).
    Search,
}

impl AlgoArg {
    pub(crate) fn algorithm(self) -> Algorithm {
        match self {
            AlgoArg::Maddpg => Algorithm::Maddpg,
            AlgoArg::Vfrl => Algorithm::Vfrl,
            AlgoArg::Search => Algorithm::Search,
        }
    }

    pub(crate) fn name(self) -> &'static str {
        match self {
            AlgoArg::Maddpg => "maddpg",
            AlgoArg::Vfrl => "vfrl",
            AlgoArg::Search => "search",
        }
    }
}

#[derive(Args, Debug)]
pub(crate) struct CurvesArgs {
    /// Folders written by `ntnsim train`.
    #[arg(required = true)]
    pub(crate) folders: Vec<PathBuf>,
    /// The chart's path without extension (.png and .svg are written).
    #[arg(long)]
    pub(crate) out: PathBuf,
    /// Replace an existing chart.
    #[arg(long)]
    pub(crate) force: bool,
}

#[derive(Args, Debug)]
pub(crate) struct ExportArgs {
    /// A full checkpoint folder (final/, best/ or checkpoints/episode-N/).
    pub(crate) checkpoint: PathBuf,
    /// The policy folder to write.
    #[arg(long)]
    pub(crate) out: PathBuf,
    /// Replace an existing folder.
    #[arg(long)]
    pub(crate) force: bool,
}

#[derive(Args, Debug)]
pub(crate) struct CheckArgs {
    #[command(flatten)]
    pub(crate) scenario: ScenarioArgs,
}

#[derive(Args, Debug)]
pub(crate) struct BoundArgs {
    #[command(flatten)]
    pub(crate) scenario: ScenarioArgs,
    /// Print JSON instead of text.
    #[arg(long)]
    pub(crate) json: bool,
}

#[derive(Args, Debug)]
pub(crate) struct CompareArgs {
    #[command(flatten)]
    pub(crate) scenario: ScenarioArgs,
    /// A policy to compare (repeat the flag; the first is the reference). Default: greedy,
    /// the classical schedulers, random and full power.
    #[arg(long = "policy", value_parser = PolicySpec::parse_arg)]
    pub(crate) policies: Vec<PolicySpec>,
    /// How many paired seeds.
    #[arg(long, default_value_t = 30, value_parser = clap::value_parser!(u64).range(1..=100_000))]
    pub(crate) seeds: u64,
    /// The first seed index (seeds `derive_seed(seed, first + r)`): keep the seeds a learned
    /// policy was trained or selected on out of a comparison.
    #[arg(long, default_value_t = 0)]
    pub(crate) first_seed: u64,
    /// Worker threads (default: all cores); the result does not depend on it.
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..=1024))]
    pub(crate) threads: Option<u64>,
    /// Print JSON instead of text.
    #[arg(long)]
    pub(crate) json: bool,
}

#[derive(Args, Debug)]
pub(crate) struct ReproduceArgs {
    /// The work folder: one sweep folder per figure and setup, resumed when run again.
    #[arg(long, default_value = "results/reproduction")]
    pub(crate) out: PathBuf,
    /// Where REPORT.md and its figures go (default: OUT/report). A folder ntnsim did not
    /// write is never replaced.
    #[arg(long)]
    pub(crate) report: Option<PathBuf>,
    /// A few seconds of tiny runs (2 seeds, 30 slots, two x values, 10 and 40 users): the
    /// whole path, for tests.
    #[arg(long)]
    pub(crate) quick: bool,
    /// Paired seeds per point of the full run.
    #[arg(long, default_value_t = 50, value_parser = clap::value_parser!(u32).range(2..=10_000))]
    pub(crate) replications: u32,
    /// The learned policy of the figures.
    #[arg(long, default_value = "policies/paper-maddpg")]
    pub(crate) learned: PathBuf,
    /// The trainings of the convergence figure (folders maddpg-csi0 … vfrl-csi20).
    #[arg(long, default_value = "policies/convergence")]
    pub(crate) trainings: PathBuf,
    /// Worker threads (default: all cores); the report does not depend on it.
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..=1024))]
    pub(crate) threads: Option<u64>,
    /// Replace sweep folders that hold another sweep (ntnsim's own only).
    #[arg(long)]
    pub(crate) force: bool,
}

#[derive(Args, Debug)]
pub(crate) struct PlotArgs {
    /// A result folder.
    pub(crate) results: PathBuf,
}

#[derive(Subcommand, Debug)]
pub(crate) enum BenchCommand {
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
    /// The scaling study of docs/performance.md: slots/s and peak memory against users (each
    /// point a `bench slots` child), events/s against pending events; CSV, JSON and plots.
    ///
    /// Example: ntnsim bench scale --out results/scale
    ///          ntnsim bench scale --users 10,100,1000 --policy greedy --pending 1000 --out results/quick
    Scale(ScaleArgs),
}

#[derive(Args, Debug)]
pub(crate) struct ScaleArgs {
    /// Where the files go (a new folder, or one ntnsim wrote with --force).
    #[arg(long)]
    pub(crate) out: PathBuf,
    /// Replace --out if ntnsim wrote it.
    #[arg(long)]
    pub(crate) force: bool,
    /// The user counts.
    #[arg(
        long,
        value_delimiter = ',',
        default_value = "10,100,1000,10000,100000"
    )]
    #[arg(value_parser = clap::builder::RangedU64ValueParser::<usize>::new().range(1..=100000))]
    pub(crate) users: Vec<usize>,
    /// UAVs at every user count.
    #[arg(long, default_value_t = 8, value_parser = clap::builder::RangedU64ValueParser::<usize>::new().range(1..=1024))]
    pub(crate) uavs: usize,
    /// Subchannels per UAV at every user count.
    #[arg(long, default_value_t = 32, value_parser = clap::builder::RangedU64ValueParser::<usize>::new().range(1..=1024))]
    pub(crate) subchannels: usize,
    /// Policies (each in both timings).
    #[arg(
        long = "policy",
        value_delimiter = ',',
        default_value = "greedy,max_age"
    )]
    pub(crate) policies: Vec<String>,
    /// Pending-event counts of the hold model.
    #[arg(
        long,
        value_delimiter = ',',
        default_value = "100,1000,10000,100000,1000000"
    )]
    #[arg(value_parser = clap::value_parser!(u32).range(1..=10_000_000))]
    pub(crate) pending: Vec<u32>,
    /// Events per timed hold run (at least 4 x the pending count).
    #[arg(long, default_value_t = 5_000_000, value_parser = clap::value_parser!(u64).range(1..=100_000_000_000))]
    pub(crate) events: u64,
    /// Timed runs per point; the median is kept.
    #[arg(long, default_value_t = 3, value_parser = clap::builder::RangedU64ValueParser::<usize>::new().range(1..=100))]
    pub(crate) runs: usize,
    /// User-slots per timed run (slots = this / users, within 10..=20000).
    #[arg(long, default_value_t = 2_000_000, value_parser = clap::value_parser!(u64).range(1..=1_000_000_000_000))]
    pub(crate) user_slots: u64,
}

#[derive(Args, Debug)]
pub(crate) struct TrainBenchArgs {
    /// Mini-batch size.
    #[arg(long, default_value_t = 8, value_parser = clap::builder::RangedU64ValueParser::<usize>::new().range(1..=65536))]
    pub(crate) batch: usize,
    /// Observation size of every agent (with --act and --agents; default: the paper's agents).
    #[arg(long, requires_all = ["act", "agents"])]
    #[arg(value_parser = clap::builder::RangedU64ValueParser::<usize>::new().range(1..=65536))]
    pub(crate) obs: Option<usize>,
    /// Action size of every agent.
    #[arg(long, requires_all = ["obs", "agents"])]
    #[arg(value_parser = clap::builder::RangedU64ValueParser::<usize>::new().range(1..=65536))]
    pub(crate) act: Option<usize>,
    /// Number of agents.
    #[arg(long, requires_all = ["obs", "act"])]
    #[arg(value_parser = clap::builder::RangedU64ValueParser::<usize>::new().range(1..=1024))]
    pub(crate) agents: Option<usize>,
    /// Updates per timed run.
    #[arg(long, default_value_t = 20, value_parser = clap::value_parser!(u64).range(1..=1_000_000))]
    pub(crate) updates: u64,
    /// Timed runs; the median is reported.
    #[arg(long, default_value_t = 3, value_parser = clap::builder::RangedU64ValueParser::<usize>::new().range(1..=1000))]
    pub(crate) runs: usize,
    /// Print one JSON object instead of text.
    #[arg(long)]
    pub(crate) json: bool,
}

/// A world's size for the benchmarks (the paper scenario otherwise).
#[derive(Args, Debug)]
pub(crate) struct SizeArgs {
    /// Ground users.
    #[arg(long, default_value_t = 40, value_parser = clap::builder::RangedU64ValueParser::<usize>::new().range(1..=100000))]
    pub(crate) users: usize,
    /// UAV base stations.
    #[arg(long, default_value_t = 2, value_parser = clap::builder::RangedU64ValueParser::<usize>::new().range(1..=1024))]
    pub(crate) uavs: usize,
    /// Subchannels per UAV.
    #[arg(long, default_value_t = 8, value_parser = clap::builder::RangedU64ValueParser::<usize>::new().range(1..=1024))]
    pub(crate) subchannels: usize,
}

#[derive(Args, Debug)]
pub(crate) struct SlotsArgs {
    #[command(flatten)]
    pub(crate) size: SizeArgs,
    /// Any policy `run` takes: a built-in name, full_power+NAME, or a policy folder.
    #[arg(long, default_value = "greedy")]
    pub(crate) policy: String,
    /// Event timing instead of the paper's slotted one.
    #[arg(long)]
    pub(crate) event: bool,
    /// Play the dense action vectors and observations (as a learner or Python sees the
    /// environment) even for a policy with the sparse path (greedy, the classical schedulers).
    #[arg(long)]
    pub(crate) dense: bool,
    /// Slots per timed run.
    #[arg(long, default_value_t = 20_000, value_parser = clap::value_parser!(u64).range(1..=1_000_000_000))]
    pub(crate) slots: u64,
    /// Timed runs; the median is reported.
    #[arg(long, default_value_t = 3, value_parser = clap::builder::RangedU64ValueParser::<usize>::new().range(1..=1000))]
    pub(crate) runs: usize,
    /// Print one JSON object instead of text.
    #[arg(long)]
    pub(crate) json: bool,
}

#[derive(Args, Debug)]
pub(crate) struct NomaArgs {
    #[command(flatten)]
    pub(crate) size: SizeArgs,
    /// Solver calls per timed run.
    #[arg(long, default_value_t = 200_000, value_parser = clap::value_parser!(u64).range(1..=1_000_000_000))]
    pub(crate) calls: u64,
    /// Timed runs; the median is reported.
    #[arg(long, default_value_t = 5, value_parser = clap::builder::RangedU64ValueParser::<usize>::new().range(1..=1000))]
    pub(crate) runs: usize,
    /// Print one JSON object instead of text.
    #[arg(long)]
    pub(crate) json: bool,
}

#[derive(Args, Debug)]
pub(crate) struct HoldArgs {
    /// Events pending throughout.
    #[arg(long, default_value_t = 1000, value_parser = clap::value_parser!(u32).range(1..=10_000_000))]
    pub(crate) pending: u32,
    /// Events delivered per timed run.
    #[arg(long, default_value_t = 10_000_000, value_parser = clap::value_parser!(u64).range(1..=100_000_000_000))]
    pub(crate) events: u64,
    /// Timed runs; the median is reported.
    #[arg(long, default_value_t = 5, value_parser = clap::builder::RangedU64ValueParser::<usize>::new().range(1..=1000))]
    pub(crate) runs: usize,
    /// Master seed of the delays.
    #[arg(long, default_value_t = 1)]
    pub(crate) seed: u64,
    /// Print one JSON object instead of text.
    #[arg(long)]
    pub(crate) json: bool,
}
