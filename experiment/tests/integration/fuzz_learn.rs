//! A fuzz test of the learners' settings (issue #25): every `learn.*` field, nested ones
//! included, set to a hostile value (NaN, ±inf, 0, negative, 1e±300, integers past u64, a
//! huge count). Validating never panics; a setting that validates trains one tiny episode of
//! each algorithm without a panic, an abort or an error of its configuration — `check` and
//! `train` agree. `NTNSIM_FUZZ_CASES=2000 cargo test --release -p ntnsim-experiment --test
//! fuzz_learn` runs it longer.

use ntnsim_agents::learned::config::{Algorithm, LearnConfig};
use ntnsim_experiment::progress::Silent;
use ntnsim_experiment::scenario::Scenario;
use ntnsim_experiment::train::{TrainError, TrainOptions, train};
use proptest::prelude::*;

const HOSTILE: [&str; 13] = [
    "NaN",
    "inf",
    "-inf",
    "0",
    "-1",
    "1e300",
    "-1e300",
    "1e-300",
    "18446744073709551615",
    "4294967296",
    "0.5",
    "2",
    "100000000",
];

/// Every leaf field of the learners' settings, as `learn.…` paths, found from the default's
/// own JSON (so a field added later is fuzzed too).
fn learn_fields() -> Vec<String> {
    fn walk(prefix: &str, v: &serde_json::Value, out: &mut Vec<String>) {
        match v {
            serde_json::Value::Object(map) => {
                for (k, v) in map {
                    walk(&format!("{prefix}.{k}"), v, out);
                }
            }
            serde_json::Value::Array(items) if !items.is_empty() => {
                for (i, v) in items.iter().enumerate() {
                    walk(&format!("{prefix}.{i}"), v, out);
                }
            }
            _ => out.push(prefix.to_owned()),
        }
    }
    // The optional parts too: a guide, a shared architecture.
    let config = LearnConfig {
        guide: Some(Default::default()),
        ..LearnConfig::default()
    };
    let mut out = Vec::new();
    walk("learn", &serde_json::to_value(&config).unwrap(), &mut out);
    out.push("learn.architecture".to_owned());
    out
}

fn cases() -> u32 {
    std::env::var("NTNSIM_FUZZ_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(48)
}

/// A tiny world: 2 users, 3-slot episodes, 4-unit networks, a small buffer.
fn tiny() -> Scenario {
    let sets: Vec<String> = [
        "world.horizon_slots=3",
        "world.users.count=2",
        "learn.actor_hidden=[4]",
        "learn.critic_hidden=[4]",
        "learn.warmup=2",
        "learn.batch=2",
        "learn.buffer=16",
        "learn.search.population=1",
        "learn.search.episodes=1",
    ]
    .iter()
    .map(|s| (*s).to_owned())
    .collect();
    Scenario::default().apply_sets(&sets).unwrap()
}

fn check_and_train(path: &str, value: &str, guided: bool) -> Result<(), TestCaseError> {
    let mut base = tiny();
    if guided {
        base.learn.guide = Some(Default::default());
    }
    let Ok(s) = base.apply_sets(&[format!("{path}={value}")]) else {
        return Ok(());
    };
    if !s.issues().is_empty() {
        return Ok(());
    }
    for algorithm in [Algorithm::Maddpg, Algorithm::Search] {
        let dir = tempfile::tempdir().unwrap();
        let opts = TrainOptions {
            algorithm,
            episodes: 1,
            out: dir.path().join("t"),
            checkpoint_every: 0,
            resume: None,
            init_actors: None,
            eval_episodes: 1,
            select_every: 0,
            select_episodes: 1,
            force: false,
        };
        match train(&s, &opts, &Silent) {
            Ok(report) => prop_assert!(
                report.learned_mean_slot_aoi.is_finite(),
                "{path}={value}: AoI {}",
                report.learned_mean_slot_aoi
            ),
            // Refused up front with what is wrong (memory), never in the middle of a run.
            Err(TrainError::Input(_)) => {}
            Err(e) => prop_assert!(false, "{path}={value} validated, then training failed: {e}"),
        }
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(cases()))]
    #[test]
    fn hostile_learner_settings_never_panic(
        field in any::<prop::sample::Index>(),
        value in 0..HOSTILE.len(),
        guided in any::<bool>(),
    ) {
        let fields = learn_fields();
        let path = &fields[field.index(fields.len())];
        check_and_train(path, HOSTILE[value], guided)?;
    }
}

#[test]
fn every_learner_field_is_fuzzed() {
    let fields = learn_fields();
    for expected in [
        "learn.actor_lr",
        "learn.search.sigma",
        "learn.guide.residual_scale",
        "learn.tau",
    ] {
        assert!(
            fields.iter().any(|f| f == expected),
            "{expected} missing from {fields:?}"
        );
    }
}
