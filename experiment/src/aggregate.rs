//! Aggregates of several training runs, as `rliable` reports reinforcement-learning results
//! (Agarwal et al. 2021, "Deep RL at the edge of the statistical precipice"): the
//! interquartile mean (IQM) over every (run, seed) score, its stratified bootstrap interval,
//! and the probability of improvement of one algorithm over another.
//!
//! The score matrix of an algorithm is `runs × seeds`: each training run (a training seed)
//! played on the same paired evaluation seeds, the seeds taking the place of rliable's tasks.
//! The *stratified* bootstrap resamples the runs with replacement independently for each
//! evaluation seed, so an interval carries the training runs' spread. Scores are mean slot
//! AoI, lower is better: "improvement" is a lower AoI.
//!
//! The resampling draws from ChaCha8 seeded with [`BOOTSTRAP_SEED`], [`BOOTSTRAP_REPLICATES`]
//! replicates, percentile intervals: the same scores give the same bytes.

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::Serialize;

/// Bootstrap replicates of every interval.
pub const BOOTSTRAP_REPLICATES: usize = 2000;
/// The bootstrap's seed.
pub const BOOTSTRAP_SEED: u64 = 0x5EED_B007;

/// An estimate and its 95 % percentile bootstrap interval.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Interval {
    /// The point estimate, on the scores as given.
    pub estimate: f64,
    /// The 2.5 % quantile of the replicates.
    pub low: f64,
    /// The 97.5 % quantile.
    pub high: f64,
}

/// The interquartile mean: the mean of the middle half of the sorted values, a quarter
/// (rounded down) cut from each end, as `scipy.stats.trim_mean(x, 0.25)`.
pub fn interquartile_mean(values: &[f64]) -> f64 {
    let mut sorted = values.to_vec();
    sorted.sort_by(f64::total_cmp);
    let cut = sorted.len() / 4;
    let middle = &sorted[cut..sorted.len() - cut];
    middle.iter().sum::<f64>() / middle.len().max(1) as f64
}

/// The IQM of a score matrix (`scores[run][seed]`) over all its values, with its stratified
/// bootstrap interval.
pub fn iqm_interval(scores: &[Vec<f64>]) -> Interval {
    let flat: Vec<f64> = scores.iter().flatten().copied().collect();
    let mut rng = ChaCha8Rng::seed_from_u64(BOOTSTRAP_SEED);
    let (mut sample, mut column) = (Vec::with_capacity(flat.len()), Vec::new());
    let seeds = scores.first().map_or(0, Vec::len);
    let replicates = (0..BOOTSTRAP_REPLICATES)
        .map(|_| {
            // Seed by seed, as many runs' scores as there are runs, drawn with replacement.
            sample.clear();
            for s in 0..seeds {
                draw_column(scores, s, &mut rng, &mut column);
                sample.extend_from_slice(&column);
            }
            interquartile_mean(&sample)
        })
        .collect();
    interval(interquartile_mean(&flat), replicates)
}

/// The probability that a run of `a` scores below (better than) a run of `b` on an
/// evaluation seed, averaged over the seeds: per seed, the Mann–Whitney statistic
/// `Σ_i Σ_j S(a_i, b_j) / (n_a n_b)` with `S = 1` for `a_i < b_j`, `½` for a tie, 0 else;
/// with its stratified bootstrap interval (both matrices' runs resampled per seed).
pub fn probability_of_improvement(a: &[Vec<f64>], b: &[Vec<f64>]) -> Interval {
    let seeds = a.first().map_or(0, Vec::len);
    let mut rng = ChaCha8Rng::seed_from_u64(BOOTSTRAP_SEED);
    let (mut column_a, mut column_b) = (Vec::new(), Vec::new());
    let replicates = (0..BOOTSTRAP_REPLICATES)
        .map(|_| {
            let total: f64 = (0..seeds)
                .map(|s| {
                    draw_column(a, s, &mut rng, &mut column_a);
                    draw_column(b, s, &mut rng, &mut column_b);
                    mann_whitney(&column_a, &column_b)
                })
                .sum();
            total / seeds.max(1) as f64
        })
        .collect();
    let estimate = (0..seeds)
        .map(|s| {
            let column = |m: &[Vec<f64>]| m.iter().map(|run| run[s]).collect::<Vec<_>>();
            mann_whitney(&column(a), &column(b))
        })
        .sum::<f64>()
        / seeds.max(1) as f64;
    interval(estimate, replicates)
}

/// `P(a < b)` over every pair of one value of `a` and one of `b`, ties counting half.
fn mann_whitney(a: &[f64], b: &[f64]) -> f64 {
    let wins: f64 = a
        .iter()
        .flat_map(|x| b.iter().map(move |y| (x, y)))
        .map(|(x, y)| match x.total_cmp(y) {
            std::cmp::Ordering::Less => 1.0,
            std::cmp::Ordering::Equal => 0.5,
            std::cmp::Ordering::Greater => 0.0,
        })
        .sum();
    wins / (a.len() * b.len()).max(1) as f64
}

/// Seed `s`'s scores of as many runs as `scores` has, drawn with replacement, into `out`.
fn draw_column(scores: &[Vec<f64>], s: usize, rng: &mut ChaCha8Rng, out: &mut Vec<f64>) {
    out.clear();
    for _ in 0..scores.len() {
        let run = rng.random_range(0..scores.len());
        out.push(scores[run][s]);
    }
}

/// The estimate with the 2.5 % and 97.5 % quantiles of `replicates` (the nearest rank).
fn interval(estimate: f64, mut replicates: Vec<f64>) -> Interval {
    replicates.sort_by(f64::total_cmp);
    let at = |q: f64| {
        let last = replicates.len().saturating_sub(1);
        replicates
            .get(((q * last as f64).round() as usize).min(last))
            .copied()
            .unwrap_or(estimate)
    };
    Interval {
        estimate,
        low: at(0.025),
        high: at(0.975),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_iqm_is_the_mean_of_the_middle_half() {
        // 8 values, sorted −50, 1, 2, 3, 4, 5, 6, 100: a quarter is 2 cut from each end, the
        // middle 2, 3, 4, 5 average 3.5 — the outliers do not move it.
        assert_eq!(
            interquartile_mean(&[100.0, 1.0, 3.0, 4.0, 5.0, 6.0, 2.0, -50.0]),
            3.5
        );
        // 6 values: 6/4 = 1 cut from each end: (2 + 3 + 4 + 5)/4 = 3.5.
        assert_eq!(interquartile_mean(&[6.0, 5.0, 4.0, 3.0, 2.0, 1.0]), 3.5);
        // Fewer than 4: nothing cut.
        assert_eq!(interquartile_mean(&[1.0, 2.0, 6.0]), 3.0);
    }

    #[test]
    fn improvement_counts_wins_and_half_ties_per_seed() {
        // Seed 0: a = {1, 3}, b = {2, 3}: pairs (1<2) 1, (1<3) 1, (3<2) 0, (3=3) ½ → 2.5/4.
        // Seed 1: a = {5, 5}, b = {4, 4}: every pair a loss → 0. Mean (0.625 + 0)/2.
        let a = vec![vec![1.0, 5.0], vec![3.0, 5.0]];
        let b = vec![vec![2.0, 4.0], vec![3.0, 4.0]];
        let p = probability_of_improvement(&a, &b);
        assert_eq!(p.estimate, 0.3125);
        assert!(p.low <= p.estimate && p.estimate <= p.high);
        // Against itself, every seed's statistic is ½ by symmetry, resampled or not.
        let q = probability_of_improvement(&a, &a);
        assert_eq!(q.estimate, 0.5);
    }

    #[test]
    fn an_interval_of_one_run_is_the_point_and_of_spread_runs_is_wide() {
        // One run: every resample is that run, so the interval collapses to the estimate.
        let one = vec![vec![3.0, 1.0, 2.0, 4.0]];
        let i = iqm_interval(&one);
        assert_eq!((i.low, i.estimate, i.high), (2.5, 2.5, 2.5));
        // Two runs 10 apart on every seed: resamples range from all-low to all-high runs.
        let two = vec![vec![0.0; 8], vec![10.0; 8]];
        let j = iqm_interval(&two);
        assert!(j.low < 5.0 && j.high > 5.0, "{j:?}");
        // And the same bytes again.
        assert_eq!(iqm_interval(&two), j);
    }
}
