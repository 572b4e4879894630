//! The policy registry: one name per policy, parsed back to itself, and the name a built
//! policy reports.

use ntnsim_agents::baselines::GreedyPolicy;
use ntnsim_agents::{BUILT_INS, BuiltIn, Policy, PolicySpec, Registry, Role};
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
            "zero",
            "noise",
            "max_age",
            "max_weight",
            "whittle",
            "age_drop",
            "optimiser"
        ]
    );
    for spec in PolicySpec::built_ins() {
        let name = spec.name();
        assert_eq!(PolicySpec::parse(&name).as_ref(), Ok(&spec), "{name}");
        let built = spec.build(&env).expect("a built-in builds");
        assert_eq!(built.name(), name, "the built policy reports another name");
    }
}

#[test]
fn baseline_one_over_a_built_in_has_one_name() {
    let env = small_env();
    for spec in PolicySpec::built_ins() {
        let over = PolicySpec::parse(&format!("full_power+{}", spec.name())).expect("composes");
        let built = over.build(&env).expect("builds");
        assert_eq!(built.name(), over.name());
        assert_eq!(PolicySpec::parse(&over.name()), Ok(over.clone()));
    }
    // Over random it is Baseline 1 itself, under its own name.
    assert_eq!(
        PolicySpec::parse("full_power+random"),
        Ok(const { PolicySpec::built_in("full_power") })
    );
    assert_eq!(
        PolicySpec::FullPowerOf(Box::new(const { PolicySpec::built_in("max_age") })).name(),
        "full_power+max_age"
    );
}

#[test]
fn baseline_one_composes_over_a_shipped_policy_too() {
    // `full_power+paper-shared`: the shipped ranked policy with its powers held at the
    // maximum, named as given (and refused with the whole argument when the inner name is no
    // policy).
    let over = PolicySpec::parse("full_power+paper-shared").expect("composes");
    assert_eq!(
        over,
        PolicySpec::FullPowerOf(Box::new(PolicySpec::Shipped("paper-shared".into())))
    );
    assert_eq!(over.name(), "full_power+paper-shared");
    let e = PolicySpec::parse("full_power+no-such-folder").expect_err("no inner policy");
    assert_eq!(e.argument, "full_power+no-such-folder");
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
        [
            "generalist",
            "paper-full-maddpg",
            "paper-full-vfrl",
            "paper-maddpg",
            "paper-shared"
        ]
    );
    let e = PolicySpec::parse("paper-sharde")
        .expect_err("a typo")
        .to_string();
    assert!(
        e.contains("generalist, paper-full-maddpg, paper-full-vfrl, paper-maddpg, paper-shared"),
        "{e}"
    );
}

/// A policy that is not built in: greedy under another name, as a user's would be.
struct Renamed(GreedyPolicy);

impl Policy for Renamed {
    fn name(&self) -> &str {
        "greedy_twin"
    }
    fn reset(&mut self, seed: u64) {
        self.0.reset(seed);
    }
    fn act(&mut self, env: &Env, actions: &mut [Vec<f32>]) {
        self.0.act(env, actions);
    }
}

#[test]
fn adding_a_policy_is_one_entry_in_the_table() {
    let entry = BuiltIn {
        name: "greedy_twin",
        scenario_name: "GreedyTwin",
        summary: "greedy under another name",
        role: Role::Classical,
        build: || Box::new(Renamed(GreedyPolicy::default())),
    };
    let table: Vec<BuiltIn> = BUILT_INS.iter().copied().chain([entry]).collect();
    let registry = Registry::new(Box::leak(table.into_boxed_slice()));
    // Listed by name (the help, the error of an unknown name) and with its help line.
    assert_eq!(
        registry.names().last().map(String::as_str),
        Some("greedy_twin")
    );
    assert!(
        registry
            .help()
            .ends_with("greedy_twin (greedy under another name)")
    );
    // Parsed, alone and under Baseline 1, and built to a policy that reports its name.
    let spec = registry.named("greedy_twin").expect("parsed");
    assert_eq!(
        spec.build(&small_env()).expect("built").name(),
        "greedy_twin"
    );
    let over = registry.named("full_power+greedy_twin").expect("composed");
    assert_eq!(over.name(), "full_power+greedy_twin");
    assert_eq!(over.build(&small_env()).expect("built").name(), over.name());
    // Listed where its role says: among the classical schedulers compare and suite hold
    // every policy to, after the standard ones.
    let classical: Vec<String> = registry
        .with_role(Role::Classical)
        .iter()
        .map(PolicySpec::name)
        .collect();
    let standard = Registry::STANDARD.with_role(Role::Classical).len();
    assert_eq!(classical.len(), standard + 1);
    assert_eq!(classical.last().map(String::as_str), Some("greedy_twin"));
    // Named in a scenario file by its scenario name.
    assert_eq!(
        registry.in_scenario("GreedyTwin").map(|b| b.name),
        Some("greedy_twin")
    );
    let ron = ron::to_string(&spec).expect("serialised");
    assert_eq!(ron, "GreedyTwin");
    // The standard registry does not know it.
    assert!(PolicySpec::parse("greedy_twin").is_err());
}

#[test]
fn every_built_in_reads_back_from_its_scenario_form() {
    for spec in PolicySpec::built_ins() {
        for s in [
            spec.clone(),
            PolicySpec::FullPowerOf(Box::new(spec.clone())),
        ] {
            let text = ron::to_string(&s).expect("serialised");
            let back: PolicySpec = ron::from_str(&text).expect("read back");
            assert_eq!(back, s, "{text}");
            let json = serde_json::to_string(&s).expect("as JSON");
            assert_eq!(
                serde_json::from_str::<PolicySpec>(&json).expect("from JSON"),
                s
            );
        }
    }
    // The scenario form is the one files have always used.
    let max_age = PolicySpec::built_in("max_age");
    assert_eq!(ron::to_string(&max_age).expect("ron"), "MaxAge");
    let over = PolicySpec::FullPowerOf(Box::new(max_age));
    assert_eq!(ron::to_string(&over).expect("ron"), "FullPowerOf(MaxAge)");
    let e = ron::from_str::<PolicySpec>("Gredy")
        .expect_err("no such policy")
        .to_string();
    assert!(
        e.contains("Gredy") && e.contains("`Greedy`") && e.contains("`Shipped`"),
        "{e}"
    );
}
