//! Where a scenario comes from: a file, a shipped scenario's name (an installed binary or
//! wheel has no `scenarios/` folder at hand), RON text, or JSON text (a Python dict) — each
//! through the same overrides, validation and messages.

use std::path::{Path, PathBuf};

use ntnsim_experiment::scenario::{Scenario, Source, resolve, resolve_source};

const LIMIT: u128 = 1 << 40;

fn repository_scenarios() -> Vec<String> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../scenarios");
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .expect("scenarios/")
        .filter_map(|e| {
            let p = e.expect("an entry").path();
            (p.extension()? == "ron").then(|| p.file_stem()?.to_str().map(str::to_owned))?
        })
        .collect();
    names.sort();
    names
}

#[test]
fn every_repository_scenario_ships_and_resolves_by_name() {
    assert_eq!(ntnsim_shipped::scenario_names(), repository_scenarios());
    for name in ntnsim_shipped::scenario_names() {
        // The test runs in experiment/, where no file of that name is: the shipped one is used,
        // byte for byte the file's.
        let shipped = resolve(Path::new(name), &[], None, LIMIT).expect("it validates");
        let file =
            PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(format!("../scenarios/{name}.ron"));
        let from_file = resolve(&file, &[], None, LIMIT).expect("it validates");
        assert_eq!(shipped.digest(), from_file.digest(), "{name}");
    }
    // `paper.ron` names it too; a name that ships nothing is a file that cannot be read.
    assert!(resolve(Path::new("paper.ron"), &[], None, LIMIT).is_ok());
    let e = resolve(Path::new("papr"), &[], None, LIMIT)
        .unwrap_err()
        .to_string();
    assert!(e.contains("papr"), "{e}");
}

#[test]
fn text_and_json_sources_take_the_same_overrides_and_checks() {
    let ron = "(name: \"mine\", world: (users: (count: 12)))";
    let s = resolve_source(
        Source::Ron {
            text: ron,
            label: "<text>",
        },
        &["seed=5".into()],
        None,
        LIMIT,
    )
    .expect("valid");
    assert_eq!(
        (s.name.as_str(), s.world.users.count, s.seed),
        ("mine", 12, 5)
    );
    let json = r#"{"name": "mine", "world": {"users": {"count": 12}, "timing": "Event"}}"#;
    let j = resolve_source(
        Source::Json {
            text: json,
            label: "<dict>",
        },
        &["seed=5".into()],
        None,
        LIMIT,
    )
    .expect("valid");
    assert_eq!(j.world.timing, ntnsim_models::world::Timing::Event);
    assert_eq!(j.world.users.count, 12);
    // A bad value is named by its path, with the source's label; a syntax error by its line.
    let bad = r#"{"world": {"users": {"count": 0}}}"#;
    let e = resolve_source(
        Source::Json {
            text: bad,
            label: "<dict>",
        },
        &[],
        None,
        LIMIT,
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("<dict>") && e.contains("world.users.count"),
        "{e}"
    );
    let e = Scenario::parse_json("{\n  \"world\": {\"users\": 3}\n}", "<dict>")
        .unwrap_err()
        .to_string();
    assert!(e.contains("<dict>:2:"), "{e}");
}
