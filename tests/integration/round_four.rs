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
