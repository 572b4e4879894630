//! `ntnsim sweep --plan`'s arithmetic, by hand, and a plan of a real sweep.

use ntnsim_experiment::scenario::Scenario;
use ntnsim_experiment::sweep::plan::{plan, sample_indices, suggest};

#[test]
fn the_timed_runs_take_the_ends_and_stay_in_range() {
    // 10 runs, 3 samples: 0, ⌊1·9/2⌋ = 4, 9.
    assert_eq!(sample_indices(10, 3), vec![0, 4, 9]);
    assert_eq!(sample_indices(10, 1), vec![0]);
    assert_eq!(sample_indices(2, 5), vec![0, 1]);
    assert_eq!(sample_indices(1, 3), vec![0]);
}

#[test]
fn array_sizes_by_hand() {
    // 1000 runs of 3 s = 3000 CPU-s; tasks of 600 s: ⌈3000/600⌉ = 5 tasks of 200 runs, the
    // longest 200 × 3 s = 600 s.
    let a = suggest(1000, 3.0, 600.0);
    assert_eq!((a.tasks, a.longest_task_s), (5, 600.0));
    // Never more tasks than runs: 3 runs of an hour for 10-minute tasks → 3 tasks of one run.
    let b = suggest(3, 3600.0, 600.0);
    assert_eq!((b.tasks, b.longest_task_s), (3, 3600.0));
    // A sweep shorter than a task is one task: 7 runs × 0.1 s = 0.7 s, the CPU time itself
    // (#43 case 10: "one is enough (about 174 s)" beside "estimated CPU time: 75 s").
    let c = suggest(7, 0.1, 3600.0);
    assert_eq!(c.tasks, 1);
    assert!((c.longest_task_s - 0.7).abs() < 1e-12);
}

#[test]
fn a_plan_counts_the_sweep_and_times_its_ends() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../scenarios/smoke.ron");
    let s = Scenario::load(std::path::Path::new(path)).expect("the smoke scenario");
    let p = plan(&s, 3).expect("a plan");
    let runs = ntnsim_experiment::sweep::expand(&s).len();
    assert_eq!(p.runs, runs);
    assert_eq!(p.timed_indices.first(), Some(&0));
    assert_eq!(p.timed_indices.last(), Some(&(runs - 1)));
    assert_eq!(p.timed_s.len(), p.timed_indices.len());
    assert!(p.timed_s.iter().all(|&t| t > 0.0));
    assert!((p.estimated_cpu_s - p.mean_run_s * runs as f64).abs() < 1e-9);
    assert_eq!(p.suggestions.len(), 2);
}

#[test]
fn case_10_a_plan_of_long_runs_times_a_bounded_number_of_slots() {
    // #43 case 10: 10⁵-slot runs were played whole, five of them, before anything printed.
    use ntnsim_experiment::sweep::plan::TIMED_SLOTS;
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../scenarios/smoke.ron");
    let mut s = Scenario::load(std::path::Path::new(path)).expect("the smoke scenario");
    s.world.horizon_slots = 100_000;
    let p = plan(&s, 2).expect("a plan");
    assert!(
        p.timed_slots.iter().all(|&n| n == TIMED_SLOTS),
        "{:?}",
        p.timed_slots
    );
    // The short horizon is played whole.
    s.world.horizon_slots = 7;
    let p = plan(&s, 2).expect("a plan");
    assert_eq!(p.timed_slots, vec![7, 7]);
}
