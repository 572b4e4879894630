//! The command line, run as a user runs it: every scenario checks, the smoke scenario writes
//! every output, results are byte-identical across runs, thread counts and shards, an
//! interrupted sweep resumes, and bad input gets exit code 2 with a message that says where.

// A command-line test reads as the session it replays, top to bottom, in one function.
#![allow(clippy::too_many_lines)]

use std::fs;
use std::path::Path;
use std::process::Output;

use crate::common::{ntnsim_in, root, scenario, scratch, stderr};

fn ntnsim(args: &[&str], dir: &Path) -> Output {
    ntnsim_in(args, dir, None)
}

#[test]
fn every_scenario_file_passes_check() {
    let mut seen = 0;
    for entry in fs::read_dir(root().join("scenarios")).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "ron") {
            let text = fs::read_to_string(&path).unwrap();
            assert!(
                text.starts_with("//"),
                "{} must begin with a comment saying what it reproduces",
                path.display()
            );
            let o = ntnsim(&["check", path.to_str().unwrap()], &root());
            assert!(o.status.success(), "{}: {}", path.display(), stderr(&o));
            seen += 1;
        }
    }
    assert!(
        seen >= 10,
        "expected the paper's scenario, its figures and smoke.ron, found {seen}"
    );
}

#[test]
fn check_prints_the_resolved_paper_scenario() {
    let o = ntnsim(&["check", &scenario("paper.ron")], &root());
    assert!(o.status.success(), "{}", stderr(&o));
    insta::with_settings!({prepend_module_to_snapshot => false, snapshot_path => "../../snapshots/ntnsim"}, {
        insta::assert_snapshot!("check_paper", String::from_utf8_lossy(&o.stdout));
    });
}

fn read(dir: &Path, name: &str) -> Vec<u8> {
    fs::read(dir.join(name)).unwrap_or_else(|e| panic!("{}: {e}", dir.join(name).display()))
}

#[test]
fn smoke_runs_writes_every_output_and_repeats_byte_for_byte() {
    let tmp = scratch();
    let dir = tmp.path();
    let o = ntnsim(&["run", &scenario("smoke.ron"), "--out", "a"], dir);
    assert!(o.status.success(), "{}", stderr(&o));
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(stdout.contains("results in a/"), "{stdout}");
    for f in [
        "scenario.ron",
        "summary.json",
        "slots.csv",
        "aoi.png",
        "aoi.svg",
        "trajectories.png",
        "trajectories.svg",
    ] {
        assert!(
            dir.join("a")
                .join(f)
                .metadata()
                .map(|m| m.len() > 0)
                .unwrap_or(false),
            "{f} missing or empty"
        );
    }
    let o = ntnsim(&["run", &scenario("smoke.ron"), "--out", "b", "-q"], dir);
    assert!(o.status.success() && o.stdout.is_empty(), "{}", stderr(&o));
    for f in [
        "scenario.ron",
        "summary.json",
        "slots.csv",
        "aoi.svg",
        "trajectories.svg",
        "aoi.png",
    ] {
        assert_eq!(
            read(&dir.join("a"), f),
            read(&dir.join("b"), f),
            "{f} differs between two runs"
        );
    }
    // The resolved scenario runs again to the same result.
    let o = ntnsim(&["run", "a/scenario.ron", "--out", "c", "-q"], dir);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(
        read(&dir.join("a"), "summary.json"),
        read(&dir.join("c"), "summary.json")
    );
    // Another seed, another run.
    let o = ntnsim(
        &[
            "run",
            &scenario("smoke.ron"),
            "--out",
            "d",
            "-q",
            "--seed",
            "43",
        ],
        dir,
    );
    assert!(o.status.success());
    assert_ne!(
        read(&dir.join("a"), "slots.csv"),
        read(&dir.join("d"), "slots.csv")
    );
    // An event trace on request: one JSON object per delivered event, the first slot's
    // task arrivals first.
    let o = ntnsim(
        &[
            "run",
            &scenario("smoke.ron"),
            "--out",
            "e",
            "-q",
            "--set",
            "record.trace=true",
        ],
        dir,
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let trace = String::from_utf8(read(&dir.join("e"), "trace.jsonl")).unwrap();
    assert!(
        trace
            .lines()
            .next()
            .unwrap()
            .starts_with(r#"{"time":0,"seq":0,"kind":"task_arrival""#),
        "{trace}"
    );
    assert!(trace.lines().any(|l| l.contains(r#""kind":"slot_end""#)));
    // `plot` redraws from the files.
    let o = ntnsim(&["plot", "a"], dir);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(
        read(&dir.join("a"), "aoi.svg"),
        read(&dir.join("b"), "aoi.svg")
    );
}

#[test]
fn an_existing_result_folder_is_kept_without_force() {
    let tmp = scratch();
    let dir = tmp.path();
    assert!(
        ntnsim(&["run", &scenario("smoke.ron"), "--out", "r", "-q"], dir)
            .status
            .success()
    );
    let before = read(&dir.join("r"), "summary.json");
    let o = ntnsim(
        &["run", &scenario("smoke.ron"), "--out", "r", "--seed", "5"],
        dir,
    );
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("r: the result folder exists; pass --force"),
        "{}",
        stderr(&o)
    );
    assert_eq!(read(&dir.join("r"), "summary.json"), before);
    let o = ntnsim(
        &[
            "run",
            &scenario("smoke.ron"),
            "--out",
            "r",
            "--seed",
            "5",
            "--force",
            "-q",
        ],
        dir,
    );
    assert!(o.status.success());
    assert_ne!(read(&dir.join("r"), "summary.json"), before);
}

fn sweep(dir: &Path, out: &str, extra: &[&str]) {
    let mut args = vec!["sweep", "SMOKE", "--out", out, "-q"];
    let s = scenario("smoke.ron");
    args[1] = &s;
    args.extend_from_slice(extra);
    let o = ntnsim(&args, dir);
    assert!(o.status.success(), "{}", stderr(&o));
}

#[test]
fn sweeps_are_identical_across_threads_shards_and_interruptions() {
    let tmp = scratch();
    let dir = tmp.path();
    sweep(dir, "t1", &["--threads", "1"]);
    sweep(dir, "t2", &["--threads", "2"]);
    let table = read(&dir.join("t1"), "sweep.csv");
    assert_eq!(
        String::from_utf8_lossy(&table).lines().count(),
        1 + 4,
        "2 values × 2 replications"
    );
    assert_eq!(
        table,
        read(&dir.join("t2"), "sweep.csv"),
        "thread count changed the results"
    );
    // Two shards, merged, equal the whole.
    sweep(dir, "s0", &["--shard", "0/2"]);
    sweep(dir, "s1", &["--shard", "1/2"]);
    let o = ntnsim(&["merge", "s0", "s1", "--out", "merged", "-q"], dir);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(table, read(&dir.join("merged"), "sweep.csv"));
    // A shard alone is not the whole sweep.
    let o = ntnsim(&["merge", "s0", "--out", "partial"], dir);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("2 of 4 runs missing"), "{}", stderr(&o));
    // Interrupted: two runs' files gone (runs are written whole, so this is what a kill leaves).
    let runs = dir.join("t1").join("runs");
    fs::remove_file(runs.join("run-0000001.json")).unwrap();
    fs::remove_file(runs.join("run-0000003.json")).unwrap();
    fs::remove_file(dir.join("t1").join("sweep.csv")).unwrap();
    let s = scenario("smoke.ron");
    let o = ntnsim(&["sweep", &s, "--out", "t1"], dir);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(String::from_utf8_lossy(&o.stdout).contains("resumed: 2 runs were already done"));
    assert_eq!(table, read(&dir.join("t1"), "sweep.csv"));
    // A folder of another sweep is not reused.
    let o = ntnsim(&["sweep", &s, "--out", "t1", "--set", "seed=9"], dir);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("holds a different sweep"),
        "{}",
        stderr(&o)
    );
}

fn bad_input(name: &str, text: &str, expected: &str) {
    let tmp = scratch();
    let dir = tmp.path();
    fs::write(dir.join("s.ron"), text).unwrap();
    let o = ntnsim(&["check", "s.ron"], dir);
    assert_eq!(o.status.code(), Some(2), "{name}: {}", stderr(&o));
    assert!(
        stderr(&o).contains(expected),
        "{name}: expected {expected:?} in:\n{}",
        stderr(&o)
    );
}

#[test]
fn bad_input_is_named_precisely() {
    bad_input(
        "syntax",
        "(\n  name: \"x\",\n  seed: ,\n)",
        "s.ron:3:8: Expected integer",
    );
    bad_input(
        "unknown field",
        "(\n  world: (\n    uavs: (cont: 3),\n  ),\n)",
        "s.ron:3:12",
    );
    bad_input(
        "unknown field message",
        "(world: (uavs: (cont: 3)))",
        "Unexpected field named `cont`",
    );
    bad_input(
        "negative power",
        "(world: (users: (max_power_w: -0.2)))",
        "world.users.max_power_w: must lie in [1e-9, 1000], got -0.2",
    );
    bad_input(
        "zero uavs",
        "(world: (uavs: (count: 0)))",
        "world.uavs.count: must be at least 1 and at most 1024, got 0",
    );
    bad_input(
        "users per subchannel",
        "(world: (radio: (max_users_per_subchannel: 17)))",
        "world.radio.max_users_per_subchannel: must be at least 1 and at most 16, got 17",
    );
    bad_input(
        "every issue at once",
        "(world: (uavs: (count: 0), users: (count: 0)))",
        "world.users.count: must be at least 1",
    );
    bad_input(
        "learning settings",
        "(learn: (tau: 0.0, actor_lr: -1.0))",
        "learn.tau: must lie in (0, 1], got 0",
    );
    bad_input(
        "search settings",
        "(learn: (search: (population: 0, sigma: 0.0)))",
        "learn.search.population: must be 1 to 4096 pairs, got 0",
    );
    bad_input(
        "layers too large to multiply",
        "(learn: (actor_hidden: [18446744073709551615, 18446744073709551615]))",
        "learn.actor_hidden: every layer needs 1 to 65536 units",
    );
    bad_input(
        "shared width",
        "(learn: (architecture: Shared((hidden: 0))))",
        "learn.architecture.hidden: must be 1 to 1024 units, got 0",
    );
    bad_input(
        "a ranked decoding with a demonstrator",
        "(learn: (decoding: Ranked, guide: Some((mode: Priority))))",
        "learn.decoding: Ranked plays the actors' order with no demonstrator",
    );
    bad_input(
        "too big",
        "(world: (users: (count: 100000), tasks: (tasks_per_user: 10000)))",
        "would hold",
    );
    let tmp = scratch();
    let dir = tmp.path();
    let o = ntnsim(&["run", "nope.ron"], dir);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("nope.ron: cannot read"),
        "{}",
        stderr(&o)
    );
    let o = ntnsim(
        &[
            "check",
            &scenario("smoke.ron"),
            "--set",
            "world.uavs.cont=2",
        ],
        dir,
    );
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("no field \"cont\" in world.uavs"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn the_readme_tour_is_a_valid_scenario() {
    let readme = fs::read_to_string(root().join("README.md")).unwrap();
    let start = readme.find("```ron\n").expect("the README has a RON tour") + "```ron\n".len();
    let end = start + readme[start..].find("```").unwrap();
    let tmp = scratch();
    let dir = tmp.path();
    fs::write(dir.join("tour.ron"), &readme[start..end]).unwrap();
    let o = ntnsim(&["check", "tour.ron"], dir);
    assert!(o.status.success(), "{}", stderr(&o));
}

#[test]
fn compare_plays_every_policy_on_the_same_seeds_at_any_thread_count() {
    let tmp = scratch();
    let dir = tmp.path();
    let s = scenario("smoke.ron");
    let args = |threads: &'static str| {
        vec![
            "compare",
            s.as_str(),
            "--seeds",
            "4",
            "--json",
            "--threads",
            threads,
            "--policy",
            "greedy",
            "--policy",
            "max_age",
            "--policy",
            "full_power+whittle",
            "--policy",
            "optimiser",
            "--policy",
            "full_power+optimiser",
        ]
    };
    let one = ntnsim(&args("1"), dir);
    assert!(one.status.success(), "{}", stderr(&one));
    let two = ntnsim(&args("2"), dir);
    assert_eq!(
        one.stdout, two.stdout,
        "the thread count changed the comparison"
    );
    let c: serde_json::Value = serde_json::from_slice(&one.stdout).unwrap();
    let rows = c["rows"].as_array().unwrap();
    let names: Vec<&str> = rows.iter().map(|r| r["policy"].as_str().unwrap()).collect();
    assert_eq!(
        names,
        [
            "greedy",
            "max_age",
            "full_power+whittle",
            "optimiser",
            "full_power+optimiser"
        ]
    );
    assert_eq!(rows[0]["difference"], 0.0);
    for r in rows {
        assert_eq!(r["below_bound"], 0, "{r}");
    }
    // Paired: seed r is replication first + r of the scenario's seed plan (compare's default
    // range starts at COMPARISON_FIRST), the seed `run` gets with --seed.
    let plan = ntnsim_engine::SeedPlan::new(42);
    let seed = plan
        .replication(ntnsim_engine::SeedPlan::COMPARISON_FIRST + 2)
        .to_string();
    let o = ntnsim(
        &[
            "run", &s, "--seed", &seed, "--policy", "max_age", "--out", "r", "-q",
        ],
        dir,
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let summary: serde_json::Value =
        serde_json::from_slice(&read(&dir.join("r"), "summary.json")).unwrap();
    assert_eq!(rows[1]["per_seed"][2], summary["mean_slot_aoi"]);
    assert_eq!(summary["policy"], "max_age");
}

#[test]
fn compare_aggregates_groups_of_runs_as_rliable_does() {
    // Three "runs" of one group and two of another: the rows are the members', the IQM is the
    // trimmed mean of the group's 3 × 4 per-seed values (3 cut from each end), and the
    // probability of improvement the per-seed share of (member, member) pairs won, averaged.
    let dir = scratch();
    let s = scenario("smoke.ron");
    let args = [
        "compare",
        &s,
        "--seeds",
        "4",
        "--json",
        "--policy",
        "greedy",
        "--group",
        "classical=max_age,whittle,max_weight",
        "--group",
        "trivial=random,noise",
    ];
    let o = ntnsim(&args, dir.path());
    assert!(o.status.success(), "{}", stderr(&o));
    let c: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let per_seed = |i: usize| -> Vec<f64> {
        c["rows"][i]["per_seed"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_f64().unwrap())
            .collect()
    };
    let names: Vec<&str> = c["rows"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| r["policy"].as_str().unwrap())
        .collect();
    assert_eq!(
        names,
        [
            "greedy",
            "max_age",
            "whittle",
            "max_weight",
            "random",
            "noise"
        ]
    );
    let mut flat: Vec<f64> = (1..4).flat_map(per_seed).collect();
    flat.sort_by(f64::total_cmp);
    let iqm = flat[3..9].iter().sum::<f64>() / 6.0;
    let g = &c["groups"][0];
    assert_eq!(
        g["members"],
        serde_json::json!(["max_age", "whittle", "max_weight"])
    );
    assert!((g["iqm"]["estimate"].as_f64().unwrap() - iqm).abs() < 1e-12);
    assert!(g["iqm"]["low"].as_f64().unwrap() <= iqm && iqm <= g["iqm"]["high"].as_f64().unwrap());
    let won = |a: &[f64], b: &[f64]| {
        let score = |x: f64, y: f64| match x.total_cmp(&y) {
            std::cmp::Ordering::Less => 1.0,
            std::cmp::Ordering::Equal => 0.5,
            std::cmp::Ordering::Greater => 0.0,
        };
        let sum: f64 = a
            .iter()
            .map(|&x| b.iter().map(|&y| score(x, y)).sum::<f64>())
            .sum();
        sum / (a.len() * b.len()) as f64
    };
    let p: f64 = (0..4)
        .map(|r| {
            let a: Vec<f64> = (1..4).map(|i| per_seed(i)[r]).collect();
            let b: Vec<f64> = (4..6).map(|i| per_seed(i)[r]).collect();
            won(&a, &b)
        })
        .sum::<f64>()
        / 4.0;
    let pair = &c["group_pairs"][0];
    assert_eq!(
        (pair["better"].as_str(), pair["than"].as_str()),
        (Some("classical"), Some("trivial"))
    );
    assert!((pair["probability"]["estimate"].as_f64().unwrap() - p).abs() < 1e-12);
    let without_json: Vec<&str> = args.iter().copied().filter(|a| *a != "--json").collect();
    let text = ntnsim(&without_json, dir.path());
    assert!(String::from_utf8_lossy(&text.stdout).contains("groups (IQM over runs × seeds"));
    let bad = ntnsim(&["compare", &s, "--group", "classical"], dir.path());
    assert_eq!(bad.status.code(), Some(2));
    assert!(
        stderr(&bad).contains("expected NAME=POLICY,POLICY"),
        "{}",
        stderr(&bad)
    );
}

#[test]
fn bound_reports_its_pieces_and_a_policy_typo_lists_the_names() {
    let o = ntnsim(&["bound", &scenario("paper.ron"), "--json"], &root());
    assert!(o.status.success(), "{}", stderr(&o));
    let b: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    // Hand-worked in models/tests/integration/bound.rs: two completions a slot, T_min = 100, long run 11.5.
    assert_eq!(b["min_episode_slots"], 100);
    assert!((b["long_run_mean_slot_aoi"].as_f64().unwrap() - 11.5).abs() < 1e-4);
    let o = ntnsim(
        &["run", &scenario("smoke.ron"), "--policy", "max_agee"],
        &root(),
    );
    assert_eq!(o.status.code(), Some(2));
    let e = stderr(&o);
    for name in [
        "greedy",
        "max_age",
        "max_weight",
        "whittle",
        "age_drop",
        "full_power+NAME",
    ] {
        assert!(e.contains(name), "{e}");
    }
}

#[test]
fn a_sweep_seeded_per_replication_pairs_its_points() {
    let tmp = scratch();
    let dir = tmp.path();
    let o = ntnsim(
        &[
            "sweep",
            &scenario("smoke.ron"),
            "--out",
            "s",
            "-q",
            "--set",
            "sweep.seeds=PerReplication",
            "--set",
            r#"sweep.axes=[{"path": "policy", "values": ["Greedy", "MaxAge"]}]"#,
        ],
        dir,
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let table = String::from_utf8(read(&dir.join("s"), "sweep.csv")).unwrap();
    let seeds: Vec<&str> = table
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(2).unwrap())
        .collect();
    // Two replications of two policies: replication r has the same seed at both points.
    assert_eq!(seeds.len(), 4);
    assert_eq!(seeds[0], seeds[2]);
    assert_eq!(seeds[1], seeds[3]);
    assert_ne!(seeds[0], seeds[1]);
    let paired = String::from_utf8(read(&dir.join("s"), "paired.csv")).unwrap();
    assert!(
        paired
            .starts_with("combination,replications,mean_slot_aoi,std_error,difference_from_first")
    );
    assert!(paired.contains("policy=MaxAge,2,"), "{paired}");
}
