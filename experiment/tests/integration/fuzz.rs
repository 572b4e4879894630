//! A fuzz test of the scenario loader (issue #12): random byte edits and hostile numbers (NaN,
//! ±inf, 0, negative, 1e±300, integers past u64) in every shipped scenario. Loading and
//! validating never panic; a scenario that validates runs (a few slots) without an error of
//! its configuration and with finite results — `check` and `run` agree. 200 cases in CI, a
//! few seconds; `NTNSIM_FUZZ_CASES=20000 cargo test --release -p ntnsim-experiment --test fuzz` runs it
//! longer.

use std::path::PathBuf;

use ntnsim_env::EnvError;
use ntnsim_experiment::run::{RunError, run};
use ntnsim_experiment::scenario::Scenario;
use proptest::prelude::*;

const HOSTILE: [&str; 12] = [
    "NaN",
    "inf",
    "-inf",
    "0",
    "-1",
    "1e300",
    "-1e300",
    "1e-300",
    "18446744073709551615",
    "99999999999999999999999",
    "0.0",
    "-0.0",
];

fn shipped() -> Vec<(String, String)> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../scenarios");
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "ron"))
        .collect();
    files.sort();
    files
        .into_iter()
        .map(|p| {
            (
                p.display().to_string(),
                std::fs::read_to_string(&p).unwrap(),
            )
        })
        .collect()
}

/// The byte ranges of the number literals in `text`.
fn numbers(text: &str) -> Vec<(usize, usize)> {
    let bytes = text.as_bytes();
    let mut out = Vec::new();
    let mut i = 0;
    while i < bytes.len() {
        let starts = bytes[i].is_ascii_digit()
            && (i == 0 || !(bytes[i - 1].is_ascii_alphanumeric() || bytes[i - 1] == b'_'));
        if starts {
            let j = (i..bytes.len())
                .find(|&j| !(bytes[j].is_ascii_alphanumeric() || matches!(bytes[j], b'.' | b'_')))
                .unwrap_or(bytes.len());
            out.push((i, j));
            i = j;
        } else {
            i += 1;
        }
    }
    out
}

fn cases() -> u32 {
    std::env::var("NTNSIM_FUZZ_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(200)
}

fn check_and_run(text: &str) -> Result<(), TestCaseError> {
    let Ok(mut s) = Scenario::parse(text, "fuzzed.ron") else {
        return Ok(());
    };
    if !s.issues().is_empty() {
        return Ok(());
    }
    // A short run of what `check` accepted (large worlds are left to `check` alone).
    s.world.horizon_slots = s.world.horizon_slots.min(3);
    if s.world.users.count > 2_000 {
        return Ok(());
    }
    match run(&s, s.seed) {
        Ok(out) => {
            let m = &out.summary;
            prop_assert!(
                m.mean_slot_aoi.is_finite(),
                "mean slot AoI {}",
                m.mean_slot_aoi
            );
            prop_assert!(m.mean_continuous_aoi_s.is_finite());
            prop_assert!(m.simulated_s.is_finite());
        }
        Err(RunError::Env(EnvError::Config(issues))) => {
            prop_assert!(false, "check accepted what run refuses: {issues:?}");
        }
        // A checkpoint policy that does not fit an edited world is bad input, said as such.
        Err(RunError::Checkpoint(_)) => {}
        Err(e) => prop_assert!(false, "a valid scenario failed: {e}"),
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(cases()))]
    #[test]
    fn hostile_numbers_and_byte_edits_never_panic(
        file in any::<prop::sample::Index>(),
        number in any::<prop::sample::Index>(),
        value in 0..HOSTILE.len(),
        edits in prop::collection::vec((any::<prop::sample::Index>(), 0u8..4, any::<u8>()), 0..3),
    ) {
        let files = shipped();
        let (_, original) = &files[file.index(files.len())];
        let mut text = original.clone();
        let spans = numbers(&text);
        if !spans.is_empty() {
            let (a, b) = spans[number.index(spans.len())];
            text.replace_range(a..b, HOSTILE[value]);
        }
        let mut bytes = text.into_bytes();
        for (at, op, byte) in edits {
            if bytes.is_empty() {
                break;
            }
            let i = at.index(bytes.len());
            match op {
                0 => {
                    bytes.remove(i);
                }
                1 => bytes.insert(i, byte),
                2 => bytes[i] = byte,
                _ => bytes.truncate(i),
            }
        }
        check_and_run(&String::from_utf8_lossy(&bytes))?;
    }
}

#[test]
fn the_unedited_scenarios_validate_and_run() {
    // The fuzz test's baseline: without edits every shipped scenario reaches the run, so the
    // cases above exercise the run path, not only the parser.
    for (name, text) in shipped() {
        let s = Scenario::parse(&text, &name).unwrap();
        assert!(s.issues().is_empty(), "{name}: {:?}", s.issues());
        check_and_run(&text).unwrap();
    }
}
