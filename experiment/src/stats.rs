//! The statistics every comparison reports: means with standard errors and 95 % intervals,
//! and paired differences (common random numbers) between policies. Sums run in index order,
//! so the same samples always give the same bytes.

/// Mean and standard error (sample standard deviation / √n) of `xs`; the error is 0 for
/// fewer than two samples.
pub fn mean_se(xs: &[f64]) -> (f64, f64) {
    let n = xs.len();
    let mean = xs.iter().sum::<f64>() / n.max(1) as f64;
    if n < 2 {
        return (mean, 0.0);
    }
    let var = xs.iter().map(|x| (x - mean) * (x - mean)).sum::<f64>() / (n - 1) as f64;
    (mean, (var / n as f64).sqrt())
}

/// Mean and 95 % confidence half-width (Student's t) of `xs`.
pub fn mean_ci95(xs: &[f64]) -> (f64, f64) {
    let n = xs.len();
    let (mean, se) = mean_se(xs);
    if n < 2 {
        return (mean, 0.0);
    }
    let t = statrs::distribution::StudentsT::new(0.0, 1.0, (n - 1) as f64)
        .map(|d| statrs::distribution::ContinuousCDF::inverse_cdf(&d, 0.975))
        .unwrap_or(1.96);
    (mean, t * se)
}

/// The paired difference `a − b` sample by sample: its mean and standard error.
pub fn paired_difference(a: &[f64], b: &[f64]) -> (f64, f64) {
    let d: Vec<f64> = a.iter().zip(b).map(|(x, y)| x - y).collect();
    mean_se(&d)
}
