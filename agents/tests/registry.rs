//! The policy registry: one name per policy, parsed back to itself, and the name a built
//! policy reports.

use ntnsim_agents::PolicySpec;
use ntnsim_env::Env;
use ntnsim_models::world::WorldConfig;

fn small_env() -> Env {
    let mut cfg = WorldConfig::default();
    cfg.users.count = 3;
    cfg.horizon_slots = 2;
    Env::new(cfg).expect("a valid world")
}

#[test]
fn every_built_in_parses_from_its_name_and_reports_it_when_built() {
    let env = small_env();
    let names = PolicySpec::built_in_names();
    assert_eq!(
        names,
        [
            "greedy",
            "random",
            "full_power",
            "max_age",
            "max_weight",
            "whittle",
            "age_drop"
        ]
    );
    for spec in PolicySpec::built_in() {
        let name = spec.name();
        assert_eq!(PolicySpec::parse(&name).as_ref(), Ok(spec), "{name}");
        let built = spec.build(&env).expect("a built-in builds");
        assert_eq!(built.name(), name, "the built policy reports another name");
    }
}

#[test]
fn baseline_one_over_a_built_in_has_one_name() {
    let env = small_env();
    for spec in PolicySpec::built_in() {
        let over = PolicySpec::parse(&format!("full_power+{}", spec.name())).expect("composes");
        let built = over.build(&env).expect("builds");
        assert_eq!(built.name(), over.name());
        assert_eq!(PolicySpec::parse(&over.name()), Ok(over.clone()));
    }
    // Over random it is Baseline 1 itself, under its own name.
    assert_eq!(
        PolicySpec::parse("full_power+random"),
        Ok(PolicySpec::FullPower)
    );
    assert_eq!(
        PolicySpec::FullPowerOf(Box::new(PolicySpec::MaxAge)).name(),
        "full_power+max_age"
    );
}

#[test]
fn an_unknown_name_is_refused_with_every_built_in_listed() {
    let e = PolicySpec::parse("gredy").expect_err("no such policy");
    let text = e.to_string();
    for name in PolicySpec::built_in_names() {
        assert!(text.contains(&name), "{text}");
    }
    assert!(text.contains("\"gredy\""), "{text}");
    assert!(PolicySpec::parse("full_power+gredy").is_err());
}

#[test]
fn a_checkpoint_is_named_by_its_folder() {
    let dir = tempfile::tempdir().expect("a folder");
    let path = dir.path().display().to_string();
    assert!(PolicySpec::parse(&path).is_err(), "no checkpoint.json yet");
    std::fs::write(dir.path().join("checkpoint.json"), "{}").expect("written");
    let spec = PolicySpec::parse(&path).expect("a checkpoint folder");
    assert_eq!(spec, PolicySpec::Checkpoint(path.clone()));
    assert_eq!(spec.name(), path);
}

#[test]
fn a_shipped_policy_is_named_by_its_folder_and_runs_away_from_the_repository() {
    // `policies/paper-shared` is compiled in: its name alone selects it, and it fits the paper.
    let spec = PolicySpec::parse("paper-shared").expect("a shipped policy");
    assert_eq!(spec, PolicySpec::Shipped("paper-shared".into()));
    assert_eq!(spec.name(), "paper-shared");
    spec.check_fits(&ntnsim_models::world::WorldConfig::default())
        .expect("the paper's world");
    let env = ntnsim_env::Env::new(ntnsim_models::world::WorldConfig::default())
        .expect("the paper's world");
    assert!(spec.build(&env).is_ok());
    // The shipped list is the folders' (every one with a checkpoint), and an unknown name's
    // message lists them.
    assert_eq!(
        ntnsim_shipped::policy_names(),
        ["generalist", "paper-maddpg", "paper-shared"]
    );
    let e = PolicySpec::parse("paper-sharde")
        .expect_err("a typo")
        .to_string();
    assert!(e.contains("generalist, paper-maddpg, paper-shared"), "{e}");
}
