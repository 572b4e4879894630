//! The report's claims re-derived from the per-seed files published beside it, with the
//! arithmetic written here rather than the report's: every two-point change of `claims.csv`
//! (`ours` = "d ± se %") is the mean paired change of `claim_runs.csv`'s AoIs from its first
//! point to its second, in percent of the first point's mean AoI, its standard error the
//! paired differences' sample standard deviation over √n; and it is **flat** exactly when
//! |d| ≤ 2 se.

use std::collections::BTreeMap;
use std::path::Path;

fn records(path: &Path) -> Vec<csv::StringRecord> {
    let mut reader = csv::Reader::from_path(path).expect("a per-seed file");
    reader.records().map(|r| r.expect("a CSV record")).collect()
}

/// "−3.68 ± 1.31 %" as (−3.68, 1.31); anything else is not a change.
fn change(text: &str) -> Option<(f64, f64)> {
    let rest = text.strip_suffix(" %")?;
    let (d, se) = rest.split_once(" ± ")?;
    let d = match d.strip_prefix('−') {
        Some(v) => -v.parse::<f64>().ok()?,
        None => d.strip_prefix('+')?.parse().ok()?,
    };
    Some((d, se.parse().ok()?))
}

/// The paired change `to − from` in percent of `from`'s mean, and its standard error.
fn paired_percent(from: &[f64], to: &[f64]) -> (f64, f64) {
    let n = from.len() as f64;
    let diffs: Vec<f64> = to.iter().zip(from).map(|(b, a)| b - a).collect();
    let mean = diffs.iter().sum::<f64>() / n;
    let var = diffs.iter().map(|d| (d - mean).powi(2)).sum::<f64>() / (n - 1.0);
    let base = from.iter().sum::<f64>() / n;
    (100.0 * mean / base, 100.0 * (var / n).sqrt() / base)
}

/// Checks every two-point change of `{prefix}claims.csv` in `report` against its runs;
/// returns how many rows it checked.
pub fn assert_changes_rederive(report: &Path, prefix: &str) -> usize {
    let mut aois: BTreeMap<String, Vec<f64>> = BTreeMap::new();
    for r in records(&report.join(format!("{prefix}claim_runs.csv"))) {
        let aoi: f64 = r[2].parse().expect("an AoI");
        aois.entry(r[0].to_owned()).or_default().push(aoi);
    }
    let mut checked = 0;
    for r in records(&report.join(format!("{prefix}claims.csv"))) {
        let points: Vec<&str> = r[6].split_whitespace().collect();
        let (Some((d, se)), &[from, to]) = (change(&r[5]), &points[..]) else {
            continue;
        };
        let (want_d, want_se) = paired_percent(&aois[from], &aois[to]);
        // The report prints two decimals.
        assert!(
            (d - want_d).abs() <= 0.005 + 1e-9 && (se - want_se).abs() <= 0.005 + 1e-9,
            "{prefix}claims.csv, {} in {}: {} against {want_d:.4} ± {want_se:.4}",
            &r[1],
            &r[0],
            &r[5]
        );
        if (want_d.abs() - 2.0 * want_se).abs() > 1e-9 {
            let flat = want_d.abs() <= 2.0 * want_se;
            assert_eq!(
                &r[3] == "flat",
                flat,
                "{prefix}claims.csv, {} in {}",
                &r[1],
                &r[0]
            );
        }
        checked += 1;
    }
    checked
}
