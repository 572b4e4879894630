//! `ntnsim compare`: policies on the same paired seeds, against the first and the bound.

use clap::Args;
use ntnsim_agents::PolicySpec;
use ntnsim_engine::SeedPlan;
use ntnsim_experiment::compare::{Comparison, Group, compare_groups, default_policies};
use ntnsim_experiment::threads::MAX_THREADS;

use super::{Failure, ScenarioArgs, blamed, parse_policy, print_json, say};

#[derive(Args, Debug)]
pub(crate) struct CompareArgs {
    #[command(flatten)]
    scenario: ScenarioArgs,
    /// A policy to compare (repeat the flag; the first is the reference): a built-in, full_power+NAME, centroid+NAME, a shipped policy or a checkpoint folder. Default: greedy, the classical schedulers, the optimiser and full_power+optimiser, random, full power, zero and noise.
    #[arg(long = "policy", value_parser = parse_policy)]
    policies: Vec<PolicySpec>,
    /// Several training runs compared as one (repeat the flag): NAME=POLICY,POLICY,… (each a
    /// checkpoint folder or any policy --policy takes). Reported as rliable reports RL results:
    /// the interquartile mean over runs × seeds with its stratified bootstrap 95 % interval,
    /// the probability of improvement over the reference (the first --policy) and between
    /// groups.
    #[arg(long = "group", value_parser = parse_group)]
    groups: Vec<Group>,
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
    let policies = if a.policies.is_empty() && a.groups.is_empty() {
        default_policies()
    } else {
        a.policies
    };
    let work = || compare_groups(&scenario, &policies, &a.groups, a.first_seed, a.seeds);
    let members: usize = a.groups.iter().map(|g| g.members.len()).sum();
    let jobs = (policies.len() + members) * a.seeds as usize;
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

/// `--group`'s parser: `NAME=POLICY,POLICY,…`.
fn parse_group(argument: &str) -> Result<Group, String> {
    let (name, members) = argument
        .split_once('=')
        .filter(|(name, members)| !name.is_empty() && !members.is_empty())
        .ok_or_else(|| format!("expected NAME=POLICY,POLICY,… got {argument:?}"))?;
    let members = members
        .split(',')
        .map(parse_policy)
        .collect::<Result<Vec<_>, _>>()?;
    Ok(Group {
        name: name.to_owned(),
        members,
    })
}

/// The groups' aggregates, after the rows.
fn render_groups(c: &Comparison) -> String {
    if c.groups.is_empty() {
        return String::new();
    }
    let interval = |i: &ntnsim_experiment::aggregate::Interval| {
        format!("{:.3} [{:.3}, {:.3}]", i.estimate, i.low, i.high)
    };
    let mut out = format!(
        "groups (IQM over runs × seeds, stratified bootstrap 95 %; P = probability of a lower AoI):\n  {:<24} {:>5} {:>28} {:>28}\n",
        "group",
        "runs",
        "IQM [95 %]",
        format!("P(below {})", c.reference)
    );
    for g in &c.groups {
        out += &format!(
            "  {:<24} {:>5} {:>28} {:>28}\n",
            g.name,
            g.members.len(),
            interval(&g.iqm),
            interval(&g.improvement_over_reference)
        );
    }
    for p in &c.group_pairs {
        out += &format!(
            "  P({} below {}) = {}\n",
            p.better,
            p.than,
            interval(&p.probability)
        );
    }
    out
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
    out + &render_groups(c)
}
