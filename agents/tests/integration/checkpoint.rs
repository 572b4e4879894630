//! Issue #25's checkpoint cases (6, 11, 21): a checkpoint is checked whole on load — its
//! metadata's every value within the scenario's ranges, its tensors finite and of their
//! variables' sizes, its weights the ones its metadata describes — and refused with what is
//! wrong; a save that cannot finish leaves no empty folder and is a failure, not bad input.

use std::path::Path;

use ntnsim_agents::learned::checkpoint::{self, CheckpointError};
use ntnsim_agents::learned::config::{Algorithm, LearnConfig};
use ntnsim_agents::learned::maddpg::Trainer;

fn tiny_trainer() -> Trainer {
    let config = LearnConfig {
        actor_hidden: vec![4],
        critic_hidden: vec![4],
        batch: 4,
        warmup: 4,
        buffer: 16,
        ..LearnConfig::default()
    };
    Trainer::new(Algorithm::Maddpg, config, &[6, 5], &[3, 2], 7).expect("a trainer")
}

fn saved(dir: &Path) {
    checkpoint::save(dir, &tiny_trainer(), "digest", 2, 7).expect("saved");
}

/// The metadata with `edit` applied to its JSON.
fn edited(dir: &Path, edit: impl FnOnce(&mut serde_json::Value)) {
    let path = dir.join(checkpoint::META_FILE);
    let mut meta: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    edit(&mut meta);
    std::fs::write(&path, serde_json::to_string_pretty(&meta).unwrap()).unwrap();
}

/// An edit of a checkpoint's metadata.
type Edit = fn(&mut serde_json::Value);

fn refused_with(dir: &Path, words: &str) {
    match checkpoint::load(dir) {
        Err(e) => assert!(e.to_string().contains(words), "{e}"),
        Ok(_) => panic!("a checkpoint that should be refused ({words}) loaded"),
    }
}

#[test]
fn metadata_out_of_its_ranges_is_refused_whole() {
    // Case 6: `architecture: Shared((hidden: 100000000))` aborted every command that loaded
    // it (exit 134); format 0 or 2, actor_lr −1, gamma 2, batch 0, noise_std −1e300,
    // size.uavs 0 and optimizer_steps 2⁶⁴−1 all loaded.
    let cases: [(&str, Edit); 8] = [
        ("config.architecture.hidden", |m| {
            m["config"]["architecture"] = serde_json::json!({"Shared": {"hidden": 100000000}})
        }),
        ("format", |m| m["format"] = 2.into()),
        ("config.actor_lr", |m| {
            m["config"]["actor_lr"] = (-1.0).into()
        }),
        ("config.gamma", |m| m["config"]["gamma"] = 2.0.into()),
        ("config.batch", |m| m["config"]["batch"] = 0.into()),
        ("noise_std", |m| m["noise_std"] = (-1e300).into()),
        (
            "size.uavs",
            |m| {
                m["size"] = serde_json::json!({"users": 4, "uavs": 0, "subchannels": 8, "tasks_per_user": 5})
            },
        ),
        ("optimizer_steps", |m| {
            m["optimizer_steps"] = serde_json::json!([[u64::MAX, 1], [1, 1]])
        }),
    ];
    for (field, edit) in cases {
        let dir = tempfile::tempdir().unwrap();
        saved(dir.path());
        edited(dir.path(), edit);
        refused_with(dir.path(), field);
    }
}

#[test]
fn tensors_that_are_not_finite_or_not_their_size_are_refused() {
    // Case 6: NaN weights ran silently; an Adam moment of the wrong size loaded and failed in
    // the middle of a training.
    let dir = tempfile::tempdir().unwrap();
    saved(dir.path());
    let weights = dir.path().join(checkpoint::WEIGHTS_FILE);
    let bytes = std::fs::read(&weights).unwrap();
    let tensors = safetensors::SafeTensors::deserialize(&bytes).unwrap();
    let mut named: Vec<(String, Vec<u8>, Vec<usize>)> = tensors
        .tensors()
        .into_iter()
        .map(|(n, v)| (n, v.data().to_vec(), v.shape().to_vec()))
        .collect();
    named.sort();
    let rewrite = |named: &[(String, Vec<u8>, Vec<usize>)]| {
        let views: Vec<(String, safetensors::tensor::TensorView<'_>)> = named
            .iter()
            .map(|(n, d, s)| {
                let v = safetensors::tensor::TensorView::new(safetensors::Dtype::F32, s.clone(), d)
                    .unwrap();
                (n.clone(), v)
            })
            .collect();
        let bytes = safetensors::serialize(views, None).unwrap();
        std::fs::write(&weights, bytes).unwrap();
        // The digest is left out: these are the tensor checks, not the digest's.
        edited(dir.path(), |m| {
            m.as_object_mut().unwrap().remove("weights_digest");
        });
    };
    let mut nan = named.clone();
    let actor = nan
        .iter_mut()
        .find(|t| t.0.starts_with("agent0.actor"))
        .unwrap();
    actor.1[..4].copy_from_slice(&f32::NAN.to_le_bytes());
    rewrite(&nan);
    refused_with(dir.path(), "NaN");
    let mut short = named.clone();
    let moment = short.iter_mut().find(|t| t.0.contains("adam_m")).unwrap();
    moment.1.truncate(4);
    moment.2 = vec![1];
    rewrite(&short);
    let resumed = checkpoint::load(dir.path()).and_then(|l| l.trainer().map(|_| ()));
    let e = resumed.expect_err("a moment of the wrong size");
    assert!(e.to_string().contains("values, its variable"), "{e}");
}

#[test]
fn weights_that_are_not_the_ones_the_metadata_describes_are_refused() {
    // Case 11: a re-save of final/ killed between its two files left episode 4's weights under
    // episode 2's metadata, and resume took them. The metadata keeps a digest of the weights.
    let dir = tempfile::tempdir().unwrap();
    saved(dir.path());
    let other = tempfile::tempdir().unwrap();
    // Other weights: the same shapes, another seed.
    let another = Trainer::new(
        Algorithm::Maddpg,
        tiny_trainer().config.clone(),
        &[6, 5],
        &[3, 2],
        8,
    )
    .expect("a trainer");
    checkpoint::save(other.path(), &another, "digest", 4, 8).unwrap();
    std::fs::copy(
        other.path().join(checkpoint::WEIGHTS_FILE),
        dir.path().join(checkpoint::WEIGHTS_FILE),
    )
    .unwrap();
    refused_with(dir.path(), "not the weights its checkpoint.json describes");
}

#[test]
fn a_save_that_cannot_finish_is_a_failure_and_leaves_no_folder() {
    // Case 21: a full disk while saving a checkpoint exited 2 (it is a failure: 1) and left an
    // empty checkpoint folder. A folder whose parent is a file cannot be made: the same path.
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("file"), "x").unwrap();
    let target = dir.path().join("file").join("final");
    let e = checkpoint::save(&target, &tiny_trainer(), "digest", 1, 7).expect_err("no folder");
    assert!(matches!(e, CheckpointError::Write { .. }), "{e:?}");
    let full = dir.path().join("ok");
    std::fs::create_dir_all(full.join(checkpoint::WEIGHTS_FILE)).unwrap();
    let e = checkpoint::save(&full, &tiny_trainer(), "digest", 1, 7).expect_err("weights blocked");
    assert!(matches!(e, CheckpointError::Write { .. }), "{e:?}");
    // A folder the save makes and cannot fill goes again: a path of 4 070 bytes can be made
    // a folder, but no file in it can be named (PATH_MAX is 4 096).
    let mut deep = dir.path().to_path_buf();
    while deep.as_os_str().len() < 4070 {
        let room = 4070 - deep.as_os_str().len() - 1;
        deep.push("d".repeat(room.clamp(1, 200)));
    }
    std::fs::create_dir_all(deep.parent().unwrap()).unwrap();
    let e = checkpoint::save(&deep, &tiny_trainer(), "digest", 1, 7).expect_err("no file there");
    assert!(matches!(e, CheckpointError::Write { .. }), "{e:?}");
    assert!(!deep.exists(), "the save left its empty folder");
}
