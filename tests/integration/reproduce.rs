//! `ntnsim reproduce --quick`: the whole path (every figure's sweeps in every setup, the
//! paper's methods in the reproduction setup, the shipped trainings' evaluation, the report),
//! the calibration, the committed reports' provenance, its
//! independence of the thread count and of its spreading over machines (`--shard`, `--merge`),
//! its resumption (a second run runs nothing), and its refusal to replace a folder it did not write.

use std::path::Path;

use crate::common::{ntnsim_in, root, scratch, stderr};

fn reproduce(work: &Path, report: &Path, threads: &str) -> std::process::Output {
    let (work, report) = (work.display().to_string(), report.display().to_string());
    ntnsim_in(
        &[
            "reproduce",
            "--quick",
            "--quiet",
            "--out",
            &work,
            "--report",
            &report,
            "--threads",
            threads,
        ],
        &root(),
        None,
    )
}

/// The report without its provenance line (command, commit, wall time).
fn body(report: &Path) -> String {
    let text = std::fs::read_to_string(report.join("REPORT.md")).expect("REPORT.md");
    text.lines()
        .filter(|l| !l.starts_with("Made by `"))
        .collect::<Vec<_>>()
        .join("\n")
}

/// Shards `0/n … n−1/n` of the quick reproduction into `dir/s<i>`, merged into `dir/merged`
/// with the report at `report`.
fn reproduce_sharded(dir: &Path, n: usize, report: &Path) {
    let mut shards = Vec::new();
    for i in 0..n {
        let out = dir.join(format!("s{i}")).display().to_string();
        let shard = format!("{i}/{n}");
        let o = ntnsim_in(
            &[
                "reproduce",
                "--quick",
                "-q",
                "--shard",
                &shard,
                "--out",
                &out,
            ],
            &root(),
            Some("1"),
        );
        assert!(o.status.success(), "{}", stderr(&o));
        assert!(
            !Path::new(&out).join("report").exists(),
            "a shard writes no report"
        );
        shards.push(out);
    }
    let (out, report) = (
        dir.join("merged").display().to_string(),
        report.display().to_string(),
    );
    // #43 case 7: merged without the shards' --quick, the shards are refused before anything
    // is written (it wrote 28 sweep folders, then advised a --force that would start the full
    // study).
    let mut wrong = vec!["reproduce", "-q", "--out", &out, "--merge"];
    wrong.extend(shards.iter().map(String::as_str));
    let o = ntnsim_in(&wrong, &root(), None);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("the shards were made with --quick: merge with --quick too"),
        "{}",
        stderr(&o)
    );
    assert!(
        !Path::new(&out).exists(),
        "the refused merge wrote into --out"
    );
    let mut args = vec![
        "reproduce",
        "--quick",
        "-q",
        "--out",
        &out,
        "--report",
        &report,
    ];
    args.push("--merge");
    args.extend(shards.iter().map(String::as_str));
    let o = ntnsim_in(&args, &root(), None);
    assert!(o.status.success(), "{}", stderr(&o));
}

/// A second run in a finished work folder runs nothing and writes the same report.
fn assert_resumes_to_the_same_report(work: &Path, report: &Path) {
    let first = body(report);
    let again = ntnsim_in(
        &[
            "reproduce",
            "--quick",
            "--out",
            &work.display().to_string(),
            "--report",
            &report.display().to_string(),
        ],
        &root(),
        None,
    );
    assert!(again.status.success(), "{}", stderr(&again));
    let said = String::from_utf8_lossy(&again.stdout);
    assert!(said.starts_with("0 runs done now"), "{said}");
    assert_eq!(
        first,
        body(report),
        "the resumed run rewrote another report"
    );
}

/// The sections, links and rows every quick report carries.
fn assert_every_section(text: &str, report: &Path) {
    for section in [
        "## Claims",
        "## What limits the AoI in each setup",
        "Fig. fig:uav:",
        "Fig. fig:HAP:",
        "Fig. fig:userp:",
        "Fig. fig:uavp:",
        "Fig. tasksize:",
        "Fig. subchannelimpact:",
        "Fig. uncertaintyimpact:",
        "Fig. reward:",
        "| P2P-VFRL with 20 % CSI error against MADDPG with perfect CSI | table | −38 % |",
        "![convergence](figures/convergence.png)",
        "## Section V's sweeps by the paper's method",
    ] {
        assert!(text.contains(section), "no {section:?} in the report");
    }
    // Every chart the report links exists, as PNG and SVG.
    for link in text.split("](figures/").skip(1) {
        let png = link.split(')').next().expect("a link");
        assert!(report.join("figures").join(png).is_file(), "{png} missing");
        let svg = png.replace(".png", ".svg");
        assert!(report.join("figures").join(&svg).is_file(), "{svg} missing");
    }
    // The paper's methods and the ES policy ran at every user count of the reproduction
    // setup, and the shipped trainings were read.
    for line in [
        "| maddpg | Elastic |",
        "| p2p-vfrl | Elastic |",
        "| generalist | Elastic |",
    ] {
        assert!(text.contains(line), "no {line:?} in the report");
    }
    assert!(!text.contains("Missing trainings"), "{text}");
    // Every claim row has a measurement in the model setup or says why not.
    let claims = text.split("## Claims").nth(1).expect("claims");
    assert!(claims.contains("— **agrees**"));
    // Every paired change re-derives from the published runs, the headline's (MaxAge and the
    // methods, in every setup) and section V's sweeps by MADDPG; and the latter were MADDPG's.
    // The methods' rows are made by each of their three training runs: eight two-point rows
    // and the marginal band a setup, in three setups.
    let (headline, pooled) = crate::per_seed_files::assert_changes_rederive(report, "");
    let (by_maddpg, _) = crate::per_seed_files::assert_changes_rederive(report, "maddpg_");
    assert!(headline > 40 && by_maddpg > 12, "{headline} {by_maddpg}");
    assert_eq!(pooled, 27, "the rows made by every training run");
    let points = std::fs::read_to_string(report.join("maddpg_claim_points.csv")).expect("points");
    assert!(
        points
            .lines()
            .skip(1)
            .all(|l| l.contains(",calibrated,") && l.contains(",maddpg,")),
        "{points}"
    );
}

#[test]
fn quick_reproduction_writes_every_section_the_same_at_any_thread_count_and_across_shards() {
    // One study at 2 threads, resumed once; then three machines' shards at 1 thread each (the
    // study's runs numbered across its sweeps), merged: the same report, cells and charts,
    // byte for byte, but the provenance line — so neither the thread count nor the split
    // reaches a result.
    let dir = scratch();
    let (w2, r2) = (dir.path().join("w2"), dir.path().join("r2"));
    let two = reproduce(&w2, &r2, "2");
    assert!(two.status.success(), "{}", stderr(&two));
    let text = body(&r2);
    assert_every_section(&text, &r2);
    assert_resumes_to_the_same_report(&w2, &r2);
    let r3 = dir.path().join("r3");
    reproduce_sharded(dir.path(), 3, &r3);
    assert_eq!(
        text,
        body(&r3),
        "the report depends on the thread count or the shards"
    );
    let cells = |r: &Path| std::fs::read(r.join("cells.csv")).expect("cells.csv");
    assert_eq!(cells(&r2), cells(&r3));
    for chart in std::fs::read_dir(r2.join("figures")).expect("figures") {
        let name = chart.expect("an entry").file_name();
        let read = |r: &Path| std::fs::read(r.join("figures").join(&name)).expect("a chart");
        assert!(read(&r2) == read(&r3), "{name:?} differs");
    }
}

#[test]
fn a_report_folder_ntnsim_did_not_write_is_refused() {
    let dir = scratch();
    let (work, report) = (dir.path().join("w"), dir.path().join("mine"));
    std::fs::create_dir_all(&report).expect("a folder");
    std::fs::write(report.join("notes.txt"), "mine").expect("a file");
    let out = reproduce(&work, &report, "2");
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    assert!(
        stderr(&out).contains("was not written by ntnsim"),
        "{}",
        stderr(&out)
    );
    assert_eq!(
        std::fs::read_to_string(report.join("notes.txt")).expect("kept"),
        "mine"
    );
}

/// The commit a committed report names (`at commit `X``), if it names one.
fn named_commit(text: &str) -> Option<String> {
    let after = text.split("at commit `").nth(1)?;
    Some(after.split('`').next()?.to_owned())
}

#[test]
fn the_committed_report_and_calibration_name_commits_that_exist() {
    let git = |args: &[&str]| {
        std::process::Command::new("git")
            .args(args)
            .current_dir(root())
            .output()
            .ok()
    };
    // Outside a git checkout (a source tarball) there is no history to check against.
    if !git(&["rev-parse", "--git-dir"]).is_some_and(|o| o.status.success()) {
        return;
    }
    for file in [
        "docs/reproduction/REPORT.md",
        "docs/calibration/CALIBRATION.md",
    ] {
        let text = std::fs::read_to_string(root().join(file)).expect("a committed report");
        let commit = named_commit(&text).unwrap_or_else(|| panic!("{file} names no commit"));
        assert!(
            !commit.contains("uncommitted") && !commit.contains("unknown"),
            "{file} was made from a tree with changes: {commit}"
        );
        let spec = format!("{commit}^{{commit}}");
        let found = git(&["cat-file", "-e", &spec]).is_some_and(|o| o.status.success());
        assert!(
            found,
            "{file} names commit {commit}, which this repository does not have"
        );
    }
}

#[test]
fn a_quick_calibration_is_the_same_at_any_thread_count() {
    let dir = scratch();
    let calibrate = |name: &str, threads: &str| {
        let out = dir.path().join(name);
        let o = ntnsim_in(
            &[
                "reproduce",
                "--calibrate",
                "--quick",
                "-q",
                "--out",
                &out.display().to_string(),
                "--threads",
                threads,
            ],
            &root(),
            None,
        );
        assert!(o.status.success(), "{}", stderr(&o));
        out.join("calibration")
    };
    let (a, b) = (calibrate("one", "1"), calibrate("two", "2"));
    for file in ["scores.csv", "setup.ron"] {
        let read = |d: &Path| std::fs::read(d.join(file)).expect("a calibration file");
        assert!(read(&a) == read(&b), "{file} depends on the thread count");
    }
    let page = |d: &Path| {
        let text = std::fs::read_to_string(d.join("CALIBRATION.md")).expect("CALIBRATION.md");
        text.lines()
            .filter(|l| !l.starts_with("Made at commit"))
            .collect::<Vec<_>>()
            .join("\n")
    };
    let text = page(&a);
    assert_eq!(text, page(&b));
    for section in [
        "**The reproduction setup:",
        "## The score surface",
        "## Sensitivity",
    ] {
        assert!(text.contains(section), "no {section:?} in CALIBRATION.md");
    }
    let setup = std::fs::read_to_string(a.join("setup.ron")).expect("setup.ron");
    ntnsim_experiment::scenario::Scenario::parse(&setup, "setup.ron").expect("a scenario file");
}

#[test]
fn the_readme_says_what_the_committed_report_says_in_one_sentence() {
    let report =
        std::fs::read_to_string(root().join("docs/reproduction/REPORT.md")).expect("REPORT.md");
    let sentence = report
        .lines()
        .find_map(|l| l.strip_prefix("**In one sentence:** "))
        .expect("the report's one sentence");
    let sentence = sentence.trim_end_matches('.');
    let readme = std::fs::read_to_string(root().join("README.md")).expect("README.md");
    let first_screen: String = readme.lines().take(30).collect::<Vec<_>>().join(" ");
    assert!(
        first_screen.contains(sentence),
        "README's first screen does not say the report's sentence: {sentence}"
    );
}
