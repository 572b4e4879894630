//! The PyTorch reference of `bench train --reference torch`: skipped with the reason where it
//! cannot run, measured where it can (Debian's `python3-torch`, if this machine has it).

use std::path::Path;

use crate::fake_python;
use ntnsim_bench::torch::{DEFAULT_PYTHON, Reference, Script, TorchJob, measure};

/// Two agents of tiny networks' inputs, one update, one run.
const TINY: TorchJob<'static> = TorchJob {
    script: Script::Maddpg,
    obs_sizes: &[4, 3],
    act_sizes: &[2, 1],
    batch: 2,
    updates: 1,
    runs: 1,
};

fn skipped(reference: Reference) -> String {
    match reference {
        Reference::Skipped(why) => why,
        Reference::Measured(r) => panic!("expected a skip, measured {r:?}"),
    }
}

/// Checks that a stand-in Python running `body` (in `dir`) is skipped with a reason that
/// holds every one of `words`.
fn skip_reason_of(dir: &Path, body: &str, words: &[&str]) {
    let why = skipped(measure(&fake_python(dir, body), &TINY));
    assert!(words.iter().all(|w| why.contains(w)), "{why}");
}

#[test]
fn a_missing_python_is_a_skip_that_names_it() {
    let why = skipped(measure("/nonexistent/python3", &TINY));
    assert!(
        why.contains("/nonexistent/python3 could not be started"),
        "{why}"
    );
}

#[test]
fn a_python_without_torch_is_a_skip_that_says_how_to_install_it() {
    let dir = tempfile::tempdir().expect("a temporary folder");
    skip_reason_of(dir.path(), "exit 1", &["has no torch", "python3-torch"]);
}

#[test]
fn a_script_that_fails_or_prints_no_report_is_a_skip_with_its_words() {
    let dir = tempfile::tempdir().expect("a temporary folder");
    // The probe (`-c "import torch"`) passes; the script itself fails.
    skip_reason_of(
        dir.path(),
        r#"[ "$1" = "-c" ] && exit 0; echo "boom: no BLAS" >&2; exit 3"#,
        &["the PyTorch script failed: boom: no BLAS"],
    );
    skip_reason_of(
        dir.path(),
        r#"[ "$1" = "-c" ] && exit 0; echo "not json""#,
        &["printed no report", "not json"],
    );
}

/// Where this machine has Debian's torch, each script runs and reports a time for every
/// thread count it tried, and the two compute the same update: their actors' weights move by
/// the same amount, to rounding (skipped, and said, where torch is missing).
#[test]
fn the_scripts_measure_the_same_work_where_torch_is_installed() {
    let python = std::env::var("NTNSIM_TORCH_PYTHON").unwrap_or_else(|_| DEFAULT_PYTHON.into());
    let job = TorchJob { updates: 5, ..TINY };
    let tuned = TorchJob {
        script: Script::Tuned,
        ..job
    };
    let (Reference::Measured(a), Reference::Measured(b)) =
        (measure(&python, &job), measure(&python, &tuned))
    else {
        eprintln!("skipped: {python} has no torch");
        return;
    };
    assert_eq!(
        (a.script.as_str(), b.script.as_str()),
        ("torch_maddpg.py", "torch_ddpg.py --all")
    );
    let (x, y) = (
        a.actor_weight_change.unwrap(),
        b.actor_weight_change.unwrap(),
    );
    assert!(x > 0.0 && (x - y).abs() <= 1e-3 * x, "{x} vs {y}");
    for r in [a, b] {
        assert!(r.ms_by_threads.contains_key("1"), "{r:?}");
        let best = r
            .ms_by_threads
            .values()
            .copied()
            .fold(f64::INFINITY, f64::min);
        assert_eq!(r.ms_per_update, best, "the fastest count is reported");
    }
}
