//! Embeds the repository's `scenarios/*.ron` and the policy folders of `policies/` (those
//! holding a `checkpoint.json` and its `weights.safetensors`, or a learned index's `index.json`) into the library, in name order,
//! so the list never drifts from the folders.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

fn sorted(dir: &Path) -> Vec<PathBuf> {
    let mut entries: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.expect("a readable folder entry").path())
        .collect();
    entries.sort();
    entries
}

/// A file or folder's name, as the Rust source names it.
fn name_of(path: &Path) -> &str {
    path.file_name()
        .and_then(|s| s.to_str())
        .expect("a UTF-8 name")
}

fn main() {
    let root =
        PathBuf::from(std::env::var("CARGO_MANIFEST_DIR").expect("cargo sets it")).join("..");
    let (scenarios, policies) = (root.join("scenarios"), root.join("policies"));
    println!("cargo:rerun-if-changed={}", scenarios.display());
    println!("cargo:rerun-if-changed={}", policies.display());
    let mut out = String::from(
        "/// The shipped scenarios, by name.\npub static SCENARIOS: &[ShippedScenario] = &[\n",
    );
    for path in sorted(&scenarios) {
        if path.extension().is_some_and(|e| e == "ron") {
            println!("cargo:rerun-if-changed={}", path.display());
            let name = path
                .file_stem()
                .and_then(|s| s.to_str())
                .expect("a UTF-8 name");
            let _ = writeln!(
                out,
                "    ShippedScenario {{ name: {name:?}, text: include_str!({:?}) }},",
                path.display().to_string()
            );
        }
    }
    out.push_str(
        "];\n/// The shipped policies, by name.\npub static POLICIES: &[ShippedPolicy] = &[\n",
    );
    for dir in sorted(&policies) {
        let (meta, weights) = (dir.join("checkpoint.json"), dir.join("weights.safetensors"));
        if meta.is_file() && weights.is_file() {
            println!("cargo:rerun-if-changed={}", meta.display());
            println!("cargo:rerun-if-changed={}", weights.display());
            let name = name_of(&dir);
            let _ = writeln!(
                out,
                "    ShippedPolicy {{ name: {name:?}, checkpoint: include_str!({:?}), weights: include_bytes!({:?}) }},",
                meta.display().to_string(),
                weights.display().to_string()
            );
        }
    }
    out.push_str("];\n/// The shipped learned-index policies, by name.\npub static INDEX_POLICIES: &[ShippedIndex] = &[\n");
    for dir in sorted(&policies) {
        let index = dir.join("index.json");
        if index.is_file() {
            println!("cargo:rerun-if-changed={}", index.display());
            let name = name_of(&dir);
            let _ = writeln!(
                out,
                "    ShippedIndex {{ name: {name:?}, index: include_str!({:?}) }},",
                index.display().to_string()
            );
        }
    }
    out.push_str("];\n");
    let target = PathBuf::from(std::env::var("OUT_DIR").expect("cargo sets it")).join("shipped.rs");
    std::fs::write(&target, out).unwrap_or_else(|e| panic!("{}: {e}", target.display()));
}
