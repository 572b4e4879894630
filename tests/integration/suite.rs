//! `ntnsim suite` and `ntnsim train-generalist` as a user runs them: the shipped suite's
//! regimes play with the shipped generalist, a tiny suite trains, resumes and plays as a
//! policy, and bad input gets exit code 2 with a message that names it.

use std::fs;
use std::path::Path;
use std::process::Output;

use crate::common::{ntnsim_in, root, scenario, scratch, stderr};

fn ntnsim(args: &[&str], dir: &Path) -> Output {
    ntnsim_in(args, dir, Some("2"))
}

fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

#[test]
fn the_shipped_suite_plays_the_shipped_generalist() {
    let suite = root().join("suites/regimes.ron").display().to_string();
    let args = [
        "suite",
        &suite,
        "--regime",
        "users-5",
        "--regime",
        "radio-power-0.05",
        "--seeds",
        "2",
        "--policy",
        "generalist",
    ];
    let o = ntnsim(&args, &root());
    assert!(o.status.success(), "{}", stderr(&o));
    let text = stdout(&o);
    assert!(
        text.contains("users-5:") && text.contains("radio-power-0.05:"),
        "{text}"
    );
    assert!(
        text.contains("generalist: below the best classical in"),
        "{text}"
    );
    let mut json_args = args.to_vec();
    json_args.push("--json");
    let a = ntnsim(&json_args, &root());
    let b = ntnsim_in(&json_args, &root(), Some("1"));
    assert!(a.status.success(), "{}", stderr(&a));
    assert_eq!(a.stdout, b.stdout, "the same bytes at 1 and 2 threads");
    let o = ntnsim(&["suite", &suite, "--regime", "nowhere"], &root());
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("no regime \"nowhere\"") && stderr(&o).contains("paper"));
    // The generalist plays any scenario as a policy.
    let dir = scratch();
    let out = dir.path().join("run");
    let smoke = scenario("smoke.ron");
    let o = ntnsim(
        &[
            "run",
            &smoke,
            "--policy",
            "generalist",
            "--out",
            out.to_str().unwrap(),
            "-q",
        ],
        dir.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let summary = fs::read_to_string(out.join("summary.json")).unwrap();
    assert!(summary.contains("\"policy\": \"generalist\""), "{summary}");
}

#[test]
fn a_tiny_suite_trains_resumes_and_plays() {
    let dir = scratch();
    let smoke = scenario("smoke.ron");
    let text = format!(
        "(name: \"tiny\", regimes: [(name: \"six\", scenario: {smoke:?}), (name: \"three\", scenario: {smoke:?}, set: [\"world.users.count=3\"])],\n generalist: (hidden: 3, population: 2, episodes: 2),\n training: (generations: 3, validate_every: 1, validation_seeds: 2))\n"
    );
    let suite = dir.path().join("tiny.ron");
    fs::write(&suite, text).unwrap();
    let suite = suite.to_str().unwrap();
    let o = ntnsim(
        &[
            "train-generalist",
            suite,
            "--out",
            "g",
            "--generations",
            "2",
        ],
        dir.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("generation      2"), "{}", stderr(&o));
    for file in [
        "index.json",
        "state.json",
        "curve.csv",
        "suite.ron",
        ".ntnsim",
    ] {
        assert!(dir.path().join("g").join(file).is_file(), "{file}");
    }
    let o = ntnsim(&["train-generalist", suite, "--out", "g"], dir.path());
    assert_eq!(o.status.code(), Some(2), "an existing folder is refused");
    let o = ntnsim(
        &["train-generalist", suite, "--out", "g", "--resume", "-q"],
        dir.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let curve = fs::read_to_string(dir.path().join("g/curve.csv")).unwrap();
    assert_eq!(
        curve.lines().count(),
        4,
        "a header and three generations: {curve}"
    );
    let o = ntnsim(
        &[
            "suite",
            suite,
            "--policy",
            "g",
            "--seeds",
            "3",
            "--markdown",
        ],
        dir.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stdout(&o).contains("| six | yes |"), "{}", stdout(&o));
    // An edited index.json is refused, naming the file.
    fs::write(dir.path().join("g/index.json"), "{\"format\": 1}").unwrap();
    let o = ntnsim(&["run", &smoke, "--policy", "g", "--out", "r"], dir.path());
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("index.json"), "{}", stderr(&o));
    // A suite with a syntax error is located.
    fs::write(
        dir.path().join("bad.ron"),
        "(name: \"x\", regimes: [(name: )])",
    )
    .unwrap();
    let o = ntnsim(&["suite", "bad.ron"], dir.path());
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("bad.ron:1:"), "{}", stderr(&o));
}
