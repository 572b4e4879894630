//! Issue #25's "silent or wrong" cases of the command line (17, 18, 19, 21, 22): what cannot
//! be used says what is wrong and exits 2 — never an OS error with exit 1, an empty chart with
//! exit 0, or a meaningless number; what is right is accepted (an empty folder) and files keep
//! the user's umask.

use std::fs;
use std::path::Path;

use crate::common::{ntnsim_in, scenario, scratch, stderr, train_tiny};

fn ntnsim(args: &[&str], dir: &Path) -> std::process::Output {
    ntnsim_in(args, dir, Some("1"))
}

fn bad_input(args: &[&str], dir: &Path, words: &str) {
    let o = ntnsim(args, dir);
    assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
    assert!(stderr(&o).contains(words), "{args:?}: {}", stderr(&o));
}

#[test]
fn a_merged_record_must_be_its_point() {
    // Case 17: merge accepted a record whose point.values were edited (only the index, the
    // digest and the seed were checked).
    let tmp = scratch();
    let dir = tmp.path();
    let s = scenario("smoke.ron");
    for i in ["0", "1"] {
        let o = ntnsim(
            &[
                "sweep",
                &s,
                "--shard",
                &format!("{i}/2"),
                "--out",
                &format!("s{i}"),
                "-q",
            ],
            dir,
        );
        assert!(o.status.success(), "{}", stderr(&o));
    }
    let record = dir.join("s0").join("runs").join("run-0000000.json");
    let text = fs::read_to_string(&record).unwrap();
    fs::write(&record, text.replacen("0.1", "0.15", 1)).unwrap();
    bad_input(
        &["merge", "s0", "s1", "--out", "m"],
        dir,
        "does not match this sweep's point",
    );
}

#[test]
fn inputs_that_cannot_be_used_are_refused_not_skipped() {
    // Case 18: `reproduce --learned/--trainings` that could not be used exited 0 with the
    // rows silently absent; `curves` of a garbage episodes.csv and `plot` of a foreign
    // slots.csv drew empty charts with exit 0.
    let tmp = scratch();
    let dir = tmp.path();
    bad_input(
        &[
            "reproduce",
            "--quick",
            "--out",
            "w",
            "--learned",
            "nowhere",
            "-q",
        ],
        dir,
        "nowhere/maddpg-s1-last: not a policy",
    );
    bad_input(
        &[
            "reproduce",
            "--quick",
            "--out",
            "w",
            "--trainings",
            "nowhere",
            "-q",
        ],
        dir,
        "holds none of the trainings",
    );
    // The defaults, absent where the command runs, are said on standard error; and (case 22)
    // the last line on standard output ends with its newline.
    let o = ntnsim(&["reproduce", "--quick", "--out", "w"], dir);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("warning: policies/full-action/maddpg-s1-last: no learned policy"),
        "{}",
        stderr(&o)
    );
    assert!(
        o.stdout.ends_with(b"\n"),
        "{}",
        String::from_utf8_lossy(&o.stdout)
    );
    fs::create_dir_all(dir.join("garbage")).unwrap();
    fs::write(dir.join("garbage").join("episodes.csv"), "episode,seed\n").unwrap();
    bad_input(
        &["curves", "garbage", "--out", "c"],
        dir,
        "garbage/episodes.csv",
    );
    assert!(
        ntnsim(&["run", &scenario("smoke.ron"), "--out", "r", "-q"], dir)
            .status
            .success()
    );
    fs::write(dir.join("r").join("slots.csv"), "a,b\n1,2\n").unwrap();
    bad_input(&["plot", "r"], dir, "not ntnsim's slots.csv");
}

#[test]
fn numbers_need_their_samples_and_print_as_numbers() {
    // Case 19: `compare --seeds 1` printed `± 0.000`; `bound` with no new tasks printed a
    // 308-digit number.
    let tmp = scratch();
    let dir = tmp.path();
    let s = scenario("smoke.ron");
    let o = ntnsim(&["compare", &s, "--seeds", "1"], dir);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let o = ntnsim(
        &["bound", &s, "--set", "world.tasks.generation_probability=0"],
        dir,
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(!text.contains("0000000000"), "{text}");
}

#[test]
fn output_paths_that_cannot_be_a_folder_say_why() {
    // Case 21: `plot` of a folder that is not a result folder, `--out f/sub` with f a file, a
    // dangling symbolic link as --out, `curves` onto a folder named chart.png and
    // `reproduce --out` a file were OS errors with exit 1; `sweep --shard 1/2` into shard 0's
    // folder ran all of shard 1 and then failed; an empty folder made beforehand was refused
    // even with --force.
    let tmp = scratch();
    let dir = tmp.path();
    let s = scenario("smoke.ron");
    fs::create_dir_all(dir.join("mine")).unwrap();
    fs::write(dir.join("mine").join("a.txt"), "x").unwrap();
    bad_input(&["plot", "mine"], dir, "not a run folder ntnsim wrote");
    fs::write(dir.join("f"), "a file").unwrap();
    bad_input(&["run", &s, "--out", "f/sub", "-q"], dir, "f is a file");
    std::os::unix::fs::symlink(dir.join("gone"), dir.join("dangling")).unwrap();
    bad_input(
        &["run", &s, "--out", "dangling", "-q"],
        dir,
        "symbolic link",
    );
    fs::create_dir_all(dir.join("chart.png")).unwrap();
    let trained = train_tiny(
        dir,
        &["--episodes", "1", "--eval-episodes", "1", "--out", "t"],
    );
    assert!(trained.status.success(), "{}", stderr(&trained));
    bad_input(
        &["curves", "t", "--out", "chart"],
        dir,
        "is a folder, not a chart",
    );
    bad_input(
        &["reproduce", "--quick", "--out", "f", "-q"],
        dir,
        "is a file",
    );
    let o = ntnsim(&["sweep", &s, "--shard", "0/2", "--out", "sh", "-q"], dir);
    assert!(o.status.success(), "{}", stderr(&o));
    let before: Vec<_> = fs::read_dir(dir.join("sh").join("runs")).unwrap().collect();
    bad_input(
        &["sweep", &s, "--shard", "1/2", "--out", "sh", "-q"],
        dir,
        "of another shard",
    );
    let after: Vec<_> = fs::read_dir(dir.join("sh").join("runs")).unwrap().collect();
    assert_eq!(before.len(), after.len(), "a refused shard ran anyway");
    for force in [false, true] {
        let empty = dir.join(format!("empty-{force}"));
        fs::create_dir_all(&empty).unwrap();
        let mut args = vec!["run", s.as_str(), "--out", empty.to_str().unwrap(), "-q"];
        if force {
            args.push("--force");
        }
        let o = ntnsim(&args, dir);
        assert!(o.status.success(), "{}", stderr(&o));
        assert!(empty.join("summary.json").is_file());
    }
}

#[test]
fn files_keep_the_umask() {
    // Case 22: `write_atomic` forced 0644 over the user's umask (summary.json 0644 while
    // slots.csv was 0600 under `umask 077`).
    use std::os::unix::fs::PermissionsExt;
    let tmp = scratch();
    let dir = tmp.path();
    let bin = env!("CARGO_BIN_EXE_ntnsim");
    let script = format!(
        "umask 077 && {bin} run {} --out r -q",
        scenario("smoke.ron")
    );
    let o = std::process::Command::new("sh")
        .args(["-c", &script])
        .current_dir(dir)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    for file in ["summary.json", "slots.csv", "scenario.ron", "aoi.png"] {
        let mode = fs::metadata(dir.join("r").join(file))
            .unwrap()
            .permissions()
            .mode()
            & 0o777;
        assert_eq!(mode, 0o600, "{file}: {mode:o}");
    }
    // The newline of `reproduce`'s last line is checked by
    // `inputs_that_cannot_be_used_are_refused_not_skipped`, which runs it anyway.
}

#[test]
fn a_trace_streams_to_disk_whatever_its_limit() {
    // Case 8: `record.trace_limit` 2⁶⁴−1 held the whole trace in memory (exit 134 under
    // `ulimit -v 2G`). The trace streams to trace.jsonl slot by slot: any limit is the disk's.
    let tmp = scratch();
    let dir = tmp.path();
    let o = ntnsim(
        &[
            "run",
            &scenario("smoke.ron"),
            "--set",
            "record.trace=true",
            "--set",
            "record.trace_limit=18446744073709551615",
            "--out",
            "r",
            "-q",
        ],
        dir,
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let trace = fs::read_to_string(dir.join("r").join("trace.jsonl")).unwrap();
    let lines: Vec<&str> = trace.lines().collect();
    assert!(lines.len() > 100, "{} events", lines.len());
    assert!(lines.iter().all(|l| l.starts_with('{') && l.ends_with('}')));
    assert!(!stderr(&o).contains("not recorded"), "nothing was cut");
}

#[test]
fn the_scaling_study_refuses_a_point_given_twice() {
    // Case 15: `bench scale --users 10,10` measured the point twice and drew it on itself.
    let tmp = scratch();
    bad_input(
        &["bench", "scale", "--users", "10,10", "--out", "s"],
        tmp.path(),
        "--users: 10 is given twice",
    );
}
