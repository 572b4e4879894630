//! The claims' rules against numbers worked by hand, on hand-made runs.

use ntnsim_reproduce::claims::check::{Point, Test, evaluate};
use ntnsim_reproduce::claims::{Verdict, magnitude_agrees};
use ntnsim_reproduce::results::RunStats;

/// Hand-made runs of these AoIs, every task completed.
pub(crate) fn runs(aoi: &[f64]) -> Vec<RunStats> {
    aoi.iter()
        .map(|&aoi| RunStats {
            aoi,
            completed: 10,
            generated: 10,
        })
        .collect()
}

/// A point of 40 users.
pub(crate) fn p() -> Point {
    Point::at(40, &[])
}

#[test]
fn the_sign_rule_needs_two_standard_errors() {
    // −3 ± 1 where the paper says it falls: beyond 2 s.e. → agrees; −1.9 ± 1 → flat;
    // +2.5 ± 1 → opposite; a rise the paper predicts, +2.5 ± 1 → agrees.
    assert_eq!(Verdict::of(-3.0, 1.0, true), Verdict::Agrees);
    assert_eq!(Verdict::of(-1.9, 1.0, true), Verdict::Flat);
    assert_eq!(Verdict::of(2.5, 1.0, true), Verdict::Opposite);
    assert_eq!(Verdict::of(2.5, 1.0, false), Verdict::Agrees);
    assert_eq!(Verdict::of(f64::NAN, 1.0, true), Verdict::Flat);
}

#[test]
fn the_magnitude_rule_is_the_95_percent_interval() {
    // paper −10, ours −9 ± 0.6: |−10 − (−9)| = 1 ≤ 1.96·0.6 = 1.176 → inside.
    assert!(magnitude_agrees(-10.0, -9.0, 0.6));
    // ours −9 ± 0.5: 1 > 0.98 → outside.
    assert!(!magnitude_agrees(-10.0, -9.0, 0.5));
}

#[test]
fn a_change_is_paired_and_relative_to_the_first_mean() {
    // from 10, 12, 14 (mean 12) to 9, 10.5, 12.6: differences −1, −1.5, −1.4, mean −1.3,
    // s.d. √((0.09 + 0.04 + 0.01)/2) = √0.07 = 0.26458, s.e. 0.26458/√3 = 0.15275;
    // −1.3/12 = −10.833 %, s.e. 1.2729 %: paper −10 % is inside (|0.833| ≤ 2.495).
    let test = Test::Change {
        from: p(),
        to: p(),
        falls: true,
        paper: Some(-10.0),
    };
    let (a, b) = (runs(&[10.0, 12.0, 14.0]), runs(&[9.0, 10.5, 12.6]));
    let o = evaluate(&test, &[&a, &b]);
    assert_eq!(o.text, "−10.83 ± 1.27 %");
    assert_eq!(o.verdict, Verdict::Agrees);
    assert_eq!(o.magnitude, Some(true));
}

#[test]
fn the_overall_change_is_the_mean_of_the_lines_changes() {
    // line 1: 10 → 9 on both seeds (−10 %); line 2: 20 → 16, 20 → 18 (mean 20; −20 %, −10 %):
    // per seed (−10 − 20)/2 = −15 and (−10 − 10)/2 = −10, mean −12.5, s.e. 2.5.
    let test = Test::MeanChange {
        lines: vec![(p(), p()), (p(), p())],
        paper: -10.81,
    };
    let (a1, b1) = (runs(&[10.0, 10.0]), runs(&[9.0, 9.0]));
    let (a2, b2) = (runs(&[20.0, 20.0]), runs(&[16.0, 18.0]));
    let o = evaluate(&test, &[&a1, &b1, &a2, &b2]);
    assert_eq!(o.text, "−12.50 ± 2.50 %");
    // −12.5 ± 2.5: 5 s.e. from 0 → agrees; |−10.81 + 12.5| = 1.69 ≤ 4.9 → inside.
    assert_eq!((o.verdict, o.magnitude), (Verdict::Agrees, Some(true)));
}

#[test]
fn a_policy_equal_to_its_full_power_version_cannot_test_baseline_1() {
    let test = Test::AgainstFullPower {
        full: p(),
        policy: p(),
    };
    let same = runs(&[5.0, 6.0, 7.0]);
    assert_eq!(
        evaluate(&test, &[&same, &same]).verdict,
        Verdict::Untestable
    );
    // 5, 6, 7 → 4.5, 5.4, 6.3: −10 % on every seed, s.e. ~0.
    let lower = runs(&[4.5, 5.4, 6.3]);
    assert_eq!(evaluate(&test, &[&same, &lower]).verdict, Verdict::Agrees);
}

#[test]
fn baseline_2_fails_only_under_one_percent_completed() {
    let mut r = runs(&[1.0, 1.0]);
    r[0].completed = 0;
    r[1].completed = 1;
    // 1 of 20 tasks: 5 % → not "none sent".
    let o = evaluate(&Test::Fails(vec![p()]), &[&r]);
    assert_eq!(
        (o.text.as_str(), o.verdict),
        ("5.0 % of tasks completed", Verdict::Opposite)
    );
    r[1].completed = 0;
    assert_eq!(
        evaluate(&Test::Fails(vec![p()]), &[&r]).verdict,
        Verdict::Agrees
    );
}

#[test]
fn halves_is_the_ratio_of_the_mean_aois_within_a_tenth_of_one_half() {
    let test = Test::Ratio {
        num: p(),
        den: p(),
        target: 0.5,
        tolerance: 0.1,
    };
    // Elastic 2, 6 over Fixed 4, 8: the means' ratio 4/6 = 0.667 (the per-seed ratios' mean
    // would be 0.625). Per seed (a − R b)/mean(b): (2 − 2.667)/6 = −0.111, (6 − 5.333)/6 =
    // +0.111: s.e. 0.157/√2 = 0.111. Lower on both seeds (−2, −2: beyond 2 s.e. of 0), but
    // 0.167 from 0.5.
    let (e, f) = (runs(&[2.0, 6.0]), runs(&[4.0, 8.0]));
    let o = evaluate(&test, &[&e, &f]);
    assert_eq!(o.text, "0.67 ± 0.11");
    assert_eq!((o.verdict, o.magnitude), (Verdict::Agrees, Some(false)));
}

#[test]
fn baseline_2_worse_with_larger_tasks_compares_the_ratios_of_the_means() {
    let test = Test::RatioGrows {
        small: (p(), p()),
        large: (p(), p()),
    };
    // small: Fixed/Elastic 2.5/2.5 = 1, linearised (f − e)/2.5 = 0, 0; large: Elastic 2, 4,
    // Fixed 6, 8: 7/3 = 2.333 (per-seed ratios 3, 2 would give 2.5), linearised
    // (6 − 4.667)/3 = +0.444, (8 − 9.333)/3 = −0.444. The change 1.333, its s.e. from the
    // linearisations' differences (±0.444): 0.629/√2 = 0.444; 1.333 > 2 × 0.444.
    let (se, sf) = (runs(&[2.0, 3.0]), runs(&[2.0, 3.0]));
    let (le, lf) = (runs(&[2.0, 4.0]), runs(&[6.0, 8.0]));
    let o = evaluate(&test, &[&se, &sf, &le, &lf]);
    assert_eq!(o.text, "Fixed/Elastic 1.00 → 2.33 (± 0.44)");
    assert_eq!(o.verdict, Verdict::Agrees);
}

#[test]
fn the_hap_cpu_claim_needs_the_hap_doubling_to_lower_the_aoi_and_more() {
    let test = Test::LargerFall {
        base: p(),
        small: p(),
        large: p(),
        labels: ["UAV ×2", "HAP ×2"],
    };
    // Base 10, 12 (mean 11). UAV ×2 9, 11: −1, −1 → −9.09 ± 0 %. HAP ×2 8, 9: −2, −3 →
    // −22.73 ± 4.55 %, a fall beyond 2 s.e.; HAP − UAV per seed 100(8 − 9)/11 = −9.09,
    // 100(9 − 11)/11 = −18.18: −13.64 ± 4.55, beyond 2 s.e.: agrees.
    let base = runs(&[10.0, 12.0]);
    let o = evaluate(&test, &[&base, &runs(&[9.0, 11.0]), &runs(&[8.0, 9.0])]);
    assert_eq!(o.text, "HAP ×2 −22.73 ± 4.55 % vs UAV ×2 −9.09 ± 0.00 %");
    assert_eq!(o.verdict, Verdict::Agrees);
    // Both doublings raise the AoI (+9.09 %): the HAP's is not "larger", whatever the two
    // compare to: opposite (the row `cpu` once called agreeing).
    let up = runs(&[11.0, 13.0]);
    let o = evaluate(&test, &[&base, &runs(&[11.5, 13.5]), &up]);
    assert_eq!(o.verdict, Verdict::Opposite);
    assert!(
        o.text.ends_with("HAP ×2 does not lower the AoI"),
        "{}",
        o.text
    );
}

#[test]
fn marginal_means_the_interval_inside_two_percent() {
    let test = |_: ()| Test::Marginal {
        full: p(),
        policy: p(),
        within_percent: 2.0,
    };
    let full = runs(&[10.0, 10.0]);
    // −0.1, +0.1 → 0 ± 0.1 → 0 ± 1 %: 0 + 1.96 ≤ 2: agrees.
    let o = evaluate(&test(()), &[&full, &runs(&[9.9, 10.1])]);
    assert_eq!(o.verdict, Verdict::Agrees);
    // −30 ± 0 %: outside: opposite.
    let o = evaluate(&test(()), &[&full, &runs(&[7.0, 7.0])]);
    assert_eq!(o.verdict, Verdict::Opposite);
    // −0.1, −0.5 → −3 ± 2 %: 3 − 3.92 < 2 < 3 + 3.92: undecided, flat.
    let o = evaluate(&test(()), &[&full, &runs(&[9.9, 9.5])]);
    assert_eq!(o.verdict, Verdict::Flat);
    assert_eq!(o.text, "−3.00 ± 2.00 % (band ± 2 %)");
}

#[test]
fn a_group_change_carries_the_training_runs_spread() {
    let test = Test::GroupChange {
        from: vec![p(), p()],
        to: vec![p(), p()],
        falls: false,
        paper: Some(16.0),
    };
    // Run means: first method 11, 12 (mean 11.5, s.e. 0.5), second 13, 13 (s.e. 0): the gap
    // 100 × 1.5/11.5 = +13.04 %, s.e. 100 × 0.5/11.5 = 4.35 %: beyond 2 s.e.; 16 lies
    // inside ± 1.96 × 4.35.
    let (a1, a2) = (runs(&[10.0, 12.0]), runs(&[11.0, 13.0]));
    let (b1, b2) = (runs(&[12.0, 14.0]), runs(&[13.0, 13.0]));
    let o = evaluate(&test, &[&a1, &a2, &b1, &b2]);
    assert!(
        o.text
            .starts_with("gap +13.04 ± 4.35 % over 2 × 2 training runs; IQM "),
        "{}",
        o.text
    );
    assert_eq!((o.verdict, o.magnitude), (Verdict::Agrees, Some(true)));
}
