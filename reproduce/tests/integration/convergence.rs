//! The convergence section's trainings, read as `reproduce` reads them: the learning curve is
//! each training's own validation scores (fixed seeds), and the classical levels beside it are
//! played on those same seeds — checked against the greedy score the training recorded there.

use std::fs;
use std::path::Path;

use ntnsim_reproduce::convergence::{self, Evaluation};

const TRAINING: &str = "maddpg-csi0-seed1";

/// A copy of one shipped training in a fresh folder, its `evaluation.json` passed through `edit`.
fn one_training(edit: impl Fn(String) -> String) -> tempfile::TempDir {
    let from = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../policies/convergence")
        .join(TRAINING);
    let tmp = tempfile::tempdir().expect("a scratch folder");
    let to = tmp.path().join(TRAINING);
    fs::create_dir_all(to.join("last")).expect("a folder");
    for name in [
        "episodes.csv",
        "scenario.ron",
        "last/checkpoint.json",
        "last/weights.safetensors",
    ] {
        fs::copy(from.join(name), to.join(name)).expect("a shipped training file");
    }
    let evaluation = fs::read_to_string(from.join("evaluation.json")).expect("evaluation.json");
    fs::write(to.join("evaluation.json"), edit(evaluation)).expect("written");
    tmp
}

/// A short evaluation: the curve and the validation levels do not depend on it.
const AT: Evaluation = Evaluation {
    seeds: 1,
    horizon_slots: Some(5),
};

fn read(folder: &Path) -> Result<convergence::Convergence, String> {
    convergence::read(folder, AT).map_err(|e| e.to_string())
}

#[test]
fn the_curve_is_the_validation_scores_and_the_levels_play_the_same_seeds() {
    let tmp = one_training(|text| text);
    let c = read(tmp.path()).expect("the shipped training reads");
    assert_eq!(c.missing.len(), convergence::training_names().len() - 1);
    let [case] = &c.cases[..] else {
        panic!("one case, not {}", c.cases.len());
    };
    let curve = &case.trainings[0].validation;
    // `train --select-every 2` over 20 episodes scores after episodes 2, 4, …, 20; episodes.csv's
    // third line: episode 2, 0 updates, 57.297850000000004.
    let episodes: Vec<u64> = curve.iter().map(|v| v.episode).collect();
    assert_eq!(episodes, (1..=10).map(|k| 2 * k).collect::<Vec<u64>>());
    assert_eq!(
        (curve[0].updates, curve[0].mean_slot_aoi),
        (0, 57.297850000000004)
    );
    // Greedy on the first VALIDATION_EPISODES validation seeds of the training's own scenario is
    // the 56.876737500000026 its evaluation.json records (read refuses otherwise).
    let [(seed, [max_age, greedy, random])] = c.levels[0].validation[..] else {
        panic!("one training seed's levels");
    };
    assert_eq!(seed, 1);
    assert!((greedy - 56.876737500000026).abs() < 1e-9, "{greedy}");
    // The classical order in this setup: random well above both schedulers.
    assert!(
        random > max_age + 5.0 && random > greedy + 5.0,
        "{max_age} {greedy} {random}"
    );
}

#[test]
fn a_training_scored_on_other_seeds_or_none_is_refused() {
    let other = one_training(|text| text.replace("56.876737500000026", "56.9"));
    let e = read(other.path()).err().expect("refused");
    assert!(
        e.contains("evaluation.json")
            && e.contains("greedy scored 56.9")
            && e.contains("--select-episodes 10"),
        "{e}"
    );
    let none = one_training(|text| {
        text.replace(
            "\"greedy_validation_mean_slot_aoi\": 56.876737500000026",
            "\"greedy_validation_mean_slot_aoi\": null",
        )
    });
    let e = read(none.path()).err().expect("refused");
    assert!(e.contains("no greedy_validation_mean_slot_aoi"), "{e}");
}

fn training(seed: u64, curve: &[(u64, f64)]) -> convergence::Training {
    convergence::Training {
        seed,
        validation: (curve.iter())
            .map(|&(episode, mean_slot_aoi)| convergence::Scored {
                episode,
                updates: 100 * episode,
                mean_slot_aoi,
            })
            .collect(),
        per_seed: vec![],
    }
}

#[test]
fn the_rise_is_the_first_point_against_the_last_over_the_trainings() {
    // Training 1: 50 → 45, a rise of 5 / 50 = 10 %; training 2: 40 → 40, 0 %. Mean 5 %; the
    // standard deviation of {10, 0} is √50 = 7.07, its standard error √50 / √2 = 5.
    let case = convergence::Case {
        algorithm: "MADDPG",
        sigma_e: 0.0,
        trainings: vec![
            training(1, &[(2, 50.0), (4, 47.0), (6, 45.0)]),
            training(11, &[(2, 40.0), (6, 40.0)]),
        ],
        per_seed: vec![],
    };
    let (d, se) = convergence::rise(&case).expect("two points each");
    assert!(
        (d - 5.0).abs() < 1e-12 && (se - 5.0).abs() < 1e-12,
        "{d} {se}"
    );
    // A training scored once has no rise, and then neither has its case.
    let once = convergence::Case {
        trainings: vec![training(1, &[(2, 50.0)])],
        ..case
    };
    assert_eq!(convergence::rise(&once), None);
}
