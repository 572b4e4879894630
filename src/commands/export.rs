//! `ntnsim export`: a checkpoint's actors alone, a policy to run or ship.

use std::path::PathBuf;

use clap::Args;
use ntnsim_agents::learned::checkpoint;
use ntnsim_experiment::output::{mark, refuse_existing};

use super::{Failure, bad, blamed, failed, say};

#[derive(Args, Debug)]
pub(crate) struct ExportArgs {
    /// A full checkpoint folder (final/, best/ or checkpoints/episode-N/).
    checkpoint: PathBuf,
    /// The policy folder to write.
    #[arg(long)]
    out: PathBuf,
    /// Replace an existing folder.
    #[arg(long)]
    force: bool,
}

pub(crate) fn execute(a: ExportArgs, quiet: bool) -> Result<(), Failure> {
    refuse_existing(&a.out, a.force).map_err(blamed)?;
    let loaded = checkpoint::load(&a.checkpoint).map_err(blamed)?;
    if loaded.meta.actors_only {
        return Err(bad(format!(
            "{}: is already a policy (its actors alone): nothing to export; copy the folder",
            a.checkpoint.display()
        )));
    }
    let m = loaded.trainer().map_err(blamed)?;
    let meta = &loaded.meta;
    let (digest, episode, seed) = (&meta.scenario_digest, meta.episode, meta.seed);
    let actors = checkpoint::Contents::Actors;
    checkpoint::save_contents(&a.out, &m, digest, episode, seed, actors).map_err(failed)?;
    mark(&a.out).map_err(blamed)?;
    let (from, to) = (a.checkpoint.display(), a.out.display());
    say(
        quiet,
        format!("policy of {from} (episode {episode}) in {to}\n"),
    );
    Ok(())
}
