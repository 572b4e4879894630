//! Issue #12's cases, one regression test each: what a careful but hostile user found.
//! Every one failed before its fix (the case number is in the test's comment).

use std::fs;

use crate::common::{ntnsim_in, scenario, scratch, stderr, train_tiny};

fn ntnsim(args: &[&str], dir: &std::path::Path) -> std::process::Output {
    ntnsim_in(args, dir, None)
}

/// A project folder with a file of the user's in it.
fn project(dir: &std::path::Path) {
    fs::create_dir_all(dir.join("proj")).unwrap();
    fs::write(dir.join("proj").join("thesis.tex"), "years of work").unwrap();
}

fn kept(dir: &std::path::Path) {
    assert_eq!(
        fs::read_to_string(dir.join("proj").join("thesis.tex")).unwrap(),
        "years of work",
        "the user's file was touched"
    );
}

#[test]
fn force_never_deletes_what_ntnsim_did_not_write() {
    // Case 1: `--force` emptied the working folder (`--out .`), its parent (`name=..`), all of
    // results/ (`name=`) or any folder it was pointed at.
    let tmp = scratch();
    let work = tmp.path().join("work");
    fs::create_dir_all(&work).unwrap();
    project(&work);
    let s = scenario("smoke.ron");
    for args in [
        vec!["run", s.as_str(), "--out", ".", "--force", "-q"],
        vec!["run", s.as_str(), "--out", "..", "--force", "-q"],
        vec!["run", s.as_str(), "--out", "proj", "--force", "-q"],
        vec!["sweep", s.as_str(), "--out", "proj", "--force", "-q"],
        vec!["run", s.as_str(), "--set", "name=..", "--force", "-q"],
        vec!["run", s.as_str(), "--set", "name=", "--force", "-q"],
        vec![
            "run",
            s.as_str(),
            "--out",
            "proj/thesis.tex",
            "--force",
            "-q",
        ],
    ] {
        let o = ntnsim(&args, &work);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        kept(&work);
    }
    let e = stderr(&ntnsim(
        &["run", &s, "--out", "proj", "--force", "-q"],
        &work,
    ));
    assert!(e.contains("proj: was not written by ntnsim"), "{e}");
    // A folder ntnsim wrote is replaced, and marked again.
    assert!(
        ntnsim(&["run", &s, "--out", "r", "-q"], &work)
            .status
            .success()
    );
    let o = ntnsim(&["run", &s, "--out", "r", "--force", "-q"], &work);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(work.join("r").join(".ntnsim").is_file());
    // merge and export agree.
    let o = ntnsim(&["merge", "r", "--out", "proj", "--force"], &work);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    kept(&work);
}

#[test]
fn check_refuses_what_a_run_of_the_sweep_would() {
    // Case 9: a sweep value `world.users.count = 0` passed `check` and failed at run time.
    let tmp = scratch();
    let o = ntnsim(
        &[
            "check",
            &scenario("smoke.ron"),
            "--set",
            r#"sweep.axes=[{"path": "world.users.count", "values": [3, 0]}]"#,
        ],
        tmp.path(),
    );
    assert_eq!(o.status.code(), Some(2));
    let e = stderr(&o);
    assert!(
        e.contains("sweep.axes[0].values[1]: world.users.count: must be at least 1"),
        "{e}"
    );
    // Case 12: the same path swept twice.
    let o = ntnsim(
        &[
            "check",
            &scenario("smoke.ron"),
            "--set",
            r#"sweep.axes=[{"path": "world.users.count", "values": [2]}, {"path": "world.users.count", "values": [3]}]"#,
        ],
        tmp.path(),
    );
    assert!(stderr(&o).contains("is swept twice"), "{}", stderr(&o));
}

#[test]
fn validation_is_linear_and_files_are_bounded() {
    // Case 7: 20 000 axis values took 17 s to check (the sweep was copied for every value);
    // `check /dev/zero` read without limit.
    let tmp = scratch();
    let values: Vec<String> = (0..20_000)
        .map(|i| format!("{}", 0.1 + i as f64 * 1e-6))
        .collect();
    let text = format!(
        "(name: \"big\", sweep: Some((axes: [(path: \"world.users.max_power_w\", values: [{}])])))",
        values.join(",")
    );
    fs::write(tmp.path().join("big.ron"), text).unwrap();
    let o = ntnsim(&["check", "big.ron"], tmp.path());
    assert!(o.status.success(), "{}", stderr(&o));
    let big = vec![b' '; 17 << 20];
    fs::write(tmp.path().join("huge.ron"), big).unwrap();
    let o = ntnsim(&["check", "huge.ron"], tmp.path());
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("larger than 16 MiB"), "{}", stderr(&o));
}

#[test]
fn nested_fields_default_as_promised() {
    // Case 10: `csi: (sigma_e: 0.3)` failed with "missing field outage_probability"; the same
    // for Cpu, Area, BackhaulLink, UavKinematics, ChannelConfig. A CPU's missing field takes
    // its own context's default: the HAP's 500 cycles per bit, the UAV's 1e9 cycles.
    let tmp = scratch();
    let text = r#"(
        name: "nested",
        world: (
            csi: (sigma_e: 0.3),
            hap: (cpu: (cycles_per_slot: 20e9), backhaul: (max_power_w: 0.1)),
            uavs: (cpu: (cycles_per_bit: 100.0), kinematics: (v_max_m_per_s: 30.0)),
            area: (width_m: 3000.0),
            channel: (fading: Rayleigh),
        ),
    )"#;
    // Case 11: a UTF-8 byte-order mark is accepted.
    fs::write(tmp.path().join("n.ron"), format!("\u{feff}{text}")).unwrap();
    let o = ntnsim(&["check", "n.ron"], tmp.path());
    assert!(o.status.success(), "{}", stderr(&o));
    let resolved = String::from_utf8_lossy(&o.stdout)
        .replace([' ', '\n'], "")
        .replace(",)", ")");
    assert!(
        resolved.contains("cpu:(cycles_per_slot:20000000000.0,cycles_per_bit:500.0)"),
        "{resolved}"
    );
    assert!(
        resolved.contains("cpu:(cycles_per_slot:1000000000.0,cycles_per_bit:100.0)"),
        "{resolved}"
    );
    assert!(resolved.contains("outage_probability:0.05"), "{resolved}");
    assert!(
        resolved.contains("area:(width_m:3000.0,height_m:2000.0)"),
        "{resolved}"
    );
}

#[test]
fn every_count_argument_has_a_range() {
    // Cases 5 and 6: these panicked ("capacity overflow"), aborted on huge allocations or hung.
    let tmp = scratch();
    let dir = tmp.path();
    for (args, named) in [
        (
            vec!["bench", "hold", "--runs", "18446744073709551615"],
            "1..=1000",
        ),
        (
            vec!["bench", "hold", "--pending", "100000000"],
            "1..=10000000",
        ),
        (vec!["bench", "noma", "--users", "1000000000"], "1..=100000"),
        (vec!["bench", "train", "--batch", "1000000000"], "1..=65536"),
        (vec!["bench", "slots", "--runs", "0"], "1..=1000"),
    ] {
        let o = ntnsim(&args, dir);
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        assert!(stderr(&o).contains(named), "{args:?}: {}", stderr(&o));
    }
    let s = scenario("smoke.ron");
    let o = ntnsim(&["sweep", &s, "--threads", "10000", "--out", "x"], dir);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let t = scenario("train_small.ron");
    for (set, named) in [
        ("learn.buffer=1000000000", "learn.buffer: must be at most"),
        (
            "learn.actor_hidden=[65536,65536]",
            "at most 67108864 weights",
        ),
        (
            "learn.actor_every=0",
            "learn.actor_every: must be at least 1",
        ),
        (
            "learn.target_every=0",
            "learn.target_every: must be at least 1",
        ),
    ] {
        let o = ntnsim(&["train", &t, "--set", set, "--out", "t"], dir);
        assert_eq!(o.status.code(), Some(2), "{set}");
        assert!(stderr(&o).contains(named), "{set}: {}", stderr(&o));
    }
    // Case 12: `--eval-episodes 0` was silently 1.
    let o = ntnsim(&["train", &t, "--eval-episodes", "0", "--out", "t"], dir);
    assert_eq!(o.status.code(), Some(2));
}

#[test]
fn messages_say_what_is_wrong_once() {
    // Case 11: an OS error printed its text twice; a file as --out said "the result folder
    // exists"; a policy typo said "Greedy/checkpoint.json: No such file or directory".
    let tmp = scratch();
    let dir = tmp.path();
    let o = ntnsim(&["plot", "nowhere"], dir);
    let e = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{e}");
    assert_eq!(e.matches("nowhere").count(), 1, "{e}");
    assert!(e.contains("no such run folder"), "{e}");
    fs::write(dir.join("afile"), "x").unwrap();
    let e = stderr(&ntnsim(
        &["run", &scenario("smoke.ron"), "--out", "afile", "-q"],
        dir,
    ));
    assert!(e.contains("afile: is a file, not a result folder"), "{e}");
    let e = stderr(&ntnsim(
        &["run", &scenario("smoke.ron"), "--policy", "Greedy"],
        dir,
    ));
    assert!(
        e.contains("expected greedy, random, full_power, zero, noise, max_age"),
        "{e}"
    );
}

#[test]
fn curves_does_not_overwrite_without_force() {
    // Case 12: `curves` overwrote an existing chart.
    let tmp = scratch();
    let dir = tmp.path();
    let o = train_tiny(
        dir,
        &["--episodes", "1", "--eval-episodes", "1", "--out", "a"],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    fs::write(dir.join("chart.png"), "mine").unwrap();
    let o = ntnsim(&["curves", "a", "--out", "chart"], dir);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert_eq!(fs::read_to_string(dir.join("chart.png")).unwrap(), "mine");
    let o = ntnsim(&["curves", "a", "--out", "chart", "--force"], dir);
    assert!(o.status.success(), "{}", stderr(&o));
}

#[test]
fn a_foreign_or_misplaced_run_record_is_refused() {
    // Case 2: a record copied from another sweep, or over another run's file, was accepted
    // by resume and merge (exit 0): a row of the other sweep, or one run twice and one lost.
    let tmp = scratch();
    let dir = tmp.path();
    let s = scenario("smoke.ron");
    for (out, seed) in [("a", "42"), ("b", "9")] {
        let o = ntnsim(&["sweep", &s, "--out", out, "-q", "--seed", seed], dir);
        assert!(o.status.success(), "{}", stderr(&o));
    }
    let run = |folder: &str, i: usize| {
        dir.join(folder)
            .join("runs")
            .join(format!("run-{i:07}.json"))
    };
    fs::copy(run("b", 1), run("a", 1)).unwrap();
    let o = ntnsim(&["sweep", &s, "--out", "a", "-q", "--seed", "42"], dir);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("run-0000001.json: a run of another sweep"),
        "{}",
        stderr(&o)
    );
    let o = ntnsim(&["merge", "a", "--out", "m"], dir);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    // Within one sweep: run 2's record over run 1's file.
    let o = ntnsim(&["sweep", &s, "--out", "c", "-q", "--seed", "42"], dir);
    assert!(o.status.success(), "{}", stderr(&o));
    fs::copy(run("c", 2), run("c", 1)).unwrap();
    let o = ntnsim(&["merge", "c", "--out", "m"], dir);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("holds run 2, not the run its name says"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn training_and_export_refuse_what_they_cannot_do() {
    // Case 11: `export` of a policy said training cannot resume; `--algo vfrl --resume` of a
    // MADDPG checkpoint trained MADDPG; resuming to fewer episodes than done said "0 steps/s".
    let tmp = scratch();
    let dir = tmp.path();
    let shipped = crate::common::root().join("policies").join("paper-maddpg");
    let o = ntnsim(&["export", shipped.to_str().unwrap(), "--out", "p"], dir);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("is already a policy"), "{}", stderr(&o));
    let o = train_tiny(
        dir,
        &["--episodes", "2", "--eval-episodes", "1", "--out", "a"],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let resume = ["--out", "a", "--resume", "a/final"];
    let o = train_tiny(
        dir,
        &[&["--episodes", "3", "--algo", "vfrl"][..], &resume].concat(),
    );
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("trained with Maddpg, not Vfrl"),
        "{}",
        stderr(&o)
    );
    let o = train_tiny(dir, &[&["--episodes", "1"][..], &resume].concat());
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("already trained 2 episodes"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn a_cut_trace_says_so() {
    // Case 12: `record.trace_limit` cut the trace silently.
    let tmp = scratch();
    let s = scenario("smoke.ron");
    let args = [
        "run",
        &s,
        "--set",
        "record.trace=true",
        "--set",
        "record.trace_limit=5",
    ];
    let o = ntnsim(&[&args[..], &["--out", "r", "-q"]].concat(), tmp.path());
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("trace.jsonl holds the first 5 events"),
        "{}",
        stderr(&o)
    );
    let lines = fs::read_to_string(tmp.path().join("r").join("trace.jsonl")).unwrap();
    assert_eq!(lines.lines().count(), 5);
}

#[test]
fn a_world_too_large_for_the_memory_limit_is_refused() {
    // Case 4: 100 000 users aborted on a 2.7 GB allocation; now a world's memory is estimated
    // and refused over the limit (--max-memory, default the machine's), before anything runs.
    let tmp = scratch();
    let s = scenario("smoke.ron");
    let big = ["--set", "world.users.count=100000", "--max-memory", "100"];
    let o = ntnsim(
        &[&["run", s.as_str()][..], &big, &["--out", "r", "-q"]].concat(),
        tmp.path(),
    );
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(
        e.contains("needs about 285 MiB, more than the limit of 100 MiB"),
        "{e}"
    );
    assert!(!tmp.path().join("r").exists());
}

#[test]
fn a_bench_at_one_subchannel_runs() {
    // Case 11: `bench slots --subchannels 1` complained about max_subchannels_per_user, a field
    // the user never set; the paper's cap of 2 now yields to the number of subchannels.
    let tmp = scratch();
    let args = [
        "bench",
        "slots",
        "--subchannels",
        "1",
        "--slots",
        "5",
        "--runs",
        "1",
    ];
    let o = ntnsim(&args, tmp.path());
    assert!(o.status.success(), "{}", stderr(&o));
}

#[test]
fn a_killed_run_leaves_nothing_behind_for_long() {
    // #25 13 (and the session before's 12): the staging folder of a killed run was never
    // cleaned. A run killed after its third durable write (NTNSIM_FAULT_AFTER_WRITES: the
    // manifest, then two of its files) leaves one; the next run in the same parent removes it
    // (its process is gone, and its manifest lists all it holds); a folder of the same shape
    // ntnsim did not write stays.
    let tmp = scratch();
    let dir = tmp.path();
    let killed = assert_cmd::Command::new(env!("CARGO_BIN_EXE_ntnsim"))
        .args(["run", &scenario("smoke.ron"), "--out", "r", "-q"])
        .current_dir(dir)
        .env("NTNSIM_FAULT_AFTER_WRITES", "3")
        .output()
        .unwrap();
    assert!(!killed.status.success(), "the run was to be killed");
    let staging: Vec<_> = fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| {
            p.file_name()
                .unwrap()
                .to_string_lossy()
                .starts_with(".r.tmp-")
        })
        .collect();
    assert_eq!(staging.len(), 1, "the killed run left its staging folder");
    assert!(!dir.join("r").exists(), "no half result folder");
    let foreign = dir.join(".r.tmp-999999998");
    fs::create_dir_all(&foreign).unwrap();
    fs::write(foreign.join("notes.txt"), "mine").unwrap();
    let o = ntnsim(
        &["run", &scenario("smoke.ron"), "--out", "other", "-q"],
        dir,
    );
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(!staging[0].exists(), "the stale staging folder stayed");
    assert!(
        foreign.join("notes.txt").exists(),
        "a folder ntnsim did not write was removed"
    );
}

#[test]
fn the_scaling_study_writes_every_point_and_refuses_what_it_cannot_run() {
    let tmp = scratch();
    let args = [
        "bench",
        "scale",
        "--users",
        "3,6",
        "--uavs",
        "2",
        "--subchannels",
        "2",
        "--policy",
        "greedy,max_age",
        "--pending",
        "50",
        "--events",
        "500",
        "--runs",
        "1",
        "--user-slots",
        "30",
        "--out",
        "s",
    ];
    let o = ntnsim(&args, tmp.path());
    assert!(o.status.success(), "{}", stderr(&o));
    let dir = tmp.path().join("s");
    let csv = fs::read_to_string(dir.join("scale.csv")).unwrap();
    let rows: Vec<&str> = csv.lines().collect();
    // The header, then 2 policies x 2 timings x 2 sizes, each played sparsely.
    assert_eq!(rows.len(), 9, "{csv}");
    assert!(
        rows[0].starts_with("policy,timing,path,users,slots,slots_per_sec"),
        "{csv}"
    );
    assert!(rows[1].starts_with("greedy,Slotted,sparse,3,10,"), "{csv}");
    assert!(rows[8].starts_with("max_age,Event,sparse,6,10,"), "{csv}");
    let hold = fs::read_to_string(dir.join("hold.csv")).unwrap();
    assert_eq!(hold.lines().count(), 2, "{hold}");
    for plot in ["slots", "memory", "hold"] {
        for ext in ["png", "svg"] {
            assert!(dir.join(format!("{plot}.{ext}")).is_file(), "{plot}.{ext}");
        }
    }
    // Again without --force: refused, nothing changed; a policy that is none: named.
    let o = ntnsim(&args, tmp.path());
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("--force"), "{}", stderr(&o));
    let o = ntnsim(
        &["bench", "scale", "--policy", "nonesuch", "--out", "t"],
        tmp.path(),
    );
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("--policy"), "{}", stderr(&o));
    assert!(!tmp.path().join("t").exists());
}
