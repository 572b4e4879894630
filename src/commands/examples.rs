//! Every example command the README, the manual (`docs/*.md`) and `--help` show: each one
//! parses as the command line parses it, and every input it names (a scenario, a suite, a
//! policy) exists. `tests/examples.rs` runs the quick ones for real.

use std::path::{Path, PathBuf};

use clap::{CommandFactory, Parser};

use super::Cli;

/// Where an example was found, and its words after `ntnsim`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) struct Example {
    /// `README.md:31`, `docs/cluster.md:12` or `ntnsim help run`.
    pub(crate) origin: String,
    /// The arguments after `ntnsim`.
    pub(crate) args: Vec<String>,
}

/// The repository's root (the binary's manifest folder).
pub(crate) fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The pages whose commands are examples: the README and the manual's pages.
fn pages() -> Vec<PathBuf> {
    let mut pages = vec![root().join("README.md")];
    let mut docs: Vec<PathBuf> = std::fs::read_dir(root().join("docs"))
        .expect("docs/")
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|e| e == "md"))
        .collect();
    docs.sort();
    pages.extend(docs);
    pages
}

/// The words of a shell line that runs ntnsim, or `None`: `ntnsim …` or
/// `cargo run --release -- …`, without a trailing comment or `&`, `{a..b}` brace ranges
/// taken at their first value and `[optional]` groups with their contents.
fn words(line: &str) -> Option<Vec<String>> {
    let line = line.trim();
    let rest = line
        .strip_prefix("ntnsim ")
        .or_else(|| line.strip_prefix("cargo run --release -- "))?;
    let rest = match rest.find(" #") {
        Some(i) => &rest[..i],
        None => rest,
    };
    let rest = rest.trim().trim_end_matches('&').trim();
    let mut out = Vec::new();
    for word in rest.split_whitespace() {
        let word = word.trim_matches(|c| c == '[' || c == ']');
        if word.is_empty() {
            continue;
        }
        out.push(first_of_brace_range(unquoted(word)));
    }
    Some(out)
}

/// A word the shell unquotes: `'a={"b":1}'` → `a={"b":1}`.
fn unquoted(word: &str) -> &str {
    for q in ['\'', '"'] {
        if word.len() >= 2 && word.starts_with(q) && word.ends_with(q) {
            return &word[1..word.len() - 1];
        }
    }
    word
}

/// `shards/{0..7}` → `shards/0`.
fn first_of_brace_range(word: &str) -> String {
    match (word.find('{'), word.find("..}").or_else(|| word.find(".."))) {
        (Some(open), Some(_)) if word.contains('}') => {
            let close = word.find('}').unwrap_or(word.len());
            let first = word[open + 1..close].split("..").next().unwrap_or("");
            format!("{}{first}{}", &word[..open], &word[close + 1..])
        }
        _ => word.to_owned(),
    }
}

/// A word that is a placeholder rather than a value (`SCENARIO`, `DIR`, `i/n`, `N`).
fn is_placeholder(word: &str) -> bool {
    let letters: String = word.chars().filter(|c| c.is_alphabetic()).collect();
    (!letters.is_empty() && letters.chars().all(char::is_uppercase))
        || word.contains('…')
        || word.contains('|')
        || matches!(word, "i/n")
}

/// The examples of one Markdown page: every command of a `sh` block (a line, or lines joined
/// by a trailing `\\`), and every inline code span of a paragraph that is a whole command
/// (a subcommand and its arguments, no placeholders).
fn page_examples(page: &Path) -> Vec<Example> {
    let text = std::fs::read_to_string(page).expect("a readable page");
    let name = page
        .strip_prefix(root())
        .unwrap_or(page)
        .display()
        .to_string();
    let mut out = Vec::new();
    let mut push = |line: usize, args: Vec<String>, min_words: usize| {
        if args.len() >= min_words && !args.iter().any(|w| is_placeholder(w)) {
            let origin = format!("{name}:{line}");
            out.push(Example { origin, args });
        }
    };
    let mut fence: Option<bool> = None;
    let (mut pending, mut paragraph) = (String::new(), String::new());
    let mut start = 0;
    for (i, line) in text.lines().enumerate() {
        if line.trim_start().starts_with("```") {
            fence = match fence {
                None => Some(line.trim_start().starts_with("```sh")),
                Some(_) => None,
            };
            continue;
        }
        match fence {
            Some(true) => {
                if pending.is_empty() {
                    start = i + 1;
                }
                pending.push_str(line.trim_end().trim_end_matches('\\'));
                pending.push(' ');
                if !line.trim_end().ends_with('\\') {
                    if let Some(args) = words(&pending) {
                        push(start, args, 1);
                    }
                    pending.clear();
                }
            }
            Some(false) => {}
            None if line.trim().is_empty() => paragraph.clear(),
            None => {
                if paragraph.is_empty() {
                    start = i + 1;
                }
                paragraph.push_str(line);
                paragraph.push(' ');
                // A paragraph's spans are read once it ends (a span may cross a line).
                let ends = text.lines().nth(i + 1).is_none_or(|l| l.trim().is_empty());
                if ends {
                    for span in paragraph.split('`').skip(1).step_by(2) {
                        if let Some(args) = words(span) {
                            push(start, args, 2);
                        }
                    }
                }
            }
        }
    }
    out
}

/// The examples of every command's `--help`: its lines that start with `ntnsim `, without a
/// parenthesised remark after two spaces.
fn help_examples() -> Vec<Example> {
    let mut out = Vec::new();
    // At a terminal's usual width, so that an example too long for it shows as the line a
    // user reads: wrapped, and refused.
    let mut command = Cli::command().term_width(100);
    command.build();
    let mut visit = vec![(command, String::from("ntnsim"))];
    while let Some((mut cmd, path)) = visit.pop() {
        let help = cmd.render_long_help().to_string();
        let mut joined = String::new();
        for line in help.lines() {
            // A shell continuation (a trailing backslash) joins the next line.
            joined.push_str(line.trim().trim_end_matches('\\'));
            joined.push(' ');
            if line.trim_end().ends_with('\\') {
                continue;
            }
            let whole = std::mem::take(&mut joined);
            let line = whole.trim().trim_start_matches("Example:").trim();
            let line = line.split("   (").next().unwrap_or(line);
            if let Some(args) = words(line)
                && !args.iter().any(|w| is_placeholder(w))
            {
                out.push(Example {
                    origin: format!("{path} --help"),
                    args,
                });
            }
        }
        for sub in cmd.get_subcommands() {
            visit.push((sub.clone(), format!("{path} {}", sub.get_name())));
        }
    }
    out
}

/// Every example of the README, the manual and `--help`.
pub(crate) fn all() -> Vec<Example> {
    let mut out: Vec<Example> = pages().iter().flat_map(|p| page_examples(p)).collect();
    out.extend(help_examples());
    out
}

/// A policy folder an earlier example writes (under `results/` or `runs/`: a training's
/// `policy/`, `final/`, `best/`, a generalist's folder) stands for itself as a shipped one of
/// its kind does: `--policy`'s parser reads the folder, which a fresh clone does not have.
fn stand_in(word: &str) -> String {
    // A group of runs (`--group NAME=A,B,C`): each member stands in for itself.
    if let Some((name, members)) = word.split_once('=') {
        let members: Vec<String> = members.split(',').map(stand_in_one).collect();
        return format!("{name}={}", members.join(","));
    }
    stand_in_one(word)
}

/// [`stand_in`] of one policy word.
fn stand_in_one(word: &str) -> String {
    let produced = word.starts_with("results/") || word.starts_with("runs/");
    let learned = ["/policy", "/final", "/best", "generalist"]
        .iter()
        .any(|end| word.ends_with(end));
    match (produced, learned) {
        (true, true) if word.contains("generalist") => "policies/generalist".into(),
        (true, true) => "policies/paper-shared".into(),
        _ => word.to_owned(),
    }
}

/// The inputs an example names that must exist: its words under `scenarios/`, `suites/` or
/// `policies/`, but for what follows `--out` (an output).
pub(crate) fn inputs(args: &[String]) -> Vec<&str> {
    let mut out = Vec::new();
    for (i, word) in args.iter().enumerate() {
        let after_out = i > 0 && args[i - 1] == "--out";
        // A group's members (`NAME=A,B,C`) are inputs each.
        let parts: Vec<&str> = match word.split_once('=') {
            Some((_, members)) => members.split(',').collect(),
            None => vec![word.as_str()],
        };
        for part in parts {
            let input = ["scenarios/", "suites/", "policies/"]
                .iter()
                .any(|p| part.starts_with(p));
            if input && !after_out {
                out.push(part);
            }
        }
    }
    out
}

#[test]
fn every_example_parses_and_names_inputs_that_exist() {
    let examples = all();
    // The README's two commands and its tour, the manual's pages and every command's help.
    assert!(
        examples.len() > 60,
        "found only {} examples",
        examples.len()
    );
    let mut wrong = Vec::new();
    for e in &examples {
        let argv = std::iter::once("ntnsim".to_owned()).chain(e.args.iter().map(|w| stand_in(w)));
        if let Err(error) = Cli::try_parse_from(argv) {
            let first = error.to_string().lines().next().unwrap_or("").to_owned();
            wrong.push(format!("{}: `{}`: {first}", e.origin, e.args.join(" ")));
        }
        for input in inputs(&e.args) {
            if !root().join(input).exists() {
                wrong.push(format!("{}: `{}`: no {input}", e.origin, e.args.join(" ")));
            }
        }
    }
    assert!(wrong.is_empty(), "{}", wrong.join("\n"));
}

/// The commands quick enough to run for real in a test, whatever their flags.
const QUICK: [&str; 4] = ["check", "bound", "channel", "run"];

/// `e`'s words as it runs from `scratch`: inputs from the repository, every output (`--out`,
/// `--plot`, or a run's default folder) inside `scratch`.
fn in_scratch(e: &Example, scratch: &Path, k: usize) -> Vec<String> {
    let mut argv = vec!["ntnsim".to_owned()];
    let mut has_out = false;
    let mut after_output = false;
    for word in e.args.iter().map(|w| stand_in(w)) {
        let input = ["scenarios/", "suites/", "policies/"]
            .iter()
            .any(|p| word.starts_with(p));
        argv.push(if after_output {
            scratch
                .join(format!("{k}-{}", word.replace('/', "_")))
                .display()
                .to_string()
        } else if input {
            root().join(&word).display().to_string()
        } else {
            word.clone()
        });
        after_output = word == "--out" || word == "--plot";
        has_out |= word == "--out";
    }
    if e.args.first().is_some_and(|c| c == "run") && !has_out {
        argv.push("--out".into());
        argv.push(scratch.join(format!("{k}-run")).display().to_string());
    }
    argv
}

#[test]
fn the_quick_examples_run() {
    let scratch = tempfile::tempdir().expect("a scratch folder");
    let quick: Vec<Example> = all()
        .into_iter()
        .filter(|e| e.args.first().is_some_and(|c| QUICK.contains(&c.as_str())))
        .collect();
    assert!(quick.len() >= 15, "only {} quick examples", quick.len());
    let mut failed = Vec::new();
    for (k, e) in quick.iter().enumerate() {
        let argv = in_scratch(e, scratch.path(), k);
        let ran = Cli::try_parse_from(&argv)
            .map_err(|error| error.to_string())
            .and_then(|cli| cli.command.execute(true).map_err(|f| f.error.to_string()));
        if let Err(error) = ran {
            failed.push(format!("{}: `{}`: {error}", e.origin, e.args.join(" ")));
        }
    }
    assert!(failed.is_empty(), "{}", failed.join("\n"));
}

#[test]
fn the_example_finder_reads_shell_lines_as_a_user_types_them() {
    let w = |s: &str| words(s).map(|v| v.join(" "));
    assert_eq!(
        w("cargo run --release -- run scenarios/paper.ron --policy generalist   # the main job"),
        Some("run scenarios/paper.ron --policy generalist".into())
    );
    assert_eq!(
        w("ntnsim merge shards/{0..7} --out results/x"),
        Some("merge shards/0 --out results/x".into())
    );
    assert_eq!(
        w("ntnsim bench slots --users 40 [--dense] [--json]"),
        Some("bench slots --users 40 --dense --json".into())
    );
    assert_eq!(
        w("ntnsim train-generalist suites/regimes.ron --out r --workers x &"),
        Some("train-generalist suites/regimes.ron --out r --workers x".into())
    );
    assert_eq!(w("sbatch --array=0-7 scripts/slurm/sweep.sbatch"), None);
    assert!(is_placeholder("SCENARIO") && is_placeholder("i/n") && !is_placeholder("--out"));
    let args: Vec<String> = [
        "run",
        "scenarios/a.ron",
        "--policy",
        "policies/b",
        "--out",
        "policies/c",
    ]
    .map(String::from)
    .to_vec();
    assert_eq!(inputs(&args), ["scenarios/a.ron", "policies/b"]);
}

#[test]
fn every_command_shows_an_example_on_a_line_of_its_own() {
    let helps: Vec<String> = help_examples().into_iter().map(|e| e.origin).collect();
    let command = Cli::command();
    let mut missing = Vec::new();
    for sub in command.get_subcommands() {
        let leaves: Vec<String> = if sub.has_subcommands() {
            sub.get_subcommands()
                .map(|s| format!("ntnsim {} {} --help", sub.get_name(), s.get_name()))
                .collect()
        } else {
            vec![format!("ntnsim {} --help", sub.get_name())]
        };
        missing.extend(leaves.into_iter().filter(|l| !helps.contains(l)));
    }
    assert!(missing.is_empty(), "no example found in {missing:?}");
}
