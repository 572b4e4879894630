//! Issue #25's crash-recovery cases (10–13): a sweep and a training killed at every durable
//! write (`NTNSIM_FAULT_AFTER_WRITES=k` aborts the process right after its `k`-th write or
//! rename, as a `kill -9` would) are resumed by the next run to the same bytes as an
//! uninterrupted one; a resume takes nothing from another training or from an abandoned
//! timeline; stale temporaries are cleaned.

use std::collections::BTreeMap;
use std::fs;
use std::path::{Path, PathBuf};
use std::process::Output;

use crate::common::{scenario, scratch, stderr};

fn ntnsim(args: &[&str], dir: &Path, fault_after: Option<usize>) -> Output {
    let mut cmd = assert_cmd::Command::new(env!("CARGO_BIN_EXE_ntnsim"));
    cmd.args(args)
        .current_dir(dir)
        .env("RAYON_NUM_THREADS", "1");
    if let Some(k) = fault_after {
        cmd.env("NTNSIM_FAULT_AFTER_WRITES", k.to_string());
    }
    cmd.output().expect("the binary runs")
}

/// Every file below `folder` (relative path → bytes), temporaries and staging folders aside.
fn files(folder: &Path) -> BTreeMap<PathBuf, Vec<u8>> {
    let mut out = BTreeMap::new();
    let mut stack = vec![folder.to_owned()];
    while let Some(dir) = stack.pop() {
        for entry in fs::read_dir(&dir).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                stack.push(path);
            } else {
                out.insert(
                    path.strip_prefix(folder).unwrap().to_owned(),
                    fs::read(&path).unwrap(),
                );
            }
        }
    }
    out
}

/// The tiny search training of these tests (a search resumes bit for bit).
fn train_args<'a>(s: &'a str, out: &'a str, resume: Option<&'a str>) -> Vec<&'a str> {
    let mut args = vec![
        "train",
        s,
        "-q",
        "--algo",
        "search",
        "--episodes",
        "3",
        "--checkpoint-every",
        "1",
        "--eval-episodes",
        "1",
        "--select-every",
        "1",
        "--select-episodes",
        "1",
        "--out",
        out,
        "--set",
        "world.horizon_slots=4",
        "--set",
        "world.users.count=3",
        "--set",
        r#"learn.architecture={"Shared":{"hidden":4}}"#,
        "--set",
        "learn.decoding=Ranked",
        "--set",
        "learn.search.population=2",
        "--set",
        "learn.search.episodes=1",
    ];
    if let Some(r) = resume {
        args.extend(["--resume", r]);
    }
    args
}

/// The latest checkpoint a killed training left, if any loads.
fn latest_checkpoint(out: &Path) -> Option<String> {
    let mut names: Vec<String> = fs::read_dir(out.join("checkpoints"))
        .ok()?
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with("episode-"))
        .collect();
    names.sort();
    names
        .into_iter()
        .rev()
        .map(|n| out.join("checkpoints").join(n))
        .find(|p| ntnsim_agents::learned::checkpoint::load(p).is_ok())
        .map(|p| p.display().to_string())
}

#[test]
fn a_sweep_killed_at_any_write_resumes_to_the_same_bytes() {
    // Case 10: a kill between the folder's marker and its sweep.ron left a folder every
    // resume refused ("not a sweep folder"). Killed at each of its durable writes in turn,
    // the sweep is finished by the same command run again, to the uninterrupted bytes.
    let tmp = scratch();
    let dir = tmp.path();
    let s = scenario("smoke.ron");
    let whole = ntnsim(&["sweep", &s, "--out", "whole", "-q"], dir, None);
    assert!(whole.status.success(), "{}", stderr(&whole));
    let expected = files(&dir.join("whole"));
    let mut k = 1;
    loop {
        let out = format!("k{k}");
        let killed = ntnsim(&["sweep", &s, "--out", &out, "-q"], dir, Some(k));
        let resumed = ntnsim(&["sweep", &s, "--out", &out, "-q"], dir, None);
        assert!(
            resumed.status.success(),
            "killed at write {k}: {}",
            stderr(&resumed)
        );
        assert_eq!(files(&dir.join(&out)), expected, "killed at write {k}");
        if killed.status.success() {
            break; // k is past the sweep's last write: every write was a kill point
        }
        k += 1;
    }
    assert!(
        k > 8,
        "only {k} writes: the sweep was not killed at every step"
    );
}

#[test]
fn a_training_killed_at_any_write_resumes_to_the_same_bytes() {
    // Cases 10 and 11: a kill before the training folder's marker left a folder even --force
    // refused; a re-save of final/ cut short left one episode's weights under another's
    // metadata, and resume took it. Killed at each durable write, the training resumes from
    // its latest checkpoint that loads (none: starts again with --force) to the
    // uninterrupted bytes.
    let tmp = scratch();
    let dir = tmp.path();
    let s = scenario("train_small.ron");
    let whole = ntnsim(&train_args(&s, "whole", None), dir, None);
    assert!(whole.status.success(), "{}", stderr(&whole));
    let expected = files(&dir.join("whole"));
    let mut k = 1;
    loop {
        let out = format!("k{k}");
        let killed = ntnsim(&train_args(&s, &out, None), dir, Some(k));
        if killed.status.success() {
            break;
        }
        let resumed = match latest_checkpoint(&dir.join(&out)) {
            Some(c) => ntnsim(&train_args(&s, &out, Some(&c)), dir, None),
            None => {
                let mut args = train_args(&s, &out, None);
                args.push("--force");
                ntnsim(&args, dir, None)
            }
        };
        assert!(
            resumed.status.success(),
            "killed at write {k}: {}",
            stderr(&resumed)
        );
        assert_eq!(files(&dir.join(&out)), expected, "killed at write {k}");
        k += 1;
    }
    assert!(
        k > 10,
        "only {k} writes: the training was not killed at every step"
    );
}

#[test]
fn a_resume_takes_nothing_from_another_training_or_an_abandoned_timeline() {
    // Case 12: `--resume A/final --out B` appended A's episodes to B's episodes.csv; resuming
    // from checkpoints/episode-00001 kept a best/, policy/ and evaluation.json of the
    // abandoned episodes 2 and 3.
    let tmp = scratch();
    let dir = tmp.path();
    let s = scenario("train_small.ron");
    for out in ["a", "b"] {
        assert!(
            ntnsim(&train_args(&s, out, None), dir, None)
                .status
                .success()
        );
    }
    let before = fs::read(dir.join("b").join("episodes.csv")).unwrap();
    let mut args = train_args(&s, "b", Some("a/final"));
    args[6] = "5";
    let o = ntnsim(&args, dir, None);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("not a checkpoint of the training in b"),
        "{}",
        stderr(&o)
    );
    assert_eq!(
        fs::read(dir.join("b").join("episodes.csv")).unwrap(),
        before
    );
    // From episode 1 of a: the later checkpoints go, and the episodes after it are played again.
    let o = ntnsim(
        &train_args(&s, "a", Some("a/checkpoints/episode-00001")),
        dir,
        None,
    );
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(
        files(&dir.join("a")),
        files(&dir.join("b")),
        "the resumed timeline is the whole one"
    );
}

#[test]
fn stale_temporaries_are_cleaned_by_the_next_run() {
    // Case 13: temporaries of a killed process (`.NAME.PID.XXXXXX.tmp`) stayed until a run
    // used the same --out, staging folders even then. The next sweep in the folder removes
    // them (their process is gone); a file of the same shape of a live process stays.
    let tmp = scratch();
    let dir = tmp.path();
    let s = scenario("smoke.ron");
    assert!(
        ntnsim(&["sweep", &s, "--out", "s", "-q"], dir, None)
            .status
            .success()
    );
    let runs = dir.join("s").join("runs");
    let stale = runs.join(".run-0000001.json.999999999.aBcDeF.tmp");
    fs::write(&stale, "half").unwrap();
    let live = runs.join(format!(
        ".run-0000001.json.{}.aBcDeF.tmp",
        std::process::id()
    ));
    fs::write(&live, "being written").unwrap();
    let o = ntnsim(&["sweep", &s, "--out", "s", "-q"], dir, None);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(!stale.exists(), "a dead process's temporary stayed");
    assert!(live.exists(), "a live process's temporary was removed");
}
