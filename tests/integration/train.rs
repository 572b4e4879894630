//! Training from the command line: outputs, reproducibility at 1 and 2 threads, resuming, and a
//! checkpoint used as a policy (and refused when it does not fit).

use std::fs;
use std::path::Path;
use std::process::Output;

use crate::common::{ntnsim_in, root, scratch};

fn ntnsim(args: &[&str], dir: &Path, threads: &str) -> Output {
    ntnsim_in(args, dir, Some(threads))
}

/// A tiny training setup: 4 users, 8-slot episodes, 16-unit networks.
const TINY: [&str; 12] = [
    "--set",
    "world.horizon_slots=8",
    "--set",
    "world.users.count=4",
    "--set",
    "learn.actor_hidden=[16]",
    "--set",
    "learn.critic_hidden=[16]",
    "--set",
    "learn.warmup=8",
    "--set",
    "learn.batch=8",
];

fn train(dir: &Path, out: &str, episodes: &str, threads: &str, extra: &[&str]) -> Output {
    let scenario = root()
        .join("scenarios")
        .join("train_small.ron")
        .display()
        .to_string();
    let mut args = vec![
        "train",
        scenario.as_str(),
        "--episodes",
        episodes,
        "--out",
        out,
        "--quiet",
        "--eval-episodes",
        "1",
        "--checkpoint-every",
        "2",
    ];
    args.extend_from_slice(&TINY);
    args.extend_from_slice(extra);
    ntnsim(&args, dir, threads)
}

/// Runs the tiny scenario with the policy in `policy` into `run/`; the summary.
fn run_with_policy(dir: &Path, policy: &str) -> String {
    let scenario = root().join("scenarios").join("train_small.ron");
    let scenario = scenario.display().to_string();
    let mut run = vec!["run", scenario.as_str(), "--policy", policy];
    run.extend_from_slice(&["--out", "run", "--force", "--quiet"]);
    run.extend_from_slice(&TINY);
    let o = ntnsim(&run, dir, "2");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    fs::read_to_string(dir.join("run/summary.json")).unwrap()
}

#[test]
fn training_is_reproducible_resumable_and_usable() {
    let tmp = scratch();
    let dir = tmp.path();
    for (out, threads) in [("a", "1"), ("b", "2")] {
        let o = train(dir, out, "3", threads, &["--algo", "vfrl"]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    }
    for f in [
        "episodes.csv",
        "evaluation.json",
        "learning_curve.png",
        "learning_curve.svg",
        "final/checkpoint.json",
        "final/weights.safetensors",
        "checkpoints/episode-00002/weights.safetensors",
    ] {
        assert!(dir.join("a").join(f).exists(), "{f} missing");
    }
    let rows = fs::read_to_string(dir.join("a/episodes.csv")).unwrap();
    assert_eq!(rows.lines().count(), 1 + 3);
    // Bit-identical weights at 1 and 2 threads.
    assert_eq!(
        fs::read(dir.join("a/final/weights.safetensors")).unwrap(),
        fs::read(dir.join("b/final/weights.safetensors")).unwrap()
    );
    assert_eq!(
        fs::read(dir.join("a/episodes.csv")).unwrap(),
        fs::read(dir.join("b/episodes.csv")).unwrap()
    );
    // Resume from episode 2 up to 4.
    let o = train(
        dir,
        "a",
        "4",
        "2",
        &["--algo", "vfrl", "--resume", "a/checkpoints/episode-00002"],
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let rows = fs::read_to_string(dir.join("a/episodes.csv")).unwrap();
    assert_eq!(rows.lines().count(), 1 + 4, "{rows}");
    assert!(
        fs::read_to_string(dir.join("a/final/checkpoint.json"))
            .unwrap()
            .contains("\"episode\": 4")
    );
    // The checkpoint is a policy.
    let summary = run_with_policy(dir, "a/final");
    assert!(summary.contains("\"policy\": \"vfrl\""), "{summary}");
    // A checkpoint for other sizes is refused, naming both.
    let scenario = root().join("scenarios").join("train_small.ron");
    let scenario = scenario.display().to_string();
    let mut other = vec![
        "run",
        scenario.as_str(),
        "--policy",
        "a/final",
        "--out",
        "other",
    ];
    other.extend_from_slice(&TINY);
    other.extend_from_slice(&["--set", "world.users.count=5"]);
    let o = ntnsim(&other, dir, "2");
    assert_eq!(o.status.code(), Some(2));
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(
        e.contains("do not match the scenario") && e.contains("the checkpoint's"),
        "{e}"
    );
    // A missing checkpoint too.
    let mut missing = vec![
        "run",
        scenario.as_str(),
        "--policy",
        "nowhere",
        "--out",
        "m",
    ];
    missing.extend_from_slice(&TINY);
    let o = ntnsim(&missing, dir, "2");
    assert_eq!(o.status.code(), Some(2));
    // A typo or a missing folder is refused at the flag, with the valid names listed.
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("\"nowhere\"") && err.contains("greedy, random, full_power"),
        "{err}"
    );
}

#[test]
fn the_training_benchmark_is_thread_count_independent() {
    let tmp = scratch();
    let dir = tmp.path();
    let args = [
        "bench",
        "train",
        "--batch",
        "8",
        "--obs",
        "12",
        "--act",
        "3",
        "--agents",
        "2",
        "--updates",
        "5",
        "--runs",
        "1",
        "--json",
    ];
    let digest = |args: &[&str], threads| {
        let o = ntnsim(args, dir, threads);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        (v["networks"].clone(), v["weights_digest"].clone())
    };
    let mlp = digest(&args, "1");
    assert_eq!(mlp.0, "mlp");
    assert_eq!(mlp, digest(&args, "2"));
    // The shared networks (their gathers and head sums are ntnsim's own operations, with
    // their own backward passes) over the paper scenario's agents.
    let shared = [
        "bench",
        "train",
        "--shared",
        "4",
        "--batch",
        "2",
        "--updates",
        "2",
        "--runs",
        "1",
        "--json",
    ];
    let one = digest(&shared, "1");
    assert_eq!(one.0, "shared 4");
    assert_eq!(one, digest(&shared, "2"));
    let o = ntnsim(
        &["bench", "train", "--shared", "4", "--reference", "torch"],
        dir,
        "1",
    );
    assert_eq!(o.status.code(), Some(2));
}

/// Trains 3 episodes guided by `guide` (a JSON `GuideConfig`), selecting every episode, into
/// `a` at 1 thread and `b` at 2, and checks that `files` are the same bytes in both; the
/// arguments, for further calls.
fn guided_at_1_and_2_threads(dir: &Path, guide: &str, files: &[&str]) -> Vec<String> {
    let guided: Vec<String> = [
        "--set",
        &format!("learn.guide={guide}"),
        "--select-every",
        "1",
        "--select-episodes",
        "1",
    ]
    .map(String::from)
    .to_vec();
    let args: Vec<&str> = guided.iter().map(String::as_str).collect();
    for (out, threads) in [("a", "1"), ("b", "2")] {
        let o = train(dir, out, "3", threads, &args);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    }
    for f in files {
        assert_eq!(
            fs::read(dir.join("a").join(f)).unwrap(),
            fs::read(dir.join("b").join(f)).unwrap(),
            "{f} differs between 1 and 2 threads"
        );
    }
    guided
}

#[test]
fn guided_training_selects_and_exports_a_residual_policy() {
    let tmp = scratch();
    let dir = tmp.path();
    let guided = guided_at_1_and_2_threads(
        dir,
        r#"{"mode":"Residual","demo_episodes":1,"pretrain_updates":4}"#,
        &[
            "policy/weights.safetensors",
            "episodes.csv",
            "best/score.json",
        ],
    );
    for f in [
        "best/score.json",
        "best/weights.safetensors",
        "policy/checkpoint.json",
    ] {
        assert!(dir.join("a").join(f).exists(), "{f} missing");
    }
    // The policy holds the actors alone: smaller than the full checkpoint.
    let size = |f: &str| fs::metadata(dir.join("a").join(f)).unwrap().len();
    assert!(size("policy/weights.safetensors") * 3 < size("final/weights.safetensors"));
    let evaluation = fs::read_to_string(dir.join("a/evaluation.json")).unwrap();
    assert!(evaluation.contains("\"policy\": \"best\""), "{evaluation}");
    // Validation scores are in the episodes' table (episode 1 is the demonstrator's).
    let rows = fs::read_to_string(dir.join("a/episodes.csv")).unwrap();
    let column = rows
        .lines()
        .next()
        .unwrap()
        .split(',')
        .position(|c| c == "validation_mean_slot_aoi")
        .expect("a validation column");
    let validation = |row: usize| {
        rows.lines()
            .nth(row)
            .unwrap()
            .split(',')
            .nth(column)
            .unwrap()
    };
    assert_eq!(validation(1), "", "{rows}");
    assert!(validation(2).parse::<f64>().is_ok(), "{rows}");
    // It runs as a policy, the residual over greedy.
    let summary = run_with_policy(dir, "a/policy");
    assert!(
        summary.contains("\"policy\": \"maddpg+greedy\""),
        "{summary}"
    );
    // A policy cannot resume training; a full checkpoint can be exported to one.
    let o = train(
        dir,
        "a",
        "4",
        "1",
        &[&guided[0], &guided[1], "--resume", "a/policy"],
    );
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("holds only the actors"));
    let o = ntnsim(
        &["export", "a/final", "--out", "exported", "--quiet"],
        dir,
        "1",
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let exported = fs::read_to_string(dir.join("exported/checkpoint.json")).unwrap();
    assert!(exported.contains("\"actors_only\": true"));
    let o = ntnsim(&["export", "a/final", "--out", "exported"], dir, "1");
    assert_eq!(
        o.status.code(),
        Some(2),
        "an existing folder is not overwritten"
    );
}

#[test]
fn priority_guided_training_is_reproducible_and_runs_as_a_policy() {
    let tmp = scratch();
    let dir = tmp.path();
    guided_at_1_and_2_threads(
        dir,
        r#"{"mode":"Priority","priority_slots":100.0,"demo_episodes":1,"pretrain_updates":4}"#,
        &[
            "policy/weights.safetensors",
            "final/weights.safetensors",
            "episodes.csv",
            "best/score.json",
        ],
    );
    // The policy runs as greedy with learned priorities; the actors were updated once the
    // demonstration was over (an actor loss is logged only then).
    let summary = run_with_policy(dir, "a/final");
    assert!(
        summary.contains("\"policy\": \"maddpg+greedy-priority\""),
        "{summary}"
    );
    let rows = fs::read_to_string(dir.join("a/episodes.csv")).unwrap();
    let last = rows.lines().last().unwrap();
    let actor_loss = last.split(',').nth(6).unwrap_or_default();
    assert!(!actor_loss.is_empty() && actor_loss != "0.0", "{rows}");
}

#[test]
fn curves_of_several_trainings_share_one_chart() {
    let tmp = scratch();
    let dir = tmp.path();
    for (out, algo) in [("maddpg", "maddpg"), ("vfrl", "vfrl")] {
        let o = train(dir, out, "2", "1", &["--algo", algo]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    }
    // A training still running has no evaluation yet: its curve is drawn all the same.
    fs::create_dir_all(dir.join("running")).unwrap();
    fs::copy(
        dir.join("maddpg/episodes.csv"),
        dir.join("running/episodes.csv"),
    )
    .unwrap();
    let o = ntnsim(
        &[
            "curves", "maddpg", "vfrl", "running", "--out", "both", "--quiet",
        ],
        dir,
        "1",
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let svg = fs::read_to_string(dir.join("both.svg")).unwrap();
    for label in [
        "MADDPG (maddpg) training",
        "P2P-VFRL (vfrl) trained policy",
        "running (in progress) training",
        "greedy",
        "random",
    ] {
        assert!(svg.contains(label), "{label} missing from the chart");
    }
    assert!(dir.join("both.png").exists());
    // A folder that is not a training's is an input error naming the file.
    fs::create_dir_all(dir.join("empty")).unwrap();
    let o = ntnsim(&["curves", "empty", "--out", "x"], dir, "1");
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("episodes.csv"));
}

#[test]
fn the_shipped_policy_runs_on_the_paper_scenario() {
    // policies/paper-maddpg is what the README's main command runs: it must keep fitting the
    // paper scenario's observation and action sizes as the code changes.
    let tmp = scratch();
    let dir = tmp.path();
    let policy = root().join("policies").join("paper-maddpg");
    let meta = fs::read_to_string(policy.join("checkpoint.json")).unwrap();
    assert!(meta.contains("\"actors_only\": true"), "{meta}");
    let size = fs::metadata(policy.join("weights.safetensors"))
        .unwrap()
        .len();
    assert!(size < 4 << 20, "the shipped policy is {size} bytes");
    let scenario = root().join("scenarios").join("paper.ron");
    let o = ntnsim(
        &[
            "run",
            &scenario.display().to_string(),
            "--policy",
            &policy.display().to_string(),
            "--set",
            "world.horizon_slots=5",
            "--out",
            "run",
            "--quiet",
        ],
        dir,
        "2",
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let summary = fs::read_to_string(dir.join("run/summary.json")).unwrap();
    assert!(
        summary.contains("\"policy\": \"maddpg+greedy-priority\""),
        "{summary}"
    );
}

#[test]
fn a_policy_selected_before_any_update_is_still_a_full_checkpoint() {
    // With a warm-up longer than the run, the actors are scored (and kept) before any update:
    // the optimisers have no moments yet, and `best/` must still load as a trainer.
    let tmp = scratch();
    let dir = tmp.path();
    let extra = ["--set", "learn.warmup=1000", "--select-every", "1"];
    let o = train(dir, "a", "2", "1", &extra);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let evaluation = fs::read_to_string(dir.join("a/evaluation.json")).unwrap();
    assert!(evaluation.contains("\"policy\": \"best\""), "{evaluation}");
    let o = ntnsim(&["export", "a/best", "--out", "p", "--quiet"], dir, "1");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    // Training afresh into the folder (--force) forgets the older run's best.
    let o = train(dir, "a", "2", "1", &["--force"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(!dir.join("a/best").exists());
    let evaluation = fs::read_to_string(dir.join("a/evaluation.json")).unwrap();
    assert!(evaluation.contains("\"policy\": \"final\""), "{evaluation}");
}

#[test]
fn a_training_can_start_from_another_trainings_actors() {
    let tmp = scratch();
    let dir = tmp.path();
    let o = train(dir, "a", "2", "2", &[]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    // No update in b's one episode (a warm-up longer than it): its actors are a's, exactly.
    let from_a = ["--init-actors", "a/final", "--set", "learn.warmup=1000"];
    let o = train(dir, "b", "1", "2", &from_a);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let aoi = |policy: &str| -> f64 {
        let s: serde_json::Value = serde_json::from_str(&run_with_policy(dir, policy)).unwrap();
        s["mean_slot_aoi"].as_f64().unwrap()
    };
    assert_eq!(aoi("a/final"), aoi("b/final"));
    let note = fs::read_to_string(dir.join("b/initial-actors.txt")).unwrap();
    assert!(note.contains("a/final"), "{note}");
    // The paper-size shared actors cannot start the tiny scenario's MLPs.
    let shared = root().join("policies").join("paper-shared");
    let o = train(
        dir,
        "c",
        "1",
        "2",
        &["--init-actors", &shared.display().to_string()],
    );
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("do not match the scenario"), "{err}");
    assert!(!dir.join("c/final").exists());
    let both = ["--init-actors", "a/final", "--resume", "a/final"];
    assert_eq!(train(dir, "d", "3", "2", &both).status.code(), Some(2));
}
