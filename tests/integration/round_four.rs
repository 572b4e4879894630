//! Issue #43's cases ("nothing lost, nothing silent, round four"), one regression test each,
//! named after its number.

use crate::common::{ntnsim_in, root, scenario, scratch, stderr};

/// Runs `ntnsim args` in a scratch folder.
fn ntnsim(args: &[&str]) -> std::process::Output {
    let tmp = scratch();
    ntnsim_in(args, tmp.path(), None)
}

#[test]
fn case_03_a_seed_range_past_the_last_index_is_refused_not_wrapped() {
    let smoke = scenario("smoke.ron");
    let suite = root().join("suites/regimes.ron").display().to_string();
    let max = u64::MAX.to_string();
    for args in [
        vec!["compare", smoke.as_str(), "--policy", "greedy"],
        vec![
            "suite",
            suite.as_str(),
            "--regime",
            "paper",
            "--policy",
            "random",
        ],
    ] {
        let mut args = args.clone();
        args.extend(["--first-seed", max.as_str(), "--seeds", "2"]);
        let o = ntnsim(&args);
        assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
        let e = stderr(&o);
        assert!(
            e.contains("pass the last seed index") && e.contains("18446744073709551614"),
            "{e}"
        );
    }
    // The last range that fits plays: the indices 2^64 − 2 and 2^64 − 1.
    let last = (u64::MAX - 1).to_string();
    let o = ntnsim(&[
        "compare",
        &smoke,
        "--policy",
        "greedy",
        "--first-seed",
        &last,
        "--seeds",
        "2",
        "--json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let c: serde_json::Value = serde_json::from_slice(&o.stdout).expect("JSON");
    assert_eq!(c["first_seed"].as_u64(), Some(u64::MAX - 1));
}

/// `ntnsim channel SCENARIO args…`: its exit code and standard error.
fn channel(file: &str, args: &[&str]) -> (Option<i32>, String) {
    let s = scenario(file);
    let mut all = vec!["channel", s.as_str()];
    all.extend(args);
    let o = ntnsim(&all);
    (o.status.code(), stderr(&o))
}

#[test]
fn case_01_a_derived_geometry_keeps_the_probes_limits() {
    // The backhaul at 1e-300°: an infinite distance and NaN losses were printed, exit 0.
    for (file, link, elevation) in [
        ("ntn_3gpp_ka_rain.ron", "uav-hap", "1e-300"),
        ("ntn_3gpp_ka_rain.ron", "uav-hap", "1e-3"),
        ("paper.ron", "user-uav", "1e-10"),
    ] {
        let (code, e) = channel(file, &["--link", link, "--elevation-deg", elevation]);
        assert_eq!(code, Some(2), "{elevation}: {e}");
        assert!(
            e.contains("--elevation-deg: the far end would be")
                && e.contains("beyond the probe's 1e7 m"),
            "{e}"
        );
        assert!(!e.contains("NaN"), "{e}");
    }
}

#[test]
fn case_02_the_probe_holds_the_atmospheres_lowest_elevation_as_run_does() {
    let (code, e) = channel(
        "ntn_3gpp_ka_rain.ron",
        &["--link", "uav-hap", "--elevation-deg", "1"],
    );
    assert_eq!(code, Some(2), "{e}");
    assert!(
        e.contains("at least 5° up") && e.contains("got 1.00°"),
        "{e}"
    );
    // 5° itself is the methods' lowest, and is probed.
    let (code, e) = channel(
        "ntn_3gpp_ka_rain.ron",
        &["--link", "uav-hap", "--elevation-deg", "5"],
    );
    assert_eq!(code, Some(0), "{e}");
    // Without an atmosphere there is no such floor.
    let (code, e) = channel("paper.ron", &["--link", "uav-hap", "--elevation-deg", "1"]);
    assert_eq!(code, Some(0), "{e}");
}

#[test]
fn case_09_a_range_error_names_the_flag_given_and_numbers_read_as_numbers() {
    let (code, e) = channel("ntn_3gpp_uma_av.ron", &["--elevation-deg", "1"]);
    assert_eq!(code, Some(2), "{e}");
    assert!(
        e.contains("--elevation-deg: TR 36.777 UMa-AV holds up to 4000 m"),
        "{e}"
    );
    assert!(
        e.contains("got 17187.0 m") && !e.contains("--distance-m"),
        "{e}"
    );
    let (code, e) = channel("paper.ron", &["--elevation-deg", "1e300"]);
    assert_eq!(code, Some(2), "{e}");
    assert!(e.contains("got 1e300") && !e.contains("0000000000"), "{e}");
}

#[test]
fn case_12_a_uav_above_the_hap_is_not_said_to_see_it_up() {
    let s = scenario("ntn_3gpp_ka_rain.ron");
    let o = ntnsim(&[
        "check",
        &s,
        "--set",
        "world.uavs.kinematics.altitude_max_m=25000",
    ]);
    assert_eq!(o.status.code(), Some(2));
    let e = stderr(&o);
    assert!(
        e.contains("below the horizon") && !e.contains("−") && !e.contains("-74"),
        "{e}"
    );
}

/// A suite small enough to train in a test, written into `dir`; its path.
fn tiny_suite(dir: &std::path::Path) -> String {
    let smoke = scenario("smoke.ron");
    let text = format!(
        "(name: \"tiny\", regimes: [(name: \"six\", scenario: {smoke:?})],\n generalist: (hidden: 3, population: 2, episodes: 2),\n training: (generations: 3, validate_every: 1, validation_seeds: 2))\n"
    );
    let suite = dir.join("tiny.ron");
    std::fs::write(&suite, text).expect("the suite written");
    suite.display().to_string()
}

/// A tiny suite's generalist trained for `generations` into `dir/g`; the suite's path.
fn trained_generalist(dir: &std::path::Path, generations: &str) -> String {
    let suite = tiny_suite(dir);
    let args = [
        "train-generalist",
        &suite,
        "--out",
        "g",
        "--generations",
        generations,
        "-q",
    ];
    let o = ntnsim_in(&args, dir, None);
    assert!(o.status.success(), "{}", stderr(&o));
    suite
}

#[test]
fn case_11_a_generalist_resumed_to_fewer_generations_is_refused_as_a_training_is() {
    let tmp = scratch();
    let dir = tmp.path();
    let suite = trained_generalist(dir, "3");
    let run = |args: &[&str]| ntnsim_in(args, dir, None);
    let o = run(&[
        "train-generalist",
        &suite,
        "--out",
        "g",
        "--resume",
        "--generations",
        "2",
        "-q",
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("already trained 3 generations, more than --generations 2"),
        "{}",
        stderr(&o)
    );
    // As many as were trained: nothing to train, and no refusal.
    let o = run(&[
        "train-generalist",
        &suite,
        "--out",
        "g",
        "--resume",
        "--generations",
        "3",
        "-q",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
}

#[test]
fn case_05_a_resumed_generalist_removes_what_a_killed_writer_left() {
    let tmp = scratch();
    let dir = tmp.path();
    let suite = trained_generalist(dir, "2");
    let run = |args: &[&str]| ntnsim_in(args, dir, None);
    // The temporaries of a writer killed mid-write (a process id no process has).
    let dead = "4194302";
    let left = [
        format!(".index.json.{dead}.a1b2c3.tmp"),
        format!(".curve.csv.{dead}.d4e5f6.tmp"),
    ];
    for name in &left {
        std::fs::write(dir.join("g").join(name), b"torn").expect("written");
    }
    let o = run(&["train-generalist", &suite, "--out", "g", "--resume", "-q"]);
    assert!(o.status.success(), "{}", stderr(&o));
    for name in &left {
        assert!(!dir.join("g").join(name).exists(), "{name} is still there");
    }
}

/// The coordinator of a tiny suite's training on the exchange `exch`, into `out`, waiting a
/// second for workers.
fn coordinate(dir: &std::path::Path, suite: &str, out: &str) -> std::process::Output {
    let args = [
        "train-generalist",
        suite,
        "--out",
        out,
        "--workers",
        "exch",
        "--exchange-timeout-s",
        "1",
        "-q",
    ];
    ntnsim_in(&args, dir, None)
}

/// Writes candidate `k`'s result file of generation 1 into the exchange.
fn forge(
    dir: &std::path::Path,
    digest: &str,
    (candidate, generation): (usize, u64),
    k: usize,
    result: &str,
) {
    let folder = dir.join("exch/generation-000001");
    std::fs::create_dir_all(&folder).expect("the folder");
    let text = format!(
        "{{\"suite_digest\":\"{digest}\",\"generation\":{generation},\"candidate\":{candidate},{result}}}"
    );
    std::fs::write(folder.join(format!("candidate-{k:04}.json")), text).expect("written");
}

/// The suite digest the coordinator publishes in the exchange.
fn published_digest(dir: &std::path::Path) -> String {
    let text = std::fs::read_to_string(dir.join("exch/generation-000001.json")).expect("published");
    let v: serde_json::Value = serde_json::from_str(&text).expect("JSON");
    v["suite_digest"].as_str().expect("a digest").to_owned()
}

#[test]
fn case_04_and_08_an_impossible_or_misplaced_result_is_refused_by_name() {
    let tmp = scratch();
    let dir = tmp.path();
    let suite = tiny_suite(dir);
    // No worker: the coordinator publishes generation 1 and gives up (a failure, exit 1).
    let o = coordinate(dir, &suite, "g0");
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let digest = published_digest(dir);
    let plausible = "\"log_aoi\":1.5,\"slots\":20";
    let cases = [
        (
            "\"log_aoi\":-1e308,\"slots\":20",
            (0, 1),
            "log_aoi -1e308 is outside",
        ),
        ("\"log_aoi\":1.5,\"slots\":0", (0, 1), "slots 0 is outside"),
        (
            "\"log_aoi\":1.5,\"slots\":18446744073709551615",
            (0, 1),
            "slots 18446744073709551615 is outside",
        ),
        (
            plausible,
            (3, 1),
            "holds candidate 3 of generation 1, not candidate 0",
        ),
        (
            plausible,
            (0, 6),
            "holds candidate 0 of generation 6, not candidate 0 of generation 1",
        ),
    ];
    for (i, (result, placed, expected)) in cases.into_iter().enumerate() {
        forge(dir, &digest, placed, 0, result);
        for k in 1..4 {
            forge(dir, &digest, (k, 1), k, plausible);
        }
        let o = coordinate(dir, &suite, &format!("g{}", i + 1));
        assert_eq!(o.status.code(), Some(2), "{expected}: {}", stderr(&o));
        let e = stderr(&o);
        assert!(
            e.contains("candidate-0000.json") && e.contains(expected),
            "{e}"
        );
        assert!(!e.contains("another training's"), "{e}");
    }
}

/// Holds `dir`'s advisory lock, as a running ntnsim writer does, until dropped.
fn hold_lock(dir: &std::path::Path) -> std::fs::File {
    let handle = std::fs::File::open(dir).expect("the folder opens");
    handle.try_lock().expect("the folder is free");
    handle
}

#[test]
fn case_06_a_second_writer_of_a_folder_or_an_exchange_is_refused_by_name() {
    let tmp = scratch();
    let dir = tmp.path();
    let run = |args: &[&str]| ntnsim_in(args, dir, None);
    let smoke = scenario("smoke.ron");
    // A sweep's folder, while another process writes it: its resume is refused, untouched.
    let o = run(&["sweep", &smoke, "--out", "s", "-q"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let before = std::fs::read(dir.join("s/sweep.csv")).expect("a table");
    let held = hold_lock(&dir.join("s"));
    for args in [
        vec!["sweep", smoke.as_str(), "--out", "s", "-q"],
        vec!["sweep", smoke.as_str(), "--out", "s", "--force", "-q"],
    ] {
        let o = run(&args);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        assert!(
            stderr(&o).contains("another ntnsim process is writing this folder"),
            "{}",
            stderr(&o)
        );
    }
    assert_eq!(
        std::fs::read(dir.join("s/sweep.csv")).expect("kept"),
        before
    );
    drop(held);
    let o = run(&["sweep", &smoke, "--out", "s", "-q"]);
    assert!(o.status.success(), "free again: {}", stderr(&o));
    // A second coordinator on one exchange folder.
    let suite = tiny_suite(dir);
    std::fs::create_dir_all(dir.join("exch")).expect("the exchange");
    let _held = hold_lock(&dir.join("exch"));
    let o = coordinate(dir, &suite, "g");
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("another coordinator is using this exchange folder"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn case_12_no_message_advises_what_cannot_be_done_and_folders_follow_one_rule() {
    let tmp = scratch();
    let dir = tmp.path();
    let run = |args: &[&str]| ntnsim_in(args, dir, None);
    // `plot` takes no --force: a foreign folder's refusal does not mention it.
    std::fs::create_dir_all(dir.join("foreign")).expect("a folder");
    std::fs::write(dir.join("foreign/a.txt"), "x").expect("a file");
    let o = run(&["plot", "foreign"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("not a run folder ntnsim wrote") && !stderr(&o).contains("--force"),
        "{}",
        stderr(&o)
    );
    // A file as a sweep's --out: --force would refuse it too, so it is not advised.
    std::fs::write(dir.join("afile"), "x").expect("a file");
    let smoke = scenario("smoke.ron");
    std::os::unix::fs::symlink("foreign", dir.join("alink")).expect("a link");
    for out in ["afile", "alink"] {
        let o = run(&["sweep", &smoke, "--out", out, "-q"]);
        assert_eq!(o.status.code(), Some(2));
        let e = stderr(&o);
        assert!(
            e.contains("choose another --out") && !e.contains("pass --force"),
            "{e}"
        );
    }
    // A worker writes no folder: --out beside --worker is refused, not ignored.
    let suite = tiny_suite(dir);
    let o = run(&[
        "train-generalist",
        &suite,
        "--worker",
        "ex",
        "--index",
        "0",
        "--of",
        "1",
        "--out",
        "g",
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("cannot be used with '--out"),
        "{}",
        stderr(&o)
    );
    // A suite's own values are the suite's, not a scenario's.
    let bad = dir.join("bad.ron");
    std::fs::write(
        &bad,
        format!("(name: \"x\", regimes: [(name: \"a\", scenario: {smoke:?})], training: (generations: 0))"),
    )
    .expect("written");
    let o = run(&["suite", bad.to_str().expect("a path")]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("bad.ron: invalid suite:")
            && stderr(&o).contains("training.generations"),
        "{}",
        stderr(&o)
    );
    // `curves --out` makes its chart's folder, as `channel --plot` does.
    let training = root()
        .join("policies/convergence/maddpg-csi0-seed1")
        .display()
        .to_string();
    let o = run(&["curves", &training, "--out", "new/folder/c", "-q"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(dir.join("new/folder/c.png").is_file());
}

#[test]
fn case_06_a_sweep_replaced_by_force_is_not_refused_by_its_own_lock() {
    // Found by the Python suite: the claim's lock was still held when --force replaced the
    // folder of another sweep.
    let tmp = scratch();
    let dir = tmp.path();
    let run = |args: &[&str]| ntnsim_in(args, dir, None);
    let smoke = scenario("smoke.ron");
    let o = run(&["sweep", &smoke, "--out", "s", "-q"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let other = [
        "sweep",
        &smoke,
        "--out",
        "s",
        "-q",
        "--set",
        "world.users.count=3",
    ];
    let o = run(&other);
    assert_eq!(
        o.status.code(),
        Some(2),
        "another sweep is refused: {}",
        stderr(&o)
    );
    let mut forced = other.to_vec();
    forced.push("--force");
    let o = run(&forced);
    assert!(o.status.success(), "{}", stderr(&o));
}
