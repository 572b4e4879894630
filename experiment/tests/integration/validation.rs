//! Issue #25's "silent or wrong" cases that validation catches (7, 14, 15, 16, 20): what
//! `check` accepts, a run accepts; a value past where it means anything is refused with its
//! path and range; a nested field left out takes its default.

use ntnsim_experiment::scenario::Scenario;

/// The issues of the default scenario with `sets` applied, as `path: message` lines.
fn issues(sets: &[&str]) -> Vec<String> {
    let sets: Vec<String> = sets.iter().map(|s| (*s).to_owned()).collect();
    let s = Scenario::default()
        .apply_sets(&sets)
        .expect("the override applies");
    s.issues().iter().map(|i| i.to_string()).collect()
}

fn refused(set: &str, path: &str) {
    let found = issues(&[set]);
    assert!(
        found.iter().any(|i| i.starts_with(path)),
        "{set}: expected an issue at {path}, got {found:?}"
    );
}

#[test]
fn a_user_cannot_move_faster_than_a_uav_may() {
    // Case 7: a Gauss-Markov mean speed of 1e200 (or a speed deviation of 1e155) passed
    // `check` and then panicked every run (exit 101).
    for mobility in [
        r#"world.users.mobility={"GaussMarkov":{"alpha":0.8,"mean_speed_m_per_s":1e200,"speed_std_m_per_s":0.5,"heading_std_rad":0.3}}"#,
        r#"world.users.mobility={"GaussMarkov":{"alpha":0.8,"mean_speed_m_per_s":1.0,"speed_std_m_per_s":1e155,"heading_std_rad":0.3}}"#,
        r#"world.users.mobility={"RandomWalk":{"speed_m_per_s":1e20}}"#,
    ] {
        refused(mobility, "world.users.mobility.");
    }
}

#[test]
fn a_checkpoint_that_is_not_there_or_does_not_fit_is_refused_by_check() {
    // Case 14: `check` passed a Checkpoint policy that does not exist or does not fit the
    // world; as a sweep axis value, run 0 ran and run 1 failed with exit 1.
    refused(r#"policy={"Checkpoint":"no/such/folder"}"#, "policy:");
    let shipped = concat!(env!("CARGO_MANIFEST_DIR"), "/../policies/paper-maddpg");
    // Sized for 40 users: it cannot play 10.
    let fits = issues(&[&format!(r#"policy={{"Checkpoint":"{shipped}"}}"#)]);
    assert!(fits.is_empty(), "{fits:?}");
    let small = issues(&[
        &format!(r#"policy={{"Checkpoint":"{shipped}"}}"#),
        "world.users.count=10",
    ]);
    assert!(small.iter().any(|i| i.starts_with("policy:")), "{small:?}");
    let axis = issues(&[
        r#"sweep={"axes":[{"path":"policy","values":["Greedy",{"Checkpoint":"no/such/folder"}]}],"replications":1,"seeds":"PerRun"}"#,
    ]);
    assert!(
        axis.iter()
            .any(|i| i.starts_with("sweep.axes[0].values[1]: policy:")),
        "{axis:?}"
    );
}

#[test]
fn meaningless_magnitudes_are_refused_by_name() {
    // Case 15: learning rates, the search's σ and step, the reward scale and the residual
    // scale at 1e30 to 1e300, the HAP at 1e300 m, an antenna gain of 1e300 dB and a noise decay
    // of 2 were accepted (later "action value 0 is NaN", naming no field, or rate_bps=inf).
    for (set, path) in [
        ("learn.search.sigma=1e30", "learn.search.sigma"),
        (
            "learn.search.learning_rate=1e300",
            "learn.search.learning_rate",
        ),
        ("learn.actor_lr=1e30", "learn.actor_lr"),
        ("learn.critic_lr=1e30", "learn.critic_lr"),
        ("learn.reward_scale=1e300", "learn.reward_scale"),
        ("learn.noise_decay=2", "learn.noise_decay"),
        (
            r#"learn.guide={"residual_scale":1e30}"#,
            "learn.guide.residual_scale",
        ),
        (
            "world.hap.position_m=[1e300, 0, 20000]",
            "world.hap.position_m[0]",
        ),
        (
            "world.hap.backhaul.antenna_gain=1e300",
            "world.hap.backhaul.antenna_gain",
        ),
        // Found by the fuzz test in CI: 40 users × 5 tasks of u64::MAX bits overflowed the
        // generated-bits counter at the first task.
        (
            "world.tasks.size_bits=18446744073709551615",
            "world.tasks.size_bits",
        ),
    ] {
        refused(set, path);
    }
    // The messages print large numbers as numbers, not as 300 digits.
    let e = issues(&["learn.actor_lr=1e300"]).join("\n");
    assert!(e.contains("1e300"), "{e}");
}

#[test]
fn a_field_and_a_part_of_it_are_not_swept_together() {
    // Case 16: axes `world.users` and `world.users.count` swept one field twice.
    let found = issues(&[
        r#"sweep={"axes":[{"path":"world.users","values":[{"count":4}]},{"path":"world.users.count","values":[5,6]}],"replications":1,"seeds":"PerRun"}"#,
    ]);
    assert!(
        found
            .iter()
            .any(|i| i.starts_with("sweep.axes[1].path") && i.contains("sweep the same field")),
        "{found:?}"
    );
}

#[test]
fn nested_defaults_fill_what_a_file_leaves_out() {
    // Case 20: `RandomWalk(())` and `AirToGround((environment: Urban))` demanded fields that
    // have defaults elsewhere.
    let text = r#"(
        world: (
            users: (mobility: RandomWalk(())),
            channel: (path_loss: AirToGround((environment: Urban))),
        ),
    )"#;
    let s = Scenario::parse(text, "nested.ron").expect("parses");
    assert!(s.issues().is_empty(), "{:?}", s.issues());
    let resolved = s.to_ron();
    assert!(resolved.contains("speed_m_per_s: 1.0"), "{resolved}");
    assert!(resolved.contains("carrier_hz: 2000000000.0"), "{resolved}");
}
