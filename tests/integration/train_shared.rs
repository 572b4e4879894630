//! Training the shared networks from the command line: evolution strategies and MADDPG give
//! the same bytes at 1 and 2 threads, a search resumed from a checkpoint ends where the
//! uninterrupted one does, and the trained policy runs at another network size.

use std::fs;
use std::path::Path;
use std::process::Output;

use crate::common::{ntnsim_in, scratch, stderr};

/// 5 users, 2 UAVs, 3 subchannels, 10-slot episodes, 8-unit shared networks.
const TINY: &str = r#"(
    name: "tiny_shared",
    seed: 3,
    world: (horizon_slots: 10, users: (count: 5), uavs: (count: 2), radio: (subchannels: 3),
            tasks: (tasks_per_user: 2)),
    learn: (
        architecture: Shared((hidden: 8)),
        decoding: Ranked,
        search: (population: 2),
        batch: 8, warmup: 8, buffer: 256,
    ),
)"#;

fn train(
    dir: &Path,
    out: &str,
    algo: &str,
    episodes: &str,
    threads: &str,
    extra: &[&str],
) -> Output {
    let mut args = vec![
        "train",
        "tiny.ron",
        "--algo",
        algo,
        "--episodes",
        episodes,
        "--out",
        out,
        "--quiet",
        "--eval-episodes",
        "1",
        "--checkpoint-every",
        "2",
        "--select-every",
        "2",
        "--select-episodes",
        "1",
    ];
    args.extend_from_slice(extra);
    ntnsim_in(&args, dir, Some(threads))
}

fn same(dir: &Path, a: &str, b: &str, file: &str) {
    let read = |x: &str| fs::read(dir.join(x).join(file)).unwrap();
    assert_eq!(read(a), read(b), "{a}/{file} and {b}/{file} differ");
}

#[test]
fn shared_training_is_thread_count_independent_and_a_search_resumes_exactly() {
    let tmp = scratch();
    let dir = tmp.path();
    fs::write(dir.join("tiny.ron"), TINY).unwrap();
    for algo in ["search", "maddpg"] {
        for threads in ["1", "2"] {
            let o = train(dir, &format!("{algo}{threads}"), algo, "4", threads, &[]);
            assert!(o.status.success(), "{}", stderr(&o));
        }
        for f in [
            "episodes.csv",
            "final/weights.safetensors",
            "evaluation.json",
        ] {
            same(dir, &format!("{algo}1"), &format!("{algo}2"), f);
        }
    }
    let rows = fs::read_to_string(dir.join("search1/episodes.csv")).unwrap();
    assert_eq!(rows.lines().count(), 1 + 4);
    // The search's σ is the row's noise; its candidates' mean AoI has a column of its own.
    let header: Vec<&str> = rows.lines().next().unwrap().split(',').collect();
    let first: Vec<&str> = rows.lines().nth(1).unwrap().split(',').collect();
    let at = |name: &str| first[header.iter().position(|c| *c == name).unwrap()];
    assert_eq!(at("noise_std"), "0.05", "{rows}");
    assert!(
        at("candidates_mean_slot_aoi").parse::<f64>().is_ok(),
        "{rows}"
    );
    // Stopped after generation 2 and resumed, a search ends on the same weights and rows.
    let o = train(dir, "resumed", "search", "2", "2", &[]);
    assert!(o.status.success(), "{}", stderr(&o));
    let o = train(
        dir,
        "resumed",
        "search",
        "4",
        "1",
        &["--resume", "resumed/checkpoints/episode-00002"],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    same(dir, "search2", "resumed", "final/weights.safetensors");
    same(dir, "search2", "resumed", "episodes.csv");
    // The policy runs with more users, UAVs and subchannels than it was trained with.
    let o = ntnsim_in(
        &[
            "run",
            "tiny.ron",
            "--policy",
            "search1/policy",
            "--out",
            "big",
            "--quiet",
            "--set",
            "world.users.count=12",
            "--set",
            "world.uavs.count=3",
            "--set",
            "world.radio.subchannels=4",
        ],
        dir,
        Some("2"),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let summary = fs::read_to_string(dir.join("big/summary.json")).unwrap();
    assert!(
        summary.contains("\"policy\": \"search-ranked\""),
        "{summary}"
    );
}

/// `ntnsim run scenarios/paper.ron` with `extra` flags, 60 slots; the summary.
fn paper_run(dir: &Path, out: &str, extra: &[&str]) -> serde_json::Value {
    let scenario = crate::common::scenario("paper.ron");
    let mut args = vec!["run", scenario.as_str(), "--out", out, "--quiet"];
    args.extend_from_slice(&["--set", "world.horizon_slots=60"]);
    args.extend_from_slice(extra);
    let o = ntnsim_in(&args, dir, Some("2"));
    assert!(o.status.success(), "{}", stderr(&o));
    serde_json::from_str(&fs::read_to_string(dir.join(out).join("summary.json")).unwrap()).unwrap()
}

#[test]
fn the_shipped_shared_policy_runs_on_the_paper_scenario_and_at_other_sizes() {
    // policies/paper-shared is what the README's main command runs. The same seed, so the
    // comparison with greedy is paired (and deterministic): a regression of the decoding or
    // of the networks' features would show here first.
    let tmp = scratch();
    let dir = tmp.path();
    let policy = crate::common::root().join("policies").join("paper-shared");
    let policy = policy.display().to_string();
    let shared = paper_run(dir, "shared", &["--policy", &policy]);
    let greedy = paper_run(dir, "greedy", &[]);
    assert_eq!(shared["policy"], "search-ranked");
    let aoi = |s: &serde_json::Value| s["mean_slot_aoi"].as_f64().unwrap();
    assert!(
        aoi(&shared) < 0.9 * aoi(&greedy),
        "{} vs {}",
        aoi(&shared),
        aoi(&greedy)
    );
    let other = [
        "--set",
        "world.users.count=13",
        "--set",
        "world.uavs.count=3",
    ];
    let mut args = vec!["--policy", policy.as_str()];
    args.extend_from_slice(&other);
    assert!(aoi(&paper_run(dir, "other", &args)).is_finite());
}

#[test]
fn a_search_too_large_for_the_machine_is_refused_before_it_runs() {
    // 4096 pairs of ~8.8 M weights (two 1024-unit layers per actor) would need ~400 GiB.
    let tmp = scratch();
    let o = ntnsim_in(
        &[
            "train",
            &crate::common::scenario("paper_train.ron"),
            "--algo",
            "search",
            "--episodes",
            "1",
            "--out",
            "big",
            "--quiet",
            "--set",
            "learn.search.population=4096",
            "--set",
            "learn.actor_hidden=[1024,1024]",
        ],
        tmp.path(),
        Some("2"),
    );
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("learn.search.population: 4096 pairs"),
        "{}",
        stderr(&o)
    );
    assert!(!tmp.path().join("big/episodes.csv").exists());
}
