//! The PyTorch reference of `bench train --reference torch`: skipped with the reason where it
//! cannot run, measured where it can (Debian's `python3-torch`, if this machine has it).

use std::os::unix::fs::PermissionsExt;
use std::path::Path;

use ntnsim_bench::torch::{DEFAULT_PYTHON, Reference, TorchJob, measure};

/// A stand-in "Python" that runs `body` as a shell script.
fn fake_python(dir: &Path, body: &str) -> String {
    let path = dir.join("python");
    std::fs::write(&path, format!("#!/bin/sh\n{body}\n")).expect("write the stand-in");
    std::fs::set_permissions(&path, std::fs::Permissions::from_mode(0o755)).expect("chmod");
    path.to_string_lossy().into_owned()
}

/// Two agents of tiny networks' inputs, one update, one run.
const TINY: TorchJob<'static> = TorchJob {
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

/// Where this machine has Debian's torch, the script runs and reports a time for every
/// thread count it tried (skipped, and said, where it does not).
#[test]
fn the_script_measures_where_torch_is_installed() {
    let python = std::env::var("NTNSIM_TORCH_PYTHON").unwrap_or_else(|_| DEFAULT_PYTHON.into());
    match measure(&python, &TINY) {
        Reference::Measured(r) => {
            assert!(r.ms_per_update > 0.0 && r.ms_per_update.is_finite());
            assert!(r.ms_by_threads.contains_key("1"), "{r:?}");
            let best = r
                .ms_by_threads
                .values()
                .copied()
                .fold(f64::INFINITY, f64::min);
            assert_eq!(r.ms_per_update, best, "the fastest count is reported");
        }
        Reference::Skipped(why) => eprintln!("skipped: {why}"),
    }
}
