//! A claim made by every training run of a method (`Test::OverRuns`): its estimate and
//! standard error worked by hand, each test's own rule on them, and the methods' rows built
//! over every run found.

use ntnsim_experiment::scenario::PolicySpec;
use ntnsim_reproduce::claims::Verdict;
use ntnsim_reproduce::claims::check::{Test, evaluate};
use ntnsim_reproduce::claims::methods::{Methods, report_claims};
use ntnsim_reproduce::results::RunStats;
use proptest::prelude::*;

use crate::claims::{p, runs};
use crate::findings::two_runs_each;

fn change(paper: Option<f64>) -> Test {
    Test::Change {
        from: p(),
        to: p(),
        falls: true,
        paper,
    }
}

#[test]
fn the_estimate_pools_runs_and_seeds_and_its_error_adds_both_spreads() {
    // Run 1: 10, 12 (mean 11) → 9, 11: −1/11 = −9.0909 % on both seeds.
    // Run 2: 20, 20 (mean 20) → 18, 16: −10 %, −20 %.
    // Seeds' means over the runs: −9.5455, −14.5455; their mean −12.0455, s.e. 5/2 = 2.5.
    // Runs' means over the seeds: −9.0909, −15; s.e. 5.9091/2 = 2.9545.
    // s.e. = √(2.5² + 2.9545²) = √14.9794 = 3.8703. Falls beyond 2 s.e.: agrees; the paper's
    // −10 lies within 1.96 × 3.87 = 7.59 of −12.05.
    let (a1, b1) = (runs(&[10.0, 12.0]), runs(&[9.0, 11.0]));
    let (a2, b2) = (runs(&[20.0, 20.0]), runs(&[18.0, 16.0]));
    let test = Test::OverRuns(vec![change(Some(-10.0)), change(Some(-10.0))]);
    assert_eq!(test.points().len(), 4);
    let o = evaluate(&test, &[&a1, &b1, &a2, &b2]);
    assert!(
        o.text
            .starts_with("−12.05 ± 3.87 % over 2 training runs (each: −9.09, −15.00); IQM "),
        "{}",
        o.text
    );
    assert_eq!((o.verdict, o.magnitude), (Verdict::Agrees, Some(true)));
}

#[test]
fn runs_that_disagree_are_flat_though_each_is_sure() {
    // Run 1: 10 → 9 on both seeds (−10 %, no seed noise); run 2: 10 → 11 (+10 %). Each alone
    // is beyond 2 s.e.; pooled the seeds' spread is 0, the runs' 14.142/√2 = 10: +0 ± 10, flat.
    let (a, b1, b2) = (runs(&[10.0, 10.0]), runs(&[9.0, 9.0]), runs(&[11.0, 11.0]));
    let alone = evaluate(&change(None), &[&a, &b1]);
    assert_eq!(alone.verdict, Verdict::Agrees);
    let o = evaluate(&Test::OverRuns(vec![change(None); 2]), &[&a, &b1, &a, &b2]);
    assert!(
        o.text
            .starts_with("+0.00 ± 10.00 % over 2 training runs (each: −10.00, +10.00)")
    );
    assert_eq!(o.verdict, Verdict::Flat);
}

#[test]
fn a_power_claim_every_run_plays_at_full_power_is_untestable() {
    let test = |_: ()| Test::AgainstFullPower {
        full: p(),
        policy: p(),
    };
    let (a, same, lower) = (runs(&[10.0, 12.0]), runs(&[10.0, 12.0]), runs(&[9.0, 11.0]));
    let pooled = Test::OverRuns(vec![test(()), test(())]);
    let o = evaluate(&pooled, &[&a, &same, &a, &same]);
    assert_eq!(o.verdict, Verdict::Untestable);
    // One run that allocates is enough to test it: −1/11 on both seeds of run 2, 0 on run 1;
    // seeds' means −4.5455 (s.e. 0), runs' −0, −9.0909 (s.e. 4.5455): −4.55 ± 4.55, flat.
    let o = evaluate(&pooled, &[&a, &same, &a, &lower]);
    assert!(
        o.text.starts_with("−4.55 ± 4.55 % over 2 training runs"),
        "{}",
        o.text
    );
    assert_eq!(o.verdict, Verdict::Flat);
}

#[test]
fn a_gain_that_grows_is_tested_on_the_runs_differences() {
    let test = |_: ()| Test::FullPowerLossGrows {
        small: (p(), p()),
        large: (p(), p()),
    };
    // Run 1: small 10 → 10 (0, 0), large 20 → 18 (−10, −10): differences −10, −10.
    // Run 2: small 10 → 9 (−10, −10), large 20 → 16, 18 (−20, −10): differences −10, 0.
    // Seeds' means of the differences −10, −5 (s.e. 2.5), runs' −10, −5 (s.e. 2.5):
    // −7.5 ± 3.54, beyond 2 s.e.: the gain grows. The large line: seeds −15, −10, runs −10,
    // −15: −12.50 ± 3.54; the small: seeds −5, −5, runs 0, −10: −5.00 ± 5.00.
    let (f10, f20) = (runs(&[10.0, 10.0]), runs(&[20.0, 20.0]));
    let run1 = [runs(&[10.0, 10.0]), runs(&[18.0, 18.0])];
    let run2 = [runs(&[9.0, 9.0]), runs(&[16.0, 18.0])];
    let all = [
        &f10, &run1[0], &f20, &run1[1], &f10, &run2[0], &f20, &run2[1],
    ];
    let all: Vec<&[RunStats]> = all.iter().map(|r| r.as_slice()).collect();
    let o = evaluate(&Test::OverRuns(vec![test(()), test(())]), &all);
    assert!(
        o.text.starts_with(
            "−12.50 ± 3.54 % over 2 training runs (each: −10.00, −15.00) vs −5.00 ± 5.00 %; the difference −7.50 ± 3.54 %"
        ),
        "{}",
        o.text
    );
    assert_eq!(o.verdict, Verdict::Agrees);
}

#[test]
fn the_marginal_band_is_applied_to_the_pooled_change() {
    let test = |_: ()| Test::Marginal {
        full: p(),
        policy: p(),
        within_percent: 2.0,
    };
    // +1 % and +0.5 % (no seed noise): +0.75 ± 0.25; 0.75 + 1.96 × 0.25 = 1.24 ≤ 2: agrees.
    let a = runs(&[10.0, 10.0]);
    let (b1, b2) = (runs(&[10.1, 10.1]), runs(&[10.05, 10.05]));
    let o = evaluate(
        &Test::OverRuns(vec![test(()), test(())]),
        &[&a, &b1, &a, &b2],
    );
    assert!(o.text.contains("(band ± 2 %); IQM "), "{}", o.text);
    assert!(o.text.starts_with("+0.75 ± 0.25 % over 2"), "{}", o.text);
    assert_eq!(o.verdict, Verdict::Agrees);
}

proptest! {
    /// One run pooled is that run's own paired change: the two code paths agree.
    #[test]
    fn one_run_pooled_is_its_own_change(
        pairs in proptest::collection::vec((1.0f64..100.0, 1.0f64..100.0), 2..12),
    ) {
        let from: Vec<f64> = pairs.iter().map(|p| p.0).collect();
        let to: Vec<f64> = pairs.iter().map(|p| p.1).collect();
        let (a, b) = (runs(&from), runs(&to));
        let alone = evaluate(&change(None), &[&a, &b]);
        let pooled = evaluate(&Test::OverRuns(vec![change(None)]), &[&a, &b]);
        let want = format!("{} over 1 training run (", alone.text);
        prop_assert!(pooled.text.starts_with(&want), "{} against {}", pooled.text, want);
        prop_assert_eq!(pooled.verdict, alone.verdict);
    }
}

#[test]
fn a_methods_rows_are_made_by_every_run_found() {
    let at = |d: &str| PolicySpec::Checkpoint(d.into());
    let two = two_runs_each();
    let one = Methods {
        maddpg_runs: vec![at("maddpg-s1-last")],
        vfrl_runs: vec![at("vfrl-s1-last")],
        ..two.clone()
    };
    let rows = [
        "b1_maddpg",
        "b2_maddpg",
        "csi_maddpg",
        "trajectory_maddpg",
        "b1_p2pvfrl",
        "b2_p2pvfrl",
        "csi_p2pvfrl",
        "trajectory_p2pvfrl",
        "b1_users",
        "b1_marginal",
    ];
    let (pooled, alone) = (report_claims(&two), report_claims(&one));
    for id in rows {
        let find = |all: &[ntnsim_reproduce::claims::Claim]| {
            all.iter().find(|c| c.id == id).map(|c| c.test.clone())
        };
        let Some(Test::OverRuns(tests)) = find(&pooled) else {
            panic!("{id} is not made by every run");
        };
        assert_eq!(tests.len(), 2, "{id}");
        let second = tests[1].points();
        assert!(
            second
                .iter()
                .all(|q| format!("{:?}", q.policy).contains("-s2-last")),
            "{id}: the second run's points are its own"
        );
        let single = find(&alone).expect("the row");
        assert!(!matches!(single, Test::OverRuns(_)), "{id} with one run");
        assert!(!single.points().is_empty());
    }
}
