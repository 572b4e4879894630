//! `ntnsim bound`: the lower bound on the mean slot AoI no policy beats, and what it rests on.

use clap::Args;
use ntnsim_models::bound::AoiBound;

use super::{Failure, ScenarioArgs, print_json};

#[derive(Args, Debug)]
pub(crate) struct BoundArgs {
    #[command(flatten)]
    scenario: ScenarioArgs,
    /// Print JSON instead of text.
    #[arg(long)]
    json: bool,
}

pub(crate) fn execute(a: BoundArgs) -> Result<(), Failure> {
    let scenario = a.scenario.load()?;
    let b = ntnsim_experiment::compare::bound(&scenario);
    if a.json {
        return print_json(&b);
    }
    print!("{}", render(&scenario.name, &b));
    Ok(())
}

/// The bound of a scenario and what it rests on.
fn render(name: &str, b: &AoiBound) -> String {
    let mut out = format!("{name}: no policy's mean slot AoI is below these, on any seed\n");
    out += &format!(
        "  episode (its tasks, then done)  {} slots (at an episode of {} slots)\n",
        slots(b.episode_mean_slot_aoi),
        b.episode_slots
    );
    out += &format!(
        "  long run (tasks forever)        {} slots\n",
        slots(b.long_run_mean_slot_aoi)
    );
    out += &format!(
        "  from: {} completions a slot (every CPU pooled, the HAP's capped by what the \
         backhaul brings), an age of at least {} slots after a completion, every task done in no fewer than {} slots (docs/bound.md)\n",
        slots(b.completions_per_slot),
        b.min_age_after_completion_slots,
        b.min_episode_slots
    );
    out
}

/// A number of the bound: three decimals, or scientific past 10⁶ (a world whose tasks never
/// come has a bound of 10³⁰⁸, not 309 digits).
fn slots(v: f64) -> String {
    if v.is_finite() && v.abs() < 1e6 {
        format!("{v:.3}")
    } else {
        format!("{v:.3e}")
    }
}
