//! `ntnsim check`: a scenario validated and printed whole, every default filled in.

use clap::Args;

use super::{Failure, ScenarioArgs};

#[derive(Args, Debug)]
pub(crate) struct CheckArgs {
    #[command(flatten)]
    scenario: ScenarioArgs,
}

pub(crate) fn execute(a: CheckArgs) -> Result<(), Failure> {
    print!("{}", a.scenario.load()?.to_ron());
    Ok(())
}
