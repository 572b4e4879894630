//! A fuzz test of checkpoint files (issue #25): a saved checkpoint's `checkpoint.json` with a
//! field set to a hostile value, or its safetensors header edited byte by byte. Loading never
//! panics or aborts; a checkpoint that loads plays as a policy and restores as a trainer
//! without a panic (an error, if any, names what is wrong). `NTNSIM_FUZZ_CASES=5000 cargo test
//! --release -p ntnsim-agents --test checkpoint_fuzz` runs it longer.

use ntnsim_agents::Policy;
use ntnsim_agents::action_buffers;
use ntnsim_agents::learned::checkpoint;
use ntnsim_agents::learned::config::{Algorithm, LearnConfig};
use ntnsim_agents::learned::maddpg::Trainer;
use ntnsim_env::Env;
use ntnsim_models::world::WorldConfig;
use proptest::prelude::*;

const HOSTILE: [&str; 14] = [
    "null",
    "-1",
    "0",
    "1e300",
    "-1e300",
    "18446744073709551615",
    "100000000",
    "0.5",
    "2",
    "\"x\"",
    "[]",
    "[0]",
    "{}",
    "true",
];

fn cases() -> u32 {
    std::env::var("NTNSIM_FUZZ_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(128)
}

fn world() -> WorldConfig {
    let mut cfg = WorldConfig::default();
    cfg.users.count = 3;
    cfg.horizon_slots = 3;
    cfg
}

/// A saved checkpoint of the tiny world's agents, its two files' bytes.
fn saved() -> (String, Vec<u8>) {
    let env = Env::new(world()).unwrap();
    let obs: Vec<usize> = env.agents().iter().map(|a| a.observation_size).collect();
    let act: Vec<usize> = env.agents().iter().map(|a| a.action_size).collect();
    let config = LearnConfig {
        actor_hidden: vec![4],
        critic_hidden: vec![4],
        batch: 2,
        warmup: 2,
        buffer: 8,
        ..LearnConfig::default()
    };
    let m = Trainer::new(Algorithm::Maddpg, config, &obs, &act, 3).unwrap();
    let dir = tempfile::tempdir().unwrap();
    checkpoint::save(dir.path(), &m, "digest", 1, 3).unwrap();
    (
        std::fs::read_to_string(dir.path().join(checkpoint::META_FILE)).unwrap(),
        std::fs::read(dir.path().join(checkpoint::WEIGHTS_FILE)).unwrap(),
    )
}

/// Every leaf of `v` as a JSON pointer.
fn pointers(v: &serde_json::Value, at: String, out: &mut Vec<String>) {
    match v {
        serde_json::Value::Object(map) => map
            .iter()
            .for_each(|(k, v)| pointers(v, format!("{at}/{k}"), out)),
        serde_json::Value::Array(items) => items
            .iter()
            .enumerate()
            .for_each(|(i, v)| pointers(v, format!("{at}/{i}"), out)),
        _ => out.push(at),
    }
}

/// Loads the edited checkpoint and, if it loads, plays and restores it.
fn use_it(meta: &str, weights: &[u8]) -> Result<(), TestCaseError> {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join(checkpoint::META_FILE), meta).unwrap();
    std::fs::write(dir.path().join(checkpoint::WEIGHTS_FILE), weights).unwrap();
    let Ok(loaded) = checkpoint::load(dir.path()) else {
        return Ok(());
    };
    let mut env = Env::new(world()).unwrap();
    if let Ok(mut policy) = loaded.policy_for(&env) {
        env.reset(1).unwrap();
        let mut actions = action_buffers(&env);
        policy.act(&env, &mut actions);
        prop_assert!(
            env.step(&actions).is_ok(),
            "a policy that loaded played a bad action"
        );
    }
    let _ = loaded.trainer();
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(cases()))]
    #[test]
    fn an_edited_checkpoint_never_panics(
        field in any::<prop::sample::Index>(),
        value in 0..HOSTILE.len(),
        edits in prop::collection::vec((any::<prop::sample::Index>(), any::<u8>()), 0..4),
        header in any::<bool>(),
    ) {
        let (meta, mut weights) = saved();
        let mut json: serde_json::Value = serde_json::from_str(&meta).unwrap();
        let mut all = Vec::new();
        pointers(&json, String::new(), &mut all);
        let at = &all[field.index(all.len())];
        if let Some(slot) = json.pointer_mut(at) {
            *slot = serde_json::from_str(HOSTILE[value]).unwrap();
        }
        if header {
            // The safetensors header: its 8-byte length, then its JSON.
            let len = 8 + u64::from_le_bytes(weights[..8].try_into().unwrap()) as usize;
            for (i, byte) in edits {
                let k = i.index(len.min(weights.len()));
                weights[k] = byte;
            }
        }
        use_it(&serde_json::to_string(&json).unwrap(), &weights)?;
    }
}
