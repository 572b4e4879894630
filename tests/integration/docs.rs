//! The manual holds together: every relative link of the README, the changelog and every
//! page under `docs/` names a file that exists, and the README fits a screen.

use std::path::{Path, PathBuf};

use crate::common::root;

/// Every Markdown file the links are checked in.
fn pages() -> Vec<PathBuf> {
    fn walk(dir: &Path, out: &mut Vec<PathBuf>) {
        let Ok(entries) = std::fs::read_dir(dir) else {
            return;
        };
        for entry in entries.flatten() {
            let path = entry.path();
            if path.is_dir() {
                walk(&path, out);
            } else if path.extension().is_some_and(|e| e == "md") {
                out.push(path);
            }
        }
    }
    let mut out = vec![root().join("README.md"), root().join("CHANGELOG.md")];
    walk(&root().join("docs"), &mut out);
    out.sort();
    out
}

/// The targets of a page's Markdown links `[text](target)`, but for web addresses and
/// in-page anchors, without their `#anchor`.
fn link_targets(text: &str) -> Vec<String> {
    let mut out = Vec::new();
    for (i, _) in text.match_indices("](") {
        let rest = &text[i + 2..];
        let Some(end) = rest.find(')') else { continue };
        let target = rest[..end].split('#').next().unwrap_or("").trim();
        let external = target.contains("://") || target.starts_with("mailto:");
        if !target.is_empty() && !external && !target.contains(' ') {
            out.push(target.to_owned());
        }
    }
    out
}

#[test]
fn every_link_of_the_manual_names_a_file_that_exists() {
    let mut broken = Vec::new();
    for page in pages() {
        let text = std::fs::read_to_string(&page).expect("a readable page");
        let folder = page.parent().expect("a page has a folder");
        for target in link_targets(&text) {
            if !folder.join(&target).exists() {
                let name = page
                    .strip_prefix(root())
                    .unwrap_or(&page)
                    .display()
                    .to_string();
                broken.push(format!("{name}: {target}"));
            }
        }
    }
    assert!(
        broken.is_empty(),
        "links to nothing:\n{}",
        broken.join("\n")
    );
}

#[test]
fn the_link_finder_finds_links_and_skips_addresses() {
    let text = "see [a](docs/a.md#part), [b](https://x.org/b), [c](#here) and [d](../d.png)";
    assert_eq!(link_targets(text), ["docs/a.md", "../d.png"]);
}

#[test]
fn the_readme_fits_a_screen() {
    let readme = std::fs::read_to_string(root().join("README.md")).expect("README.md");
    let lines = readme.lines().count();
    assert!(
        lines <= 200,
        "README.md has {lines} lines: move the rest into docs/"
    );
}
