//! The claims' rules against numbers worked by hand, on hand-made runs.

use ntnsim_reproduce::claims::check::{Point, Test, evaluate};
use ntnsim_reproduce::claims::{Verdict, magnitude_agrees};
use ntnsim_reproduce::results::RunStats;

fn runs(aoi: &[f64]) -> Vec<RunStats> {
    aoi.iter()
        .map(|&aoi| RunStats {
            aoi,
            completed: 10,
            generated: 10,
        })
        .collect()
}

fn p() -> Point {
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
fn halves_is_a_ratio_within_a_tenth_of_one_half() {
    let test = Test::Ratio {
        num: p(),
        den: p(),
        target: 0.5,
        tolerance: 0.1,
    };
    // Elastic 3, 3.2 over Fixed 5, 5: 0.60, 0.64 → 0.62 ± 0.02: lower beyond 2 s.e., but
    // 0.12 from 0.5.
    let (e, f) = (runs(&[3.0, 3.2]), runs(&[5.0, 5.0]));
    let o = evaluate(&test, &[&e, &f]);
    assert_eq!(o.text, "0.62 ± 0.02");
    assert_eq!((o.verdict, o.magnitude), (Verdict::Agrees, Some(false)));
}

#[test]
fn baseline_2_worse_with_larger_tasks_compares_per_seed_ratios() {
    let test = Test::RatioGrows {
        small: (p(), p()),
        large: (p(), p()),
    };
    // small: Fixed/Elastic 2/2 = 1, 3/3 = 1; large: 6/2 = 3, 8/2 = 4: +2, +3 → +2.5 ± 0.5.
    let (se, sf) = (runs(&[2.0, 3.0]), runs(&[2.0, 3.0]));
    let (le, lf) = (runs(&[2.0, 2.0]), runs(&[6.0, 8.0]));
    let o = evaluate(&test, &[&se, &sf, &le, &lf]);
    assert_eq!(o.text, "Fixed/Elastic 1.00 → 3.50");
    assert_eq!(o.verdict, Verdict::Agrees);
}
