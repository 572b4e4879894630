//! `REPORT.md`: the claims table, what limits the AoI in each setup (the measured reasons for
//! every disagreement), each figure with its chart per setup, the convergence figure and the
//! table `tab:performancereward`. Every number comes from the runs; only the header's
//! provenance line (command, commit, wall time) differs from one run to the next.

use std::fmt::Write as _;
use std::path::PathBuf;

use ntnsim_experiment::output::{OutputError, StagedFolder};
use ntnsim_experiment::stats::{mean_se, paired_difference};

use super::claims::{CLAIMS_POLICY, ClaimRow, Verdict, claims};
use super::convergence::Convergence;
use super::figures::{Figure, LEARNED_USERS, Setup, USER_COUNTS};
use super::results::{Cell, Results, change_percent, completed_percent, fmt_x, mean_interval, pm};
use super::{Options, ReproduceError, charts, convergence, explain};

/// Everything the report is made of.
pub struct Page<'a> {
    /// The options it ran with.
    pub opts: &'a Options,
    /// The figures.
    pub figures: &'a [Figure],
    /// Every run.
    pub results: &'a Results,
    /// The trainings.
    pub convergence: &'a Convergence,
    /// Wall-clock seconds (the header only).
    pub wall_s: f64,
    /// Runs done by this invocation, and found done (the header only).
    pub runs: (usize, usize),
}

/// Writes `REPORT.md`, `cells.csv` and `figures/` into `dir`.
pub fn write(page: &Page<'_>, folder: &mut StagedFolder) -> Result<(), ReproduceError> {
    let mut md = String::new();
    header(page, &mut md);
    let rows = claims(page.results);
    claims_section(&rows, page.convergence, &mut md);
    limits_section(page.results, &rows, &mut md);
    explain::section(page.results, page.convergence, &mut md);
    for figure in page.figures {
        figure_section(page, figure, folder, &mut md)?;
    }
    convergence_section(page.convergence, folder, &mut md)?;
    folder.write("REPORT.md", md.as_bytes())?;
    folder.write("cells.csv", cells_csv(page).as_bytes())?;
    Ok(())
}

/// The stem of `figures/NAME` in `folder`, its PNG and SVG listed in the manifest.
fn figure_stem(folder: &mut StagedFolder, name: &str) -> Result<PathBuf, OutputError> {
    folder.file(&format!("figures/{name}.svg"))?;
    let png = folder.file(&format!("figures/{name}.png"))?;
    Ok(png.with_file_name(name))
}

fn header(page: &Page<'_>, md: &mut String) {
    let o = page.opts;
    let p = &o.provenance;
    let reps = if o.quick { 2 } else { o.replications };
    let _ = write!(
        md,
        "# The paper's section V, reproduced by ntnsim\n\n\
         Made by `{}` at commit `{}` in {:.0} s wall-clock ({} runs run, {} found done), its \
         runs in the sweep folders under `{}` (this line alone differs from one run to the \
         next).\n\n\
         Every point is {reps} paired seeds (`seeds: PerReplication`: replication `r` of every \
         point of a figure runs on seed `derive_seed(1, r)`, so two points' difference is \
         paired); ± is one standard error of a paired difference, bars are 95 % intervals. \
         {} runs in all; each sweep folder is one `ntnsim sweep` can resume or `ntnsim merge` \
         join, and every cell is in `cells.csv`.\n\n",
        p.command,
        p.commit,
        page.wall_s,
        page.runs.0,
        page.runs.1,
        o.out.display(),
        page.results.runs(),
    );
    let _ = write!(
        md,
        "## Setups and policies\n\n\
         | setup | what it is |\n|---|---|\n\
         | **literal** | the paper's setup text as written: a 200 km × 200 km area, the HAP above its centre, Table `tabpar`'s values |\n\
         | **model** | MODEL.md's paper scenario (`scenarios/paper.ron`): the same, in a 2 km × 2 km area (MODEL.md: at 200 km a user 50 km from a UAV gets about 28 kbit/s, so a 10 Mbit task never finishes) |\n\
         | **ours** | ntnsim's regime for a figure (`scenarios/fig_*.ron`), where the figure's resource is the bottleneck; extra rows, not the paper's parameters |\n\n\
         Policies: **{CLAIMS_POLICY}** (Max-Age-First, the best classical scheduler of \
         `ntnsim compare`; the claims are measured with it, at every user count), **greedy** \
         (MODEL.md's age-aware heuristic), **maddpg** (the shipped `{}`: MADDPG's actors, MLPs \
         over the paper's flat observation layout (128/64 units), trained from greedy's \
         demonstrations to reorder its CPU queues (README, \"Learned agents\"), sized for \
         {LEARNED_USERS} users, 2 UAVs and 8 subchannels, so it runs only there; \
         a shared network that runs at any size is issue #14's), **full_power+…** \
         (Baseline 1: the policy with every power at its maximum), and **Fixed** \
         (Baseline 2, `world.mode: Fixed`).\n\n",
        o.learned.display()
    );
    if !o.learned.join("checkpoint.json").is_file() {
        let _ = write!(
            md,
            "**No learned policy at `{}`**: the maddpg rows and lines are missing.\n\n",
            o.learned.display()
        );
    }
}

fn cell_text(m: &Option<super::claims::Measured>) -> String {
    match m {
        Some(m) => format!("{} — **{}**", m.text, m.verdict.word()),
        None => "not run".to_owned(),
    }
}

/// Which setups reproduce which claims: the claims grouped by the setups where they agree.
fn reproduced_by(rows: &[ClaimRow], md: &mut String) {
    let mut groups: Vec<(String, Vec<&str>)> = Vec::new();
    for r in rows.iter().filter(|r| !r.paper.starts_with('(')) {
        let agreeing: Vec<&str> = r
            .measured
            .iter()
            .filter(|(_, m)| m.as_ref().is_some_and(|m| m.verdict == Verdict::Agrees))
            .map(|(s, _)| s.name())
            .collect();
        let key = if r.measured.iter().all(|(_, m)| m.is_none()) {
            "not measured".to_owned()
        } else if agreeing.is_empty() {
            "no setup".to_owned()
        } else {
            agreeing.join(" and ")
        };
        match groups.iter_mut().find(|g| g.0 == key) {
            Some(g) => g.1.push(&r.claim),
            None => groups.push((key, vec![&r.claim])),
        }
    }
    md.push_str("Which setup reproduces which trend (the claims whose trend agrees there):\n\n");
    for (setups, claims) in groups {
        let _ = writeln!(
            md,
            "- **{setups}** ({}): {}.",
            claims.len(),
            claims.join("; ")
        );
    }
    md.push('\n');
}

fn claims_section(rows: &[ClaimRow], c: &Convergence, md: &mut String) {
    md.push_str(
        "## Claims\n\nEvery quantitative statement of section V and the conclusion. A trend \
         **agrees** when the paired change has the paper's sign beyond two standard errors, is \
         **flat** within two, **opposite** beyond two the other way. Changes are of the mean \
         slot AoI (negative: it fell).\n\n\
         | claim | paper | literal | model | ours |\n|---|---|---|---|---|\n",
    );
    for r in rows {
        let cols: Vec<String> = r.measured.iter().map(|(_, m)| cell_text(m)).collect();
        let _ = writeln!(md, "| {} | {} | {} |", r.claim, r.paper, cols.join(" | "));
    }
    if let Some((d, se)) = gap(c, "vfrl-csi0") {
        let v = Verdict::of(-d, se, false);
        let _ = writeln!(
            md,
            "| MADDPG beats P2P-VFRL (perfect CSI; `train_small.ron` trainings, {} evaluation seeds) | −16 % gap | | {} gap — **{}** | |",
            c.seeds,
            pm(d, se, 2),
            v.word()
        );
    }
    md.push('\n');
    reproduced_by(rows, md);
}

/// A sensitivity of the limits table: (label, figure, from, to).
const LEVERS: [(&str, &str, f64, f64); 6] = [
    ("UAV CPU ×2", "uav_cpu", 1e9, 2e9),
    ("HAP CPU ×2", "hap_cpu", 5e9, 10e9),
    ("users' power ×2", "user_power", 0.1, 0.2),
    ("UAVs' power ×5", "uav_power", 0.1, 0.5),
    ("subchannels ×2", "subchannels", 8.0, 16.0),
    ("CSI error 0 → 20 %", "csi", 0.0, 0.2),
];

fn lever(
    r: &Results,
    setup: Setup,
    (_, figure, from, to): (&str, &'static str, f64, f64),
) -> Option<(f64, f64)> {
    r.change_along(
        &Cell::new(figure, setup, LEARNED_USERS, CLAIMS_POLICY),
        from,
        to,
    )
}

fn verdict_counts(rows: &[ClaimRow], setup: Setup) -> String {
    let count = |v: Verdict| {
        rows.iter()
            .filter(|r| {
                r.measured
                    .iter()
                    .any(|(s, m)| *s == setup && m.as_ref().is_some_and(|m| m.verdict == v))
            })
            .count()
    };
    format!(
        "{} claims agree, {} are flat, {} opposite",
        count(Verdict::Agrees),
        count(Verdict::Flat),
        count(Verdict::Opposite)
    )
}

fn limits_section(r: &Results, rows: &[ClaimRow], md: &mut String) {
    md.push_str(
        "## What limits the AoI in each setup\n\nThe measured reason behind each disagreement: \
         the AoI change when one resource grows from the table's value, everything else at \
         Table `tabpar`'s ({CLAIMS}, 40 users), and the share of generated tasks that \
         complete within the horizon. A resource that does not bound the AoI cannot show the \
         paper's trend, whatever the physics of its formula.\n\n"
            .replace("{CLAIMS}", CLAIMS_POLICY)
            .as_str(),
    );
    md.push_str("| setup | tasks completed |");
    for l in LEVERS {
        let _ = write!(md, " {} |", l.0);
    }
    md.push_str(" verdicts |\n|---|---|");
    md.push_str(&"---|".repeat(LEVERS.len() + 1));
    md.push('\n');
    for setup in [Setup::Literal, Setup::Model] {
        let base = Cell::new("uav_cpu", setup, LEARNED_USERS, CLAIMS_POLICY);
        let done = r.cell(&base, 1e9).map_or("—".to_owned(), |c| {
            format!("{:.1} %", completed_percent(c))
        });
        let _ = write!(md, "| {} | {done} |", setup.name());
        for l in LEVERS {
            let text = lever(r, setup, l).map_or("—".to_owned(), |(d, se)| pm(d, se, 2));
            let _ = write!(md, " {text} |");
        }
        let _ = writeln!(md, " {} |", verdict_counts(rows, setup));
    }
    let _ = writeln!(
        md,
        "\nIn the **ours** column each radio figure runs in its own regime (its section says \
         which): {}.\n",
        verdict_counts(rows, Setup::Ours)
    );
}

fn line_summary(r: &Results, at: &Cell<'_>) -> Option<String> {
    let xs = r.xs(at);
    let (first, last) = (*xs.first()?, *xs.last()?);
    let (a, b) = (r.cell(at, first)?, r.cell(at, last)?);
    let (ma, _) = mean_interval(a);
    let (mb, _) = mean_interval(b);
    let (d, se) = change_percent(a, b);
    Some(format!(
        "{ma:.2} → {mb:.2} ({}; {:.0} % done)",
        pm(d, se, 1),
        completed_percent(b)
    ))
}

fn figure_section(
    page: &Page<'_>,
    figure: &Figure,
    folder: &mut StagedFolder,
    md: &mut String,
) -> Result<(), OutputError> {
    let _ = write!(md, "## {}\n\nx: `{}`.\n\n", figure.paper, figure.axis);
    for setup in figure.setups() {
        let policies = page.results.policies(figure.id, setup);
        if policies.is_empty() {
            continue;
        }
        let stem = figure_stem(folder, &format!("{}-{}", figure.id, setup.name()))?;
        charts::draw_figure(page.results, figure, setup, &stem)?;
        let regime = match (setup, &figure.ours) {
            (Setup::Ours, Some(r)) => format!(" ({})", r.label),
            _ => String::new(),
        };
        let xs = figure.values_in(setup);
        let _ = write!(
            md,
            "### {} setup{regime}\n\n![{} {}](figures/{}-{}.png)\n\n\
             Mean slot AoI at x = {} → x = {}, the change, and the share of tasks done at the \
             last x:\n\n| policy | mode |",
            setup.name(),
            figure.id,
            setup.name(),
            figure.id,
            setup.name(),
            fmt_x(xs[0]),
            fmt_x(xs[xs.len() - 1]),
        );
        for u in USER_COUNTS {
            let _ = write!(md, " {u} users |");
        }
        md.push_str("\n|---|---|---|---|---|---|\n");
        for policy in &policies {
            for mode in if figure.modes {
                &["Elastic", "Fixed"][..]
            } else {
                &["Elastic"][..]
            } {
                let _ = write!(md, "| {policy} | {mode} |");
                for u in USER_COUNTS {
                    let at = Cell::new(figure.id, setup, u, policy).in_mode(mode);
                    let text = line_summary(page.results, &at).unwrap_or_default();
                    let _ = write!(md, " {text} |");
                }
                md.push('\n');
            }
        }
        md.push('\n');
    }
    Ok(())
}

/// The AoI gap of training `name` against MADDPG with perfect CSI, the paper's way:
/// `(A_ref − A)/A_ref`, percent (negative: worse), and its paired standard error.
fn gap(c: &Convergence, name: &str) -> Option<(f64, f64)> {
    gap_between(c, "maddpg-csi0", name)
}

/// The AoI gap of training `name` against training `reference`, as [`gap`].
fn gap_between(c: &Convergence, reference: &str, name: &str) -> Option<(f64, f64)> {
    let reference = c.trainings.iter().find(|t| t.name == reference)?;
    let t = c.trainings.iter().find(|t| t.name == name)?;
    let (base, _) = mean_se(&reference.per_seed);
    let (d, se) = paired_difference(&reference.per_seed, &t.per_seed);
    Some((100.0 * d / base, 100.0 * se / base))
}

fn convergence_section(
    c: &Convergence,
    folder: &mut StagedFolder,
    md: &mut String,
) -> Result<(), OutputError> {
    let _ = write!(
        md,
        "## Fig. reward: convergence of MADDPG and P2P-VFRL, and Table tab:performancereward\n\n\
         From the trainings in `{}` (read, never trained here; how they were made: \
         `policies/convergence/README.md`). Each policy is evaluated on the same {} held-out \
         seeds (`ntnsim train`'s evaluation seeds, from index 2^40).\n\n",
        c.folder.display(),
        c.seeds,
    );
    if !c.missing.is_empty() {
        let _ = write!(
            md,
            "Missing trainings (not in the figure or the table): {}.\n\n",
            c.missing.join(", ")
        );
    }
    if c.trainings.is_empty() {
        return Ok(());
    }
    convergence::draw(c, &figure_stem(folder, "convergence")?)?;
    md.push_str(
        "![convergence](figures/convergence.png)\n\n\
         The AoI of each training's last actors, and, for context, of the actors its \
         validation selected (`evaluation.json`; from scratch these are early ones: the \
         episode is given):\n\n\
         | training | episodes | last 10 episodes' reward | last actors' AoI | greedy's AoI (same seeds) | selected actors' AoI (episode) |\n|---|---|---|---|---|---|\n",
    );
    for t in &c.trainings {
        let last: Vec<f64> = t.rows.iter().rev().take(10).map(|r| r.reward).collect();
        let (reward, _) = mean_se(&last);
        let (aoi, se) = mean_se(&t.per_seed);
        let (greedy, gse) = mean_se(&t.greedy_per_seed);
        let _ = writeln!(
            md,
            "| {} ({}, σ_e = {}) | {} | {reward:.1} | {aoi:.3} ± {se:.3} | {greedy:.3} ± {gse:.3} | {:.3} ({}) |",
            t.algorithm,
            t.name,
            t.sigma_e,
            t.rows.len(),
            t.selected.learned_mean_slot_aoi,
            t.selected.policy_episode,
        );
    }
    md.push_str("\n| against MADDPG, perfect CSI | paper's gap | ours |\n|---|---|---|\n");
    for (name, label, paper) in [
        ("vfrl-csi0", "P2P-VFRL", "−16 %"),
        ("maddpg-csi10", "MADDPG, 10 % uncertainty", "−5 %"),
        ("maddpg-csi20", "MADDPG, 20 % uncertainty", "−25 %"),
        ("vfrl-csi10", "P2P-VFRL, 10 % uncertainty", "−35 %"),
        ("vfrl-csi20", "P2P-VFRL, 20 % uncertainty", "−38 %"),
    ] {
        let ours = gap(c, name).map_or("missing".to_owned(), |(d, se)| pm(d, se, 2));
        let _ = writeln!(md, "| {label} | {paper} | {ours} |");
    }
    md.push_str("\n| P2P-VFRL against MADDPG at the same CSI | paper | ours |\n|---|---|---|\n");
    for (vfrl, maddpg, sigma) in [
        ("vfrl-csi0", "maddpg-csi0", "0"),
        ("vfrl-csi10", "maddpg-csi10", "10 %"),
        ("vfrl-csi20", "maddpg-csi20", "20 %"),
    ] {
        let ours =
            gap_between(c, maddpg, vfrl).map_or("missing".to_owned(), |(d, se)| pm(d, se, 2));
        let _ = writeln!(md, "| σ_e = {sigma} | MADDPG better | {ours} |");
    }
    md.push('\n');
    Ok(())
}

fn cells_csv(page: &Page<'_>) -> String {
    let mut out = String::from(
        "figure,setup,x,users,policy,mode,runs,mean_slot_aoi,ci95,completed_percent\n",
    );
    for figure in page.figures {
        for setup in figure.setups() {
            for policy in page.results.policies(figure.id, setup) {
                for mode in ["Elastic", "Fixed"] {
                    for u in USER_COUNTS {
                        let at = Cell::new(figure.id, setup, u, &policy).in_mode(mode);
                        for x in page.results.xs(&at) {
                            if let Some(c) = page.results.cell(&at, x) {
                                let (m, h) = mean_interval(c);
                                let _ = writeln!(
                                    out,
                                    "{},{},{x},{u},{policy},{mode},{},{m},{h},{}",
                                    figure.id,
                                    setup.name(),
                                    c.len(),
                                    completed_percent(c)
                                );
                            }
                        }
                    }
                }
            }
        }
    }
    out
}
