//! Issue #25's data-loss cases (1–5), one regression test each: a folder ntnsim did not
//! write, or files a user added, are never removed or written into, and every result folder's
//! manifest lists exactly what ntnsim wrote.

use std::fs;
use std::path::Path;

use crate::common::{ntnsim_in, scenario, scratch, stderr, train_tiny};

fn ntnsim(args: &[&str], dir: &Path) -> std::process::Output {
    ntnsim_in(args, dir, Some("1"))
}

fn train(dir: &Path, args: &[&str]) -> std::process::Output {
    let mut all = vec!["--eval-episodes", "1"];
    all.extend(args);
    train_tiny(dir, &all)
}

fn thesis(dir: &Path) -> std::path::PathBuf {
    fs::create_dir_all(dir.join("proj")).unwrap();
    let file = dir.join("proj").join("thesis.tex");
    fs::write(&file, "years of work").unwrap();
    file
}

#[test]
fn resuming_never_writes_into_a_folder_ntnsim_did_not_write() {
    // Case 1: `train --resume` skipped every check of --out: it wrote into the user's folder
    // and marked it, so a later `--force` deleted the thesis; `--out .` marked the working
    // folder.
    let tmp = scratch();
    let dir = tmp.path();
    let o = train(dir, &["--episodes", "1", "--out", "tr"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let file = thesis(dir);
    for out in ["proj", "."] {
        let o = train(
            dir,
            &["--episodes", "2", "--resume", "tr/final", "--out", out],
        );
        assert_eq!(o.status.code(), Some(2), "--out {out}: {}", stderr(&o));
    }
    assert_eq!(fs::read_to_string(&file).unwrap(), "years of work");
    assert!(
        !dir.join("proj").join(".ntnsim").exists(),
        "the folder was marked"
    );
    assert!(
        !dir.join(".ntnsim").exists(),
        "the working folder was marked"
    );
}

#[test]
fn a_report_never_replaces_another_folder_ntnsim_wrote() {
    // Case 2: `reproduce --report DIR` replaced a run's folder (or a training's, or one of its
    // own sweeps) without --force.
    let tmp = scratch();
    let dir = tmp.path();
    assert!(
        ntnsim(
            &["run", &scenario("smoke.ron"), "--out", "myrun", "-q"],
            dir
        )
        .status
        .success()
    );
    let o = ntnsim(
        &[
            "reproduce",
            "--quick",
            "--out",
            "w",
            "--report",
            "myrun",
            "-q",
        ],
        dir,
    );
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("not a report"), "{}", stderr(&o));
    assert!(
        dir.join("myrun").join("summary.json").is_file(),
        "the run was replaced"
    );
}

#[test]
fn a_staging_folder_of_the_same_name_ntnsim_did_not_write_is_kept() {
    // Case 3: `StagedFolder::new` removed an existing `.NAME.tmp-PID` without asking whose it
    // was. The library is called from this test's process, so the staging name is its own.
    use ntnsim_experiment::output::{FolderKind, StagedFolder};
    let tmp = scratch();
    let target = tmp.path().join("r");
    let staging = tmp.path().join(format!(".r.tmp-{}", std::process::id()));
    fs::create_dir_all(&staging).unwrap();
    fs::write(staging.join("mine.txt"), "mine").unwrap();
    let refused = StagedFolder::new(&target, false, FolderKind::Run);
    assert!(refused.is_err(), "a foreign staging folder was taken over");
    assert_eq!(
        fs::read_to_string(staging.join("mine.txt")).unwrap(),
        "mine"
    );
}

#[test]
fn charts_replace_a_link_and_never_write_through_it() {
    // Case 4: plots bypassed the atomic write: `curves --out chart --force` over a symbolic
    // link `chart.png → real.txt` overwrote real.txt.
    let tmp = scratch();
    let dir = tmp.path();
    assert!(
        train(dir, &["--episodes", "1", "--out", "tr"])
            .status
            .success()
    );
    fs::write(dir.join("real.txt"), "precious").unwrap();
    std::os::unix::fs::symlink(dir.join("real.txt"), dir.join("chart.png")).unwrap();
    let o = ntnsim(&["curves", "tr", "--out", "chart", "--force", "-q"], dir);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(
        fs::read_to_string(dir.join("real.txt")).unwrap(),
        "precious"
    );
    let meta = fs::symlink_metadata(dir.join("chart.png")).unwrap();
    assert!(meta.is_file(), "the chart is a file of its own now");
    assert!(
        fs::read(dir.join("chart.png"))
            .unwrap()
            .starts_with(b"\x89PNG")
    );
}

#[test]
fn force_removes_exactly_what_the_manifest_lists() {
    // Case 5: the marker was the only protection: files a user added inside a result folder
    // went with it, and a hand-placed `.ntnsim` (or a link so named) let --force delete a
    // whole folder. The manifest lists what ntnsim wrote; --force refuses, naming them, when
    // anything else is there.
    let tmp = scratch();
    let dir = tmp.path();
    let s = scenario("smoke.ron");
    assert!(
        ntnsim(&["run", &s, "--out", "r", "-q"], dir)
            .status
            .success()
    );
    let manifest = fs::read_to_string(dir.join("r").join(".ntnsim")).unwrap();
    for file in [
        "summary.json",
        "slots.csv",
        "scenario.ron",
        "aoi.png",
        "trajectories.svg",
    ] {
        assert!(manifest.contains(file), "{file} is not listed: {manifest}");
    }
    fs::write(dir.join("r").join("notes.md"), "my notes").unwrap();
    let o = ntnsim(&["run", &s, "--out", "r", "--force", "-q"], dir);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("notes.md"),
        "the refusal names the file: {}",
        stderr(&o)
    );
    assert_eq!(
        fs::read_to_string(dir.join("r").join("notes.md")).unwrap(),
        "my notes"
    );
    // Taken away, the folder is ntnsim's again and --force replaces it.
    fs::remove_file(dir.join("r").join("notes.md")).unwrap();
    assert!(
        ntnsim(&["run", &s, "--out", "r", "--force", "-q"], dir)
            .status
            .success()
    );
    // A hand-placed marker, or a link named so, makes nothing ntnsim's.
    let file = thesis(dir);
    fs::write(
        dir.join("proj").join(".ntnsim"),
        "This folder was written by ntnsim",
    )
    .unwrap();
    let o = ntnsim(&["run", &s, "--out", "proj", "--force", "-q"], dir);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    fs::remove_file(dir.join("proj").join(".ntnsim")).unwrap();
    std::os::unix::fs::symlink(
        dir.join("r").join(".ntnsim"),
        dir.join("proj").join(".ntnsim"),
    )
    .unwrap();
    let o = ntnsim(&["run", &s, "--out", "proj", "--force", "-q"], dir);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert_eq!(fs::read_to_string(&file).unwrap(), "years of work");
}

#[test]
fn a_sweep_and_a_training_list_what_they_write_as_they_go() {
    // Case 5, for the folders written over time: a sweep's and a training's manifests cover
    // every file they hold at the end (so --force can replace them), and a user's file in
    // one is refused by name.
    let tmp = scratch();
    let dir = tmp.path();
    let s = scenario("smoke.ron");
    assert!(
        ntnsim(&["sweep", &s, "--out", "s", "-q"], dir)
            .status
            .success()
    );
    assert!(
        ntnsim(&["sweep", &s, "--out", "s", "--force", "-q"], dir)
            .status
            .success()
    );
    let o = train(
        dir,
        &[
            "--episodes",
            "2",
            "--checkpoint-every",
            "1",
            "--select-every",
            "1",
            "--out",
            "t",
        ],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    fs::write(dir.join("t").join("checkpoints").join("mine.txt"), "x").unwrap();
    let o = train(dir, &["--episodes", "2", "--out", "t", "--force"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("checkpoints/mine.txt"),
        "{}",
        stderr(&o)
    );
    fs::remove_file(dir.join("t").join("checkpoints").join("mine.txt")).unwrap();
    let o = train(dir, &["--episodes", "2", "--out", "t", "--force"]);
    assert!(o.status.success(), "{}", stderr(&o));
}
