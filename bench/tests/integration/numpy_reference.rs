//! The numpy reference of `bench noma --reference numpy`: skipped with the reason where it
//! cannot run, checked against ntnsim's rates link by link where it runs — a reference that
//! computes something else is reported as different, not timed as the same work.

use std::path::Path;

use crate::fake_python;
use ntnsim_bench::noma::{
    DEFAULT_PYTHON, NumpyJob, NumpyNoma, NumpyReference, paper_like_links, run,
};

/// 8 users, 2 UAVs, 2 subchannels: both UAVs' cells full, 16 links.
const SIZE: (usize, usize, usize) = (8, 2, 2);

fn reference(python: &str) -> NumpyReference {
    let (users, uavs, subchannels) = SIZE;
    let job = NumpyJob { python, calls: 3 };
    let report = run(users, uavs, subchannels, (10, 1), Some(job)).expect("the benchmark runs");
    report.reference.expect("a reference was asked for")
}

fn measured(r: NumpyReference) -> NumpyNoma {
    match r {
        NumpyReference::Measured(m) => m,
        NumpyReference::Skipped(why) => panic!("expected a measurement, skipped: {why}"),
    }
}

fn skipped(r: NumpyReference) -> String {
    match r {
        NumpyReference::Skipped(why) => why,
        NumpyReference::Measured(m) => panic!("expected a skip, measured {m:?}"),
    }
}

/// A stand-in "Python" whose probe passes and whose script prints `report`.
fn printing(dir: &Path, report: &str) -> String {
    fake_python(
        dir,
        &format!("[ \"$1\" = \"-c\" ] && exit 0\ncat > /dev/null\necho '{report}'"),
    )
}

/// A report of `links` links, every rate and SINR `value`, every outage `outage`.
fn report_of(links: usize, value: f64, outage: bool) -> String {
    let list = |v: String| vec![v; links].join(",");
    format!(
        r#"{{"numpy": "fake", "seconds_per_call": 0.001, "rate_bps": [{r}], "sinr_plan": [{r}], "sinr_true": [{r}], "outage": [{o}]}}"#,
        r = list(format!("{value:?}")),
        o = list(outage.to_string()),
    )
}

#[test]
fn a_missing_python_or_numpy_is_a_skip_that_names_it() {
    let why = skipped(reference("/nonexistent/python3"));
    assert!(
        why.contains("/nonexistent/python3 could not be started"),
        "{why}"
    );
    let dir = tempfile::tempdir().expect("a temporary folder");
    let why = skipped(reference(&fake_python(dir.path(), "exit 1")));
    assert!(
        why.contains("has no numpy") && why.contains("NTNSIM_NUMPY_PYTHON"),
        "{why}"
    );
}

#[test]
fn a_reference_that_computes_something_else_is_reported_so() {
    let (users, uavs, subchannels) = SIZE;
    let links = paper_like_links(users, uavs, subchannels, 1)
        .expect("links")
        .links
        .len();
    assert_eq!(links, 16);
    let dir = tempfile::tempdir().expect("a temporary folder");
    // Every rate zero and every link in outage: nothing like ntnsim's (no link of this grid
    // is in outage with perfect CSI).
    let wrong = measured(reference(&printing(
        dir.path(),
        &report_of(links, 0.0, true),
    )));
    assert_eq!(wrong.max_relative_difference, 1.0, "{wrong:?}");
    assert_eq!(wrong.outages_differ, links, "{wrong:?}");
    assert_eq!(wrong.calls_per_sec, 1000.0);
    // A report of another grid's size cannot be compared at all.
    let why = skipped(reference(&printing(dir.path(), &report_of(3, 1.0, false))));
    assert!(why.contains("3 links' rates for 16 links"), "{why}");
}

/// Where this machine's Python has numpy, the script computes ntnsim's rates and SINRs to
/// rounding and the same outages (skipped, and said, where numpy is missing; the Python
/// suite runs it with its own numpy).
#[test]
fn the_script_computes_ntnsims_rates_where_numpy_is_installed() {
    let python = std::env::var("NTNSIM_NUMPY_PYTHON").unwrap_or_else(|_| DEFAULT_PYTHON.into());
    let r = reference(&python);
    if let NumpyReference::Skipped(why) = &r {
        eprintln!("skipped: {why}");
        return;
    }
    let m = measured(r);
    assert!(m.max_relative_difference <= 1e-12, "{m:?}");
    assert_eq!(m.outages_differ, 0, "{m:?}");
    assert!(m.calls_per_sec > 0.0 && m.speedup > 0.0, "{m:?}");
}
