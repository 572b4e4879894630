//! `ntnsim train`: MADDPG, P2P-VFRL or evolution strategies on a scenario, into a training
//! folder.

use std::path::{Path, PathBuf};
use std::time::Instant;

use clap::{Args, ValueEnum};
use ntnsim_agents::learned::config::Algorithm;
use ntnsim_experiment::output::refuse_existing;
use ntnsim_experiment::train::{TrainOptions, TrainReport, train};

use super::{Failure, ScenarioArgs, blamed, say};
use crate::progress::Bar;

#[derive(Args, Debug)]
pub(crate) struct TrainArgs {
    #[command(flatten)]
    scenario: ScenarioArgs,
    /// The algorithm.
    #[arg(long, value_enum, default_value_t = AlgoArg::Maddpg)]
    algo: AlgoArg,
    /// Episodes to train in all (a resumed run continues up to this number).
    #[arg(long, default_value_t = 100, value_parser = clap::value_parser!(u64).range(1..=10_000_000))]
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
    /// Start the actors from a trained policy's (a policy or checkpoint folder of the same
    /// networks, e.g. a search's): the critics learn from scratch.
    #[arg(long, conflicts_with = "resume")]
    init_actors: Option<PathBuf>,
    /// Episodes for the final evaluation against the baselines.
    #[arg(long, default_value_t = 3, value_parser = clap::value_parser!(u64).range(1..=100_000))]
    eval_episodes: u64,
    /// Score the actors on validation seeds every this many episodes and keep the best in
    /// OUT/best, which then is the evaluated policy (0: never; the last actors are).
    #[arg(long, default_value_t = 0)]
    select_every: u64,
    /// Validation episodes per score.
    #[arg(long, default_value_t = 3, value_parser = clap::value_parser!(u64).range(1..=100_000))]
    select_episodes: u64,
    /// Train into an existing folder.
    #[arg(long)]
    force: bool,
}

/// `--algo`'s values.
#[derive(Clone, Copy, Debug, ValueEnum)]
enum AlgoArg {
    /// MADDPG (the paper's).
    Maddpg,
    /// P2P-VFRL (MADDPG with peer averaging of the actors).
    Vfrl,
    /// Evolution strategies over the actors (no critic; each "episode" is a generation of
    /// `learn.search.population` antithetic pairs).
    Search,
}

impl AlgoArg {
    fn algorithm(self) -> Algorithm {
        match self {
            AlgoArg::Maddpg => Algorithm::Maddpg,
            AlgoArg::Vfrl => Algorithm::Vfrl,
            AlgoArg::Search => Algorithm::Search,
        }
    }

    fn name(self) -> &'static str {
        match self {
            AlgoArg::Maddpg => "maddpg",
            AlgoArg::Vfrl => "vfrl",
            AlgoArg::Search => "search",
        }
    }
}

pub(crate) fn execute(a: TrainArgs, quiet: bool) -> Result<(), Failure> {
    let s = a.scenario.load()?;
    let out = a
        .out
        .clone()
        .unwrap_or_else(|| Path::new("results").join(format!("{}-{}", s.name, a.algo.name())));
    // Resuming writes on into the training's own folder; anything else is a new folder.
    if a.resume.is_none() || a.force {
        refuse_existing(&out, a.force).map_err(blamed)?;
    }
    let opts = TrainOptions {
        algorithm: a.algo.algorithm(),
        episodes: a.episodes,
        out: out.clone(),
        checkpoint_every: a.checkpoint_every,
        resume: a.resume.clone(),
        init_actors: a.init_actors.clone(),
        eval_episodes: a.eval_episodes,
        select_every: a.select_every,
        select_episodes: a.select_episodes,
        force: a.force,
    };
    let start = Instant::now();
    let report = train(&s, &opts, &Bar::episodes(quiet)).map_err(blamed)?;
    let wall_s = start.elapsed().as_secs_f64();
    say(quiet, render(&report, wall_s, &out));
    Ok(())
}

/// A finished training run.
fn render(report: &TrainReport, wall_s: f64, out: &Path) -> String {
    let r = report;
    let mut text = format!(
        "{:?}: {} episodes in {wall_s:.1} s ({:.0} steps/s)\n",
        r.algorithm, r.episodes, r.steps_per_sec
    );
    text += &format!(
        "  mean slot AoI, trained policy  {:.3}  ({}/, episode {})\n",
        r.learned_mean_slot_aoi, r.policy, r.policy_episode
    );
    text += &format!(
        "  last actors                    {:.3}\n",
        r.last_mean_slot_aoi
    );
    text += &format!(
        "  greedy                         {:.3}\n",
        r.greedy_mean_slot_aoi
    );
    text += &format!(
        "  random                         {:.3}\n",
        r.random_mean_slot_aoi
    );
    text += &format!(
        "results in {0}/ (episodes.csv, learning_curve.png, evaluation.json); policy in {0}/{1}\n",
        out.display(),
        r.policy
    );
    text
}
