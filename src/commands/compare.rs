//! `ntnsim compare`: policies on the same paired seeds, against the first and the bound.

use clap::Args;
use ntnsim_agents::PolicySpec;
use ntnsim_engine::SeedPlan;
use ntnsim_experiment::compare::{Comparison, compare, default_policies};
use ntnsim_experiment::threads::MAX_THREADS;

use super::{Failure, ScenarioArgs, blamed, parse_policy, print_json, say};

#[derive(Args, Debug)]
pub(crate) struct CompareArgs {
    #[command(flatten)]
    scenario: ScenarioArgs,
    /// A policy to compare (repeat the flag; the first is the reference): a built-in, full_power+NAME, or a checkpoint folder. Default: greedy, the classical schedulers, the optimiser and full_power+optimiser, random and full power.
    #[arg(long = "policy", value_parser = parse_policy)]
    policies: Vec<PolicySpec>,
    /// How many paired seeds (at least 2: a standard error needs two).
    #[arg(long, default_value_t = 30, value_parser = clap::value_parser!(u64).range(2..=100_000))]
    seeds: u64,
    /// The first seed index: seed r is derive_seed(seed, first + r). The default, 2^42, is a
    /// range no training, validation or evaluation plays, so a learned policy is never
    /// compared on seeds it saw; 0 plays the seeds of a paired sweep's replications.
    #[arg(long, default_value_t = SeedPlan::COMPARISON_FIRST)]
    first_seed: u64,
    /// Worker threads (default: all cores); the result does not depend on it.
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..=MAX_THREADS as u64))]
    threads: Option<u64>,
    /// Print JSON instead of text.
    #[arg(long)]
    json: bool,
}

pub(crate) fn execute(a: CompareArgs, quiet: bool) -> Result<(), Failure> {
    let scenario = a.scenario.load()?;
    let policies = if a.policies.is_empty() {
        default_policies()
    } else {
        a.policies
    };
    let work = || compare(&scenario, &policies, a.first_seed, a.seeds);
    let jobs = policies.len() * a.seeds as usize;
    let threads = a.threads.map(|n| (n as usize).min(jobs.max(1)));
    let c = ntnsim_experiment::threads::install(threads, work)
        .map_err(blamed)?
        .map_err(blamed)?;
    if a.json {
        return print_json(&c);
    }
    say(quiet, render(&c));
    Ok(())
}

/// A paired comparison of policies.
fn render(c: &Comparison) -> String {
    let mut out = format!(
        "{}: {} paired seeds (indices {}..{}), mean slot AoI in slots\n",
        c.scenario,
        c.seeds,
        c.first_seed,
        u128::from(c.first_seed) + u128::from(c.seeds)
    );
    out += &format!(
        "  {:<24} {:>16} {:>26} {:>12} {:>14}\n",
        "policy",
        "mean ± s.e.",
        format!("vs {} (paired) ± s.e.", c.reference),
        "above bound",
        "power users/UAVs"
    );
    for r in &c.rows {
        let vs = if r.policy == c.reference {
            "—".to_owned()
        } else {
            format!(
                "{:+.3} ± {:.3} ({:+.1} %)",
                r.difference, r.difference_std_error, r.difference_percent
            )
        };
        let fraction = |f: Option<f64>| f.map_or("—".to_owned(), |f| format!("{f:.2}"));
        out += &format!(
            "  {:<24} {:>16} {:>26} {:>10.0} % {:>9} / {}\n",
            r.policy,
            format!("{:.3} ± {:.3}", r.mean_slot_aoi, r.std_error),
            vs,
            r.above_bound_percent,
            fraction(r.user_power_fraction),
            fraction(r.backhaul_power_fraction)
        );
    }
    out += &format!(
        "  {:<24} {:>16}   (valid for every policy on every seed; long run {:.3})\n",
        "lower bound",
        format!("{:.3}", c.bound.episode_mean_slot_aoi),
        c.bound.long_run_mean_slot_aoi
    );
    out
}
