//! Scenario overrides and the resolved form.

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
