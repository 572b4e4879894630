//! What a cluster user is given besides scripts/slurm-test (which runs a real Slurm): the
//! plan of a sweep (`sweep --plan`), and the Kubernetes indexed job of `scripts/k8s/`, checked
//! against the fields an indexed job needs and dry-run here: its container's command, run with
//! each `JOB_COMPLETION_INDEX` as the pods would, then merged, gives the one-machine sweep.

use std::fs;
use std::path::Path;
use std::process::Command;

use crate::common::{ntnsim_in, root, scenario, scratch, stderr};

fn ntnsim(args: &[&str], dir: &Path) -> std::process::Output {
    ntnsim_in(args, dir, Some("1"))
}

#[test]
fn a_plan_counts_the_runs_and_suggests_arrays_without_writing() {
    let tmp = scratch();
    let dir = tmp.path();
    let s = scenario("fig_uav_power.ron");
    let o = ntnsim(&["sweep", &s, "--plan", "--plan-samples", "2"], dir);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = String::from_utf8_lossy(&o.stdout);
    // 7 powers × 5 replications.
    assert!(
        text.starts_with("fig_uav_power: 35 runs; timed here"),
        "{text}"
    );
    assert!(
        text.contains("run 0: ") && text.contains("run 34: "),
        "{text}"
    );
    assert!(text.contains("tasks of about 10 min"), "{text}");
    assert_eq!(
        fs::read_dir(dir).expect("the folder").count(),
        0,
        "a plan writes nothing"
    );
    let o = ntnsim(
        &["sweep", &s, "--plan", "--plan-samples", "1", "--json"],
        dir,
    );
    let plan: serde_json::Value = serde_json::from_slice(&o.stdout).expect("JSON");
    assert_eq!(plan["runs"], 35);
    assert_eq!(plan["timed_indices"], serde_json::json!([0]));
    assert_eq!(plan["suggestions"].as_array().map(Vec::len), Some(2));
    let o = ntnsim(&["sweep", &s, "--plan", "--shard", "0/2"], dir);
    assert_eq!(
        o.status.code(),
        Some(2),
        "--plan runs nothing, so a shard is refused"
    );
}

fn manifest() -> serde_json::Value {
    let path = root().join("scripts/k8s/sweep-job.json");
    serde_json::from_str(&fs::read_to_string(&path).expect("the manifest")).expect("JSON")
}

/// The manifest's container command (`sh -c TEXT`): its text.
fn pod_command(job: &serde_json::Value) -> String {
    let container = &job["spec"]["template"]["spec"]["containers"][0];
    let command = container["command"].as_array().expect("a command list");
    assert_eq!(
        command[..2],
        [serde_json::json!("sh"), serde_json::json!("-c")]
    );
    command[2].as_str().expect("the shell text").to_owned()
}

#[test]
fn the_kubernetes_job_is_an_indexed_job_whose_indices_are_its_shards() {
    let job = manifest();
    assert_eq!(job["apiVersion"], "batch/v1");
    assert_eq!(job["kind"], "Job");
    let spec = &job["spec"];
    assert_eq!(
        spec["completionMode"], "Indexed",
        "JOB_COMPLETION_INDEX exists only there"
    );
    let completions = spec["completions"].as_u64().expect("completions");
    assert!(spec["parallelism"].as_u64().expect("parallelism") <= completions);
    // A failed pod reruns its index only, which resumes its shard.
    assert!(spec["backoffLimitPerIndex"].as_u64().is_some());
    let pod = &spec["template"]["spec"];
    assert!(["Never", "OnFailure"].contains(&pod["restartPolicy"].as_str().expect("a policy")));
    let text = pod_command(&job);
    assert!(
        text.contains(&format!("--shard ${{JOB_COMPLETION_INDEX}}/{completions}")),
        "{text}: the shard count must be the completions"
    );
    assert!(
        text.contains("--out /shared/shards/${JOB_COMPLETION_INDEX}"),
        "{text}"
    );
    let mount = &pod["containers"][0]["volumeMounts"][0];
    assert_eq!(mount["mountPath"], "/shared");
    assert_eq!(pod["volumes"][0]["name"], mount["name"]);
}

#[test]
fn the_pods_commands_merged_are_the_one_machine_sweep() {
    let tmp = scratch();
    let dir = tmp.path();
    let job = manifest();
    let completions = job["spec"]["completions"].as_u64().expect("completions");
    // What each pod runs, with the image's paths made this checkout's and a small horizon.
    let bin = env!("CARGO_BIN_EXE_ntnsim");
    let text = pod_command(&job)
        .replacen("ntnsim sweep ", &format!("{bin} sweep "), 1)
        .replace("scenarios/", &format!("{}/scenarios/", root().display()))
        .replace("/shared/", &format!("{}/", dir.display()))
        + " --set world.horizon_slots=20 --set sweep.replications=1";
    for index in 0..completions {
        let o = Command::new("sh")
            .args(["-c", &text])
            .env("JOB_COMPLETION_INDEX", index.to_string())
            .env("RAYON_NUM_THREADS", "1")
            .output()
            .expect("sh runs");
        assert!(o.status.success(), "index {index}: {}", stderr(&o));
    }
    let shards: Vec<String> = (0..completions).map(|i| format!("shards/{i}")).collect();
    let mut args = vec!["merge"];
    args.extend(shards.iter().map(String::as_str));
    args.extend(["--out", "merged", "-q"]);
    let o = ntnsim(&args, dir);
    assert!(o.status.success(), "{}", stderr(&o));
    let s = scenario("fig_hap_cpu.ron");
    let o = ntnsim(
        &[
            "sweep",
            &s,
            "--set",
            "world.horizon_slots=20",
            "--set",
            "sweep.replications=1",
            "--out",
            "single",
            "-q",
        ],
        dir,
    );
    assert!(o.status.success(), "{}", stderr(&o));
    for name in ["sweep.csv", "sweep.ron"] {
        assert_eq!(
            fs::read(dir.join("merged").join(name)).expect("merged"),
            fs::read(dir.join("single").join(name)).expect("single"),
            "{name}"
        );
    }
}
