//! `ntnsim suite`: every policy against every classical scheduler and the bound, in every
//! regime of a suite file, on paired held-out seeds; one table.

use ntnsim_experiment::threads::MAX_THREADS;
use std::path::PathBuf;

use clap::Args;
use ntnsim_agents::PolicySpec;
use ntnsim_engine::SeedPlan;
use ntnsim_experiment::suite::Suite;
use ntnsim_experiment::suite::table::{RegimeResult, SuiteTable, run_suite};

use super::{Failure, blamed, parse_policy, print_json, say};

#[derive(Args, Debug)]
pub(crate) struct SuiteArgs {
    /// The suite file (RON): named regimes, each a scenario with overrides.
    suite: PathBuf,
    /// A policy to hold against the classical schedulers (repeat the flag): a learned index
    /// (generalist), a checkpoint folder, a shipped policy, or a built-in.
    #[arg(long = "policy", value_parser = parse_policy)]
    policies: Vec<PolicySpec>,
    /// Paired seeds per regime (at least 2).
    #[arg(long, default_value_t = 100, value_parser = clap::value_parser!(u64).range(2..=100_000))]
    seeds: u64,
    /// The first seed index (default 2^42: a range no training or validation plays).
    #[arg(long, default_value_t = SeedPlan::COMPARISON_FIRST)]
    first_seed: u64,
    /// Only these regimes (repeat the flag; default: every one).
    #[arg(long = "regime")]
    regimes: Vec<String>,
    /// Worker threads (default: all cores); the result does not depend on it.
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..=MAX_THREADS as u64))]
    threads: Option<u64>,
    /// Print JSON instead of text.
    #[arg(long)]
    json: bool,
    /// Print the table as Markdown (for docs).
    #[arg(long, conflicts_with = "json")]
    markdown: bool,
}

pub(crate) fn execute(a: SuiteArgs, quiet: bool) -> Result<(), Failure> {
    let mut suite =
        Suite::load(&a.suite, ntnsim_experiment::memory::limit_bytes()).map_err(blamed)?;
    if !a.regimes.is_empty() {
        let names: Vec<String> = suite.regimes.iter().map(|r| r.name.clone()).collect();
        if let Some(missing) = a.regimes.iter().find(|r| !names.contains(r)) {
            return Err(super::bad(format!(
                "{}: no regime {missing:?} (regimes: {})",
                a.suite.display(),
                names.join(", ")
            )));
        }
        suite.regimes.retain(|r| a.regimes.contains(&r.name));
    }
    let streaming = !a.json && !a.markdown && !quiet;
    let work = || {
        run_suite(&suite, &a.policies, a.first_seed, a.seeds, |_, r| {
            if streaming {
                print!("{}", render_regime(r));
            }
        })
    };
    let table = ntnsim_experiment::threads::install(a.threads.map(|n| n as usize), work)
        .map_err(blamed)?
        .map_err(blamed)?;
    if a.json {
        return print_json(&table);
    }
    if a.markdown {
        say(quiet, table.markdown());
        return Ok(());
    }
    say(quiet, summary(&table));
    Ok(())
}

/// One regime's lines: the classical schedulers' means, the best, each policy against it.
fn render_regime(r: &RegimeResult) -> String {
    let n = r.policies.len() - r.versus_best.len();
    let classical: Vec<String> = r.policies[..n]
        .iter()
        .map(|p| format!("{} {:.2}", p.policy, p.mean_slot_aoi))
        .collect();
    let mut out = format!(
        "{}{}: {}; bound {:.2}\n",
        r.regime,
        if r.trained { "" } else { " (held out)" },
        classical.join(", "),
        r.bound
    );
    for (v, p) in r.versus_best.iter().zip(&r.policies[n..]) {
        out += &format!(
            "  {:<28} {:>8.2}  vs {} {:+.3} ± {:.3} ({:+.1} %)  {}\n",
            v.policy,
            p.mean_slot_aoi,
            r.best_classical,
            v.difference,
            v.difference_std_error,
            v.difference_percent,
            v.verdict.name()
        );
    }
    out
}

/// The count of verdicts per policy.
fn summary(t: &SuiteTable) -> String {
    let Some(first) = t.regimes.first() else {
        return String::new();
    };
    let mut out = format!(
        "{}: {} regimes, {} paired seeds each (indices {}..{})\n",
        t.suite,
        t.regimes.len(),
        t.seeds,
        t.first_seed,
        u128::from(t.first_seed) + u128::from(t.seeds)
    );
    for (i, v) in first.versus_best.iter().enumerate() {
        let count = |name: &str| {
            t.regimes
                .iter()
                .filter(|r| r.versus_best[i].verdict.name() == name)
                .count()
        };
        out += &format!(
            "  {}: below the best classical in {}, level in {}, above in {}\n",
            v.policy,
            count("below"),
            count("level"),
            count("above")
        );
    }
    out
}
