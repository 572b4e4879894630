//! Regime suites: a file's errors located, a table's best classical scheduler and verdicts
//! from its own per-seed numbers (by hand), and a generalist training whose resumed folder
//! and two-thread run are the same bytes as an uninterrupted one-thread run.

use std::path::{Path, PathBuf};

use ntnsim_experiment::scenario::PolicySpec;
use ntnsim_experiment::stats::paired_difference;
use ntnsim_experiment::suite::table::{Verdict, run_suite};
use ntnsim_experiment::suite::training::train_generalist;
use ntnsim_experiment::suite::{Suite, SuiteError};

const SMOKE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../scenarios/smoke.ron");

/// A suite file in `dir` with `regimes` (RON list items) and a short training.
fn write_suite(dir: &Path, regimes: &str) -> PathBuf {
    let text = format!(
        "(name: \"tiny\", regimes: [{regimes}],\n generalist: (hidden: 3, population: 2, episodes: 2),\n training: (seed: 5, generations: 4, validate_every: 2, validation_seeds: 2))\n"
    );
    let path = dir.join("suite.ron");
    std::fs::write(&path, text).expect("written");
    path
}

fn tiny(dir: &Path) -> PathBuf {
    write_suite(
        dir,
        &format!(
            "(name: \"six\", scenario: {SMOKE:?}),\n (name: \"three\", scenario: {SMOKE:?}, set: [\"world.users.count=3\"]),\n (name: \"held\", scenario: {SMOKE:?}, set: [\"world.mode=Fixed\"], train: false)"
        ),
    )
}

#[test]
fn verdicts_by_hand() {
    // d = −0.3 ± 0.1: −0.3 + 0.2 < 0, below. d = 0.05 ± 0.1: within one s.e., level.
    // d = −0.15 ± 0.1: not two s.e. below, but ≤ 1 s.e.: level. d = 0.2 ± 0.1: above.
    assert_eq!(Verdict::of(-0.3, 0.1), Verdict::Below);
    assert_eq!(Verdict::of(0.05, 0.1), Verdict::Level);
    assert_eq!(Verdict::of(-0.15, 0.1), Verdict::Level);
    assert_eq!(Verdict::of(0.2, 0.1), Verdict::Above);
}

#[test]
fn a_suite_file_names_what_is_wrong() {
    let dir = tempfile::tempdir().expect("a folder");
    let path = write_suite(
        dir.path(),
        &format!("(name: \"a b\", scenario: {SMOKE:?}), (name: \"a b\", scenario: {SMOKE:?})"),
    );
    let e = Suite::load(&path, u128::MAX)
        .expect_err("bad names")
        .to_string();
    assert!(
        e.contains("regimes[0].name") && e.contains("named twice"),
        "{e}"
    );
    let path = write_suite(
        dir.path(),
        &format!("(name: \"x\", scenario: {SMOKE:?}, sett: [])"),
    );
    let e = Suite::load(&path, u128::MAX)
        .expect_err("an unknown field")
        .to_string();
    assert!(e.contains("suite.ron:1:") && e.contains("`sett`"), "{e}");
    let path = write_suite(
        dir.path(),
        &format!("(name: \"x\", scenario: {SMOKE:?}, set: [\"world.users.count=0\"])"),
    );
    let e = Suite::load(&path, u128::MAX).expect_err("an invalid regime");
    assert!(matches!(e, SuiteError::Regime { index: 0, .. }), "{e}");
    assert!(e.to_string().contains("users.count"), "{e}");
    let path = write_suite(
        dir.path(),
        "(name: \"x\", scenario: \"no-such-scenario.ron\")",
    );
    let e = Suite::load(&path, u128::MAX)
        .expect_err("a missing scenario")
        .to_string();
    assert!(
        e.contains("regime 0") && e.contains("no-such-scenario"),
        "{e}"
    );
}

#[test]
fn the_table_picks_the_best_classical_on_the_same_seeds() {
    let dir = tempfile::tempdir().expect("a folder");
    let suite = Suite::load(&tiny(dir.path()), u128::MAX).expect("loads");
    assert_eq!(suite.training_regimes().count(), 2);
    let mut seen = Vec::new();
    let table = run_suite(
        &suite,
        &[const { PolicySpec::built_in("random") }],
        0,
        6,
        |i, r| seen.push((i, r.regime.clone())),
    )
    .expect("plays");
    assert_eq!(seen.len(), 3);
    for r in &table.regimes {
        let classical = &r.policies[..5];
        let best = classical
            .iter()
            .min_by(|a, b| a.mean_slot_aoi.total_cmp(&b.mean_slot_aoi))
            .expect("five");
        assert_eq!(r.best_classical, best.policy);
        let random = &r.policies[5];
        let (d, s) = paired_difference(&random.per_seed, &best.per_seed);
        assert_eq!(r.versus_best[0].difference, d);
        assert_eq!(r.versus_best[0].verdict, Verdict::of(d, s));
        assert!(r.policies.iter().all(|p| p.mean_slot_aoi >= r.bound - 1e-9));
    }
    assert!(!table.regimes[2].trained);
    let md = table.markdown();
    assert!(
        md.contains("| held | held out |") && md.contains("random vs best"),
        "{md}"
    );
}

fn train(path: &Path, out: &Path, generations: u64, resume: bool, threads: usize) -> String {
    let mut suite = Suite::load(path, u128::MAX).expect("loads");
    suite.file.training.generations = generations;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .expect("a pool");
    let mut rows = 0;
    pool.install(|| {
        train_generalist(&suite, out, resume, false, None, &mut |_| rows += 1).expect("trains")
    });
    assert_eq!(
        rows as u64,
        if resume { generations - 2 } else { generations }
    );
    std::fs::read_to_string(out.join("state.json")).expect("a state")
}

#[test]
fn a_resumed_or_two_thread_training_is_the_same_bytes() {
    let dir = tempfile::tempdir().expect("a folder");
    let path = tiny(dir.path());
    let (a, b, c) = (
        dir.path().join("a"),
        dir.path().join("b"),
        dir.path().join("c"),
    );
    let whole = train(&path, &a, 4, false, 1);
    train(&path, &b, 2, false, 2);
    let resumed = train(&path, &b, 4, true, 2);
    let two = train(&path, &c, 4, false, 2);
    assert_eq!(whole, resumed);
    assert_eq!(whole, two);
    for file in ["index.json", "curve.csv", "suite.ron"] {
        let x = std::fs::read(a.join(file)).expect("written");
        assert_eq!(x, std::fs::read(b.join(file)).expect("written"), "{file}");
    }
    // The policy it wrote plays.
    let spec = PolicySpec::parse(&a.display().to_string()).expect("a learned index");
    assert!(matches!(spec, PolicySpec::LearnedIndex(_)));
    // A new training refuses the folder; a resume of another suite is refused.
    let suite = Suite::load(&path, u128::MAX).expect("loads");
    let e = train_generalist(&suite, &a, false, false, None, &mut |_| {}).expect_err("exists");
    assert!(e.to_string().contains(&a.display().to_string()), "{e}");
    let elsewhere = dir.path().join("other");
    std::fs::create_dir(&elsewhere).expect("a folder");
    let other = write_suite(&elsewhere, &format!("(name: \"z\", scenario: {SMOKE:?})"));
    let other = Suite::load(&other, u128::MAX).expect("loads");
    let e =
        train_generalist(&other, &a, true, false, None, &mut |_| {}).expect_err("another suite");
    assert!(e.to_string().contains("cannot resume"), "{e}");
}

#[test]
fn a_training_whose_candidates_workers_play_is_the_same_bytes() {
    use ntnsim_experiment::suite::workers::Exchange;
    use std::time::Duration;
    let dir = tempfile::tempdir().expect("a folder");
    let path = tiny(dir.path());
    let here = dir.path().join("here");
    let whole = train(&path, &here, 4, false, 1);
    let suite = Suite::load(&path, u128::MAX).expect("loads");
    let shared = dir.path().join("shared");
    let exchange = Exchange::new(&shared, Duration::from_secs(120)).expect("an exchange");
    let out = dir.path().join("spread");
    let played = std::thread::scope(|scope| {
        // Worker 1 starts late: worker 0 plays its share, the coordinator waits for the rest.
        let w0 = scope.spawn(|| exchange.work(&suite, 0, 2));
        let w1 = scope.spawn(|| {
            std::thread::sleep(Duration::from_millis(300));
            exchange.work(&suite, 1, 2)
        });
        train_generalist(&suite, &out, false, false, Some(&exchange), &mut |_| {})
            .expect("coordinates");
        (
            w0.join().expect("joins").expect("works"),
            w1.join().expect("joins").expect("works"),
        )
    });
    // 4 generations × 4 candidates, two each per generation.
    assert_eq!(played, (8, 8));
    assert_eq!(
        std::fs::read_to_string(out.join("state.json")).expect("a state"),
        whole
    );
    for file in ["index.json", "curve.csv"] {
        let x = std::fs::read(here.join(file)).expect("written");
        assert_eq!(x, std::fs::read(out.join(file)).expect("written"), "{file}");
    }
    // A worker given another suite refuses the coordinator's generations.
    let elsewhere = dir.path().join("other");
    std::fs::create_dir(&elsewhere).expect("a folder");
    let other = write_suite(&elsewhere, &format!("(name: \"z\", scenario: {SMOKE:?})"));
    let other = Suite::load(&other, u128::MAX).expect("loads");
    let e = exchange
        .work(&other, 0, 1)
        .expect_err("another suite's generations");
    assert!(e.to_string().contains("not of this one"), "{e}");
}
