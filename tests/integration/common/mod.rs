//! What the command-line tests share: the binary run as a user runs it (through `assert_cmd`),
//! scratch folders that remove themselves (`tempfile::TempDir`), and the shipped files.

#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::Output;

/// The repository root, where `scenarios/` and `policies/` are.
pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// Runs `ntnsim args` in `dir`, with `RAYON_NUM_THREADS=threads` where given.
pub fn ntnsim_in(args: &[&str], dir: &Path, threads: Option<&str>) -> Output {
    let mut cmd = assert_cmd::Command::new(env!("CARGO_BIN_EXE_ntnsim"));
    cmd.args(args).current_dir(dir);
    if let Some(threads) = threads {
        cmd.env("RAYON_NUM_THREADS", threads);
    }
    cmd.output().expect("the binary runs")
}

/// A fresh, empty folder, removed when the test ends.
pub fn scratch() -> tempfile::TempDir {
    tempfile::TempDir::new().expect("a temporary folder")
}

/// The standard error, as text.
pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// A shipped scenario's path.
pub fn scenario(name: &str) -> String {
    root().join("scenarios").join(name).display().to_string()
}

/// A training small enough for a test: 3 users, 4-slot episodes, 8-unit networks.
pub const TINY: [&str; 12] = [
    "--set",
    "world.horizon_slots=4",
    "--set",
    "world.users.count=3",
    "--set",
    "learn.actor_hidden=[8]",
    "--set",
    "learn.critic_hidden=[8]",
    "--set",
    "learn.warmup=4",
    "--set",
    "learn.batch=4",
];

/// `ntnsim train train_small.ron TINY args… -q` in `dir`, on one thread.
pub fn train_tiny(dir: &Path, args: &[&str]) -> Output {
    let t = scenario("train_small.ron");
    let mut all = vec!["train", t.as_str(), "-q"];
    all.extend(TINY);
    all.extend(args);
    ntnsim_in(&all, dir, Some("1"))
}
