//! The shape of the source tree, held by a test: crates depend one way, down the layers of
//! DESIGN.md; no module imports a module that imports it back (a module may use its parent's
//! and its children's items: those edges are the tree itself); and no source file outside a
//! `tests/` folder reaches 500 lines.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// Every crate of the workspace: its folder, its package name, and the workspace crates it
/// may depend on (the layers below it).
const CRATES: [(&str, &str, &[&str]); 11] = [
    ("engine", "ntnsim-engine", &[]),
    ("files", "ntnsim-files", &[]),
    ("shipped", "ntnsim-shipped", &[]),
    ("models", "ntnsim-models", &["ntnsim-engine"]),
    ("env", "ntnsim-env", &["ntnsim-engine", "ntnsim-models"]),
    (
        "agents",
        "ntnsim-agents",
        &[
            "ntnsim-engine",
            "ntnsim-models",
            "ntnsim-env",
            "ntnsim-files",
            "ntnsim-shipped",
        ],
    ),
    ("experiment", "ntnsim-experiment", &LIBRARY),
    ("reproduce", "ntnsim-reproduce", &EXPERIMENT),
    ("bench", "ntnsim-bench", &EXPERIMENT),
    ("python", "ntnsim-python", &EXPERIMENT),
    (".", "ntnsim", &BINARY),
];

const LIBRARY: [&str; 6] = [
    "ntnsim-engine",
    "ntnsim-models",
    "ntnsim-env",
    "ntnsim-agents",
    "ntnsim-files",
    "ntnsim-shipped",
];
const EXPERIMENT: [&str; 7] = [
    "ntnsim-engine",
    "ntnsim-models",
    "ntnsim-env",
    "ntnsim-agents",
    "ntnsim-files",
    "ntnsim-shipped",
    "ntnsim-experiment",
];
const BINARY: [&str; 9] = [
    "ntnsim-engine",
    "ntnsim-models",
    "ntnsim-env",
    "ntnsim-agents",
    "ntnsim-files",
    "ntnsim-shipped",
    "ntnsim-experiment",
    "ntnsim-reproduce",
    "ntnsim-bench",
];

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The workspace crates `manifest` depends on, in any dependency table.
fn workspace_dependencies(manifest: &str) -> BTreeSet<String> {
    let mut found = BTreeSet::new();
    let mut in_dependencies = false;
    for line in manifest.lines().map(str::trim) {
        if line.starts_with('[') {
            in_dependencies = line.contains("dependencies");
            continue;
        }
        if in_dependencies
            && let Some(name) = line.split(['=', '.', ' ']).next()
            && name.starts_with("ntnsim")
        {
            found.insert(name.to_owned());
        }
    }
    found
}

#[test]
fn crates_depend_only_on_the_layers_below() {
    for (folder, name, allowed) in CRATES {
        let manifest = std::fs::read_to_string(root().join(folder).join("Cargo.toml"))
            .expect("every crate has a manifest");
        // The root manifest also declares the workspace's dependency table: its package's
        // own tables start at `[package]`.
        let own = if folder == "." {
            &manifest[manifest.find("[package]").expect("the root package")..]
        } else {
            &manifest[..]
        };
        for dependency in workspace_dependencies(own) {
            assert!(
                allowed.contains(&dependency.as_str()),
                "{name} depends on {dependency}, which is not below it"
            );
        }
    }
}

/// Every `.rs` file under `dir`, sorted.
fn rust_files(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    let Ok(entries) = std::fs::read_dir(dir) else {
        return out;
    };
    for entry in entries.flatten() {
        let path = entry.path();
        if path.is_dir() {
            out.extend(rust_files(&path));
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
    out.sort();
    out
}

/// The module path of a source file under `src`: `a/b.rs` and `a/b/mod.rs` are `a::b`, the
/// crate root is empty.
fn module_of(src: &Path, file: &Path) -> Vec<String> {
    let relative = file.strip_prefix(src).expect("under src");
    let mut parts: Vec<String> = relative
        .iter()
        .map(|p| p.to_string_lossy().into_owned())
        .collect();
    let last = parts.pop().expect("a file name");
    let stem = last.trim_end_matches(".rs");
    if !matches!(stem, "mod" | "lib" | "main") {
        parts.push(stem.to_owned());
    }
    parts
}

/// The code of `text` without its comments (line comments; block comments are not used).
fn code(text: &str) -> String {
    text.lines()
        .map(|l| l.split("//").next().unwrap_or(""))
        .collect::<Vec<_>>()
        .join("\n")
}

/// Every path `text` names from `crate::` or `super::`, as (`super` levels or none for
/// `crate`, the segments after it); `use a::{b, c::d}` gives one path per item.
fn paths(text: &str) -> Vec<(Option<usize>, Vec<String>)> {
    let bytes = text.as_bytes();
    let mut out = Vec::new();
    let mut i = 0;
    while i < bytes.len() {
        if !text.is_char_boundary(i) {
            i += 1;
            continue;
        }
        let rest = &text[i..];
        let boundary = i == 0 || !(bytes[i - 1].is_ascii_alphanumeric() || bytes[i - 1] == b'_');
        let start = if !boundary {
            None
        } else if rest.starts_with("crate::") {
            Some((None, "crate::".len()))
        } else if rest.starts_with("super::") {
            Some((Some(0), 0))
        } else {
            None
        };
        let Some((kind, skip)) = start else {
            i += 1;
            continue;
        };
        let mut j = i + skip;
        let mut levels = 0;
        if kind.is_some() {
            while text[j..].starts_with("super::") {
                levels += 1;
                j += "super::".len();
            }
        }
        let kind = kind.map(|_| levels);
        let (prefix, end) = segments(text, j);
        if text[end..].starts_with("::{") || (prefix.is_empty() && text[end..].starts_with('{')) {
            let open = text[end..].find('{').expect("a brace") + end;
            let close = matching_brace(text, open);
            for item in split_top_level(&text[open + 1..close]) {
                let (more, _) = segments(item.trim(), 0);
                let mut path = prefix.clone();
                path.extend(more);
                out.push((kind, path));
            }
            i = close;
        } else {
            out.push((kind, prefix));
            i = end.max(i + 1);
        }
    }
    out
}

/// The `a::b::c` identifiers from byte `at` of `text`, and where they end.
fn segments(text: &str, at: usize) -> (Vec<String>, usize) {
    let mut out = Vec::new();
    let mut i = at;
    loop {
        let ident: String = text[i..]
            .chars()
            .take_while(|c| c.is_alphanumeric() || *c == '_')
            .collect();
        if ident.is_empty() {
            return (out, i);
        }
        i += ident.len();
        out.push(ident);
        if text[i..].starts_with("::") && !text[i + 2..].starts_with('{') {
            i += 2;
        } else {
            return (out, i);
        }
    }
}

fn matching_brace(text: &str, open: usize) -> usize {
    let mut depth = 0;
    for (k, c) in text[open..].char_indices() {
        match c {
            '{' => depth += 1,
            '}' => {
                depth -= 1;
                if depth == 0 {
                    return open + k;
                }
            }
            _ => {}
        }
    }
    text.len()
}

fn split_top_level(inner: &str) -> Vec<&str> {
    let (mut depth, mut from, mut out) = (0, 0, Vec::new());
    for (k, c) in inner.char_indices() {
        match c {
            '{' => depth += 1,
            '}' => depth -= 1,
            ',' if depth == 0 => {
                out.push(&inner[from..k]);
                from = k + 1;
            }
            _ => {}
        }
    }
    out.push(&inner[from..]);
    out
}

/// The modules each module of the crate at `src` names, but its ancestors and descendants.
fn module_graph(src: &Path) -> BTreeMap<Vec<String>, BTreeSet<Vec<String>>> {
    let files = rust_files(src);
    let modules: BTreeSet<Vec<String>> = files.iter().map(|f| module_of(src, f)).collect();
    let mut graph: BTreeMap<Vec<String>, BTreeSet<Vec<String>>> = BTreeMap::new();
    for file in &files {
        let me = module_of(src, file);
        let text = code(&std::fs::read_to_string(file).expect("readable"));
        for (kind, path) in paths(&text) {
            let mut full = match kind {
                None => Vec::new(),
                Some(levels) => me[..me.len().saturating_sub(levels)].to_vec(),
            };
            full.extend(path);
            // The module named: the longest prefix that is one.
            let Some(target) = (0..=full.len())
                .rev()
                .map(|k| full[..k].to_vec())
                .find(|p| modules.contains(p))
            else {
                continue;
            };
            let related = target.starts_with(&me) || me.starts_with(&target);
            if !related {
                graph.entry(me.clone()).or_default().insert(target);
            }
        }
    }
    graph
}

/// A cycle of `graph`, if it has one.
fn cycle(graph: &BTreeMap<Vec<String>, BTreeSet<Vec<String>>>) -> Option<Vec<Vec<String>>> {
    fn visit(
        node: &Vec<String>,
        graph: &BTreeMap<Vec<String>, BTreeSet<Vec<String>>>,
        stack: &mut Vec<Vec<String>>,
        done: &mut BTreeSet<Vec<String>>,
    ) -> Option<Vec<Vec<String>>> {
        if let Some(k) = stack.iter().position(|n| n == node) {
            let mut found = stack[k..].to_vec();
            found.push(node.clone());
            return Some(found);
        }
        if done.contains(node) {
            return None;
        }
        stack.push(node.clone());
        for next in graph.get(node).into_iter().flatten() {
            if let Some(c) = visit(next, graph, stack, done) {
                return Some(c);
            }
        }
        stack.pop();
        done.insert(node.clone());
        None
    }
    let mut done = BTreeSet::new();
    graph
        .keys()
        .find_map(|node| visit(node, graph, &mut Vec::new(), &mut done))
}

#[test]
fn no_module_imports_one_that_imports_it_back() {
    for (folder, name, _) in CRATES {
        let graph = module_graph(&root().join(folder).join("src"));
        if let Some(c) = cycle(&graph) {
            let names: Vec<String> = c
                .iter()
                .map(|m| format!("{name}::{}", m.join("::")))
                .collect();
            panic!("an import circle: {}", names.join(" → "));
        }
    }
}

#[test]
fn the_circle_finder_finds_circles() {
    // Two siblings naming each other, one through a use tree and one by a full path; the
    // parent naming both is the tree itself, not a circle.
    let dir = tempfile::tempdir().expect("a folder");
    let src = dir.path();
    std::fs::create_dir_all(src.join("a")).expect("a folder");
    std::fs::write(src.join("lib.rs"), "mod a;\nuse crate::a::b::X;\n").expect("written");
    std::fs::write(src.join("a/mod.rs"), "mod b;\nmod c;\npub use b::X;\n").expect("written");
    std::fs::write(src.join("a/b.rs"), "use super::{c::Y, Z};\npub struct X;\n").expect("written");
    std::fs::write(src.join("a/c.rs"), "pub struct Y(crate::a::b::X);\n").expect("written");
    let graph = module_graph(src);
    let found = cycle(&graph).expect("b and c name each other");
    assert!(
        found.contains(&vec!["a".to_owned(), "b".to_owned()]),
        "{found:?}"
    );
    std::fs::write(src.join("a/c.rs"), "pub struct Y;\n").expect("written");
    assert_eq!(cycle(&module_graph(src)), None);
}

#[test]
fn no_source_file_reaches_500_lines() {
    let mut long = Vec::new();
    for (folder, _, _) in CRATES {
        for sub in ["src", "benches", "examples"] {
            for file in rust_files(&root().join(folder).join(sub)) {
                let lines = std::fs::read_to_string(&file)
                    .expect("readable")
                    .lines()
                    .count();
                if lines >= 500 {
                    long.push(format!("{} ({lines})", file.display()));
                }
            }
        }
    }
    assert!(long.is_empty(), "split along their concepts: {long:?}");
}
