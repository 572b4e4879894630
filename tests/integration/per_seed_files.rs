//! The report's claims re-derived from the per-seed files published beside it, with the
//! arithmetic written here rather than the report's: every two-point change of `claims.csv`
//! (`ours` = "d ± se %") is the mean paired change of `claim_runs.csv`'s AoIs from its first
//! point to its second, in percent of the first point's mean AoI, its standard error the
//! paired differences' sample standard deviation over √n; and it is **flat** exactly when
//! |d| ≤ 2 se. A change made by every training run of a method ("d ± se % over K training
//! runs", its points one (from, to) pair a run) is the mean over runs and seeds of the
//! per-run paired changes, its standard error the seeds' and the runs' spreads in quadrature.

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

/// "−0.56 ± 0.19 % over 3 training runs (each: …); …" as (−0.56, 0.19, 3).
fn pooled_change(text: &str) -> Option<(f64, f64, usize)> {
    let (head, rest) = text.split_once(" over ")?;
    let runs = rest.split_once(" training runs (")?.0;
    let (d, se) = change(head)?;
    Some((d, se, runs.parse().ok()?))
}

fn mean(xs: &[f64]) -> f64 {
    xs.iter().sum::<f64>() / xs.len() as f64
}

/// The standard error of a mean: the sample standard deviation over √n.
fn standard_error(xs: &[f64]) -> f64 {
    let m = mean(xs);
    let n = xs.len() as f64;
    (xs.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (n - 1.0) / n).sqrt()
}

/// Each run's (from, to) AoIs on the same seeds: `z[k][r]`, run k's change on seed r in
/// percent of its `from` mean; the mean of z, and √(se over seeds of the runs' means² + se
/// over runs of the seeds' means²).
fn pooled_percent(pairs: &[(&[f64], &[f64])]) -> (f64, f64) {
    let z: Vec<Vec<f64>> = pairs
        .iter()
        .map(|(from, to)| {
            let base = mean(from);
            to.iter()
                .zip(*from)
                .map(|(b, a)| 100.0 * (b - a) / base)
                .collect()
        })
        .collect();
    let seeds = z[0].len();
    let by_seed: Vec<f64> = (0..seeds)
        .map(|r| mean(&z.iter().map(|run| run[r]).collect::<Vec<_>>()))
        .collect();
    let by_run: Vec<f64> = z.iter().map(|run| mean(run)).collect();
    let se = (standard_error(&by_seed).powi(2) + standard_error(&by_run).powi(2)).sqrt();
    (mean(&by_seed), se)
}

/// Checks every two-point change of `{prefix}claims.csv` in `report` against its runs, and
/// every change made by each training run; returns how many rows of each it checked.
pub fn assert_changes_rederive(report: &Path, prefix: &str) -> (usize, usize) {
    let mut aois: BTreeMap<String, Vec<f64>> = BTreeMap::new();
    for r in records(&report.join(format!("{prefix}claim_runs.csv"))) {
        let aoi: f64 = r[2].parse().expect("an AoI");
        aois.entry(r[0].to_owned()).or_default().push(aoi);
    }
    let (mut checked, mut checked_pooled) = (0, 0);
    for r in records(&report.join(format!("{prefix}claims.csv"))) {
        let points: Vec<&str> = r[6].split_whitespace().collect();
        let pooled = pooled_change(&r[5]).filter(|p| points.len() == 2 * p.2);
        let (d, se, want_d, want_se) = match (change(&r[5]), &points[..], pooled) {
            (Some((d, se)), &[from, to], _) => {
                let (want_d, want_se) = paired_percent(&aois[from], &aois[to]);
                (d, se, want_d, want_se)
            }
            (_, _, Some((d, se, _))) => {
                checked_pooled += 1;
                let pairs: Vec<(&[f64], &[f64])> = (points.chunks(2))
                    .map(|p| (aois[p[0]].as_slice(), aois[p[1]].as_slice()))
                    .collect();
                let (want_d, want_se) = pooled_percent(&pairs);
                (d, se, want_d, want_se)
            }
            _ => continue,
        };
        // The report prints two decimals.
        assert!(
            (d - want_d).abs() <= 0.005 + 1e-9 && (se - want_se).abs() <= 0.005 + 1e-9,
            "{prefix}claims.csv, {} in {}: {} against {want_d:.4} ± {want_se:.4}",
            &r[1],
            &r[0],
            &r[5]
        );
        // The sign's rule (the marginal band has its own).
        let sign_rule = !r[5].contains("(band ± ");
        if sign_rule && (want_d.abs() - 2.0 * want_se).abs() > 1e-9 {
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
    (checked - checked_pooled, checked_pooled)
}
