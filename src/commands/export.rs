//! `ntnsim export`: a checkpoint's actors alone, a policy to run or ship.

use std::path::PathBuf;

use clap::Args;
use ntnsim_agents::learned::checkpoint;
use ntnsim_experiment::output::{FolderKind, StagedFolder};

use super::{Failure, bad, blamed, say};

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
    let mut staged = StagedFolder::new(&a.out, a.force, FolderKind::Policy).map_err(blamed)?;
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
    for file in [checkpoint::META_FILE, checkpoint::WEIGHTS_FILE] {
        staged.file(file).map_err(blamed)?;
    }
    checkpoint::save_contents(staged.dir(), &m, digest, episode, seed, actors).map_err(blamed)?;
    staged.commit().map_err(blamed)?;
    let (from, to) = (a.checkpoint.display(), a.out.display());
    say(
        quiet,
        format!("policy of {from} (episode {episode}) in {to}\n"),
    );
    Ok(())
}
