//! `ntnsim merge`: shard folders of one sweep joined into one folder.

use std::path::PathBuf;

use clap::Args;

use super::{Failure, blamed, say};

#[derive(Args, Debug)]
pub(crate) struct MergeArgs {
    /// The shard folders.
    #[arg(required = true)]
    shards: Vec<PathBuf>,
    /// The merged folder.
    #[arg(long)]
    out: PathBuf,
    /// Replace an existing folder.
    #[arg(long)]
    force: bool,
}

pub(crate) fn execute(a: MergeArgs, quiet: bool) -> Result<(), Failure> {
    let total = ntnsim_experiment::sweep::merge(&a.shards, &a.out, a.force).map_err(blamed)?;
    let (n, out) = (a.shards.len(), a.out.display());
    say(
        quiet,
        format!("merged {total} runs from {n} shards into {out}/\n"),
    );
    Ok(())
}
