//! Scenario overrides and the resolved form; one scenario run from many seeds.

use ntnsim_experiment::scenario::{PolicySpec, Scenario};

#[test]
fn overrides_reach_nested_fields_and_enums() {
    let s = Scenario::default()
        .apply_sets(&[
            "world.uavs.count=3".into(),
            "world.timing=Event".into(),
            "policy=Random".into(),
        ])
        .unwrap();
    assert_eq!(s.world.uavs.count, 3);
    assert_eq!(s.world.timing, ntnsim_models::world::Timing::Event);
    assert_eq!(s.policy, const { PolicySpec::built_in("random") });
    let e = Scenario::default()
        .apply_sets(&["world.uavs.cont=3".into()])
        .unwrap_err()
        .to_string();
    assert!(e.contains("no field \"cont\" in world.uavs"), "{e}");
    let e = Scenario::default()
        .apply_sets(&["world.uavs.count=-1".into()])
        .unwrap_err()
        .to_string();
    assert!(e.starts_with("world.uavs.count:"), "{e}");
}

#[test]
fn the_resolved_scenario_parses_back_to_itself() {
    let s = Scenario::default();
    assert_eq!(Scenario::parse(&s.to_ron(), "resolved").unwrap(), s);
}

#[test]
fn runs_of_many_seeds_in_lockstep_are_each_run_alone() {
    // `run_seeds` plays a learned policy's worlds in lockstep (one forward pass a slot for
    // all); every summary — AoI, tasks, powers, clips, solver counts, fingerprint — is
    // `run`'s from that seed. Small tasks, so that the worlds end at different slots.
    use ntnsim_experiment::run::{run, run_seeds};
    let mut s = Scenario::default()
        .apply_sets(&[
            "world.users.count=6".into(),
            "world.tasks.tasks_per_user=2".into(),
            "world.tasks.size_bits=1000000".into(),
            "world.horizon_slots=40".into(),
        ])
        .unwrap();
    s.policy = PolicySpec::parse("full_power+paper-full-vfrl").unwrap();
    let seeds = [5, 6, 7, 8];
    let together = run_seeds(&s, &seeds).unwrap();
    for (out, &seed) in together.iter().zip(&seeds) {
        assert_eq!(out.summary, run(&s, seed).unwrap().summary, "seed {seed}");
    }
    let slots: Vec<u64> = together.iter().map(|o| o.summary.slots).collect();
    assert!(slots.iter().any(|&n| n != slots[0]), "{slots:?}");
}
