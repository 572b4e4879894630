//! `REPORT.md`: the one-sentence verdict, the setups and policies, the claims table (every
//! claim in every setup, by the rules of [`crate::claims`]), what limits the AoI and why the
//! numbers differ ([`crate::why`]), each figure with its charts, the convergence figure and
//! the table `tab:performancereward`. Every number comes from the runs; only the header's
//! provenance line (command, commit, wall time) differs from one run to the next.

use std::fmt::Write as _;
use std::path::PathBuf;

use ntnsim_experiment::output::{OutputError, StagedFolder};

use super::by_method::{self, ByMethod};
use super::claims::check::Outcome;
use super::claims::findings::{self, FindingVerdict};
use super::claims::play::Played;
use super::claims::{Claim, Verdict};
use super::convergence::Convergence;
use super::figures::{Figure, REPORT_MASTER, SETUPS, Setup, USER_COUNTS};
use super::results::{Cell, Results, change_percent, completed_percent, fmt_x, mean_interval, pm};
use super::why::Checked;
use super::{Options, ReproduceError, charts, convergence, horizon, per_seed, trajectory, why};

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
    /// The claims (those with a paper's number or word) and the levers (without).
    pub claims: &'a [Claim],
    /// `outcomes[setup][claim]`, setups in [`SETUPS`] order.
    pub outcomes: &'a [Vec<Outcome>],
    /// The claims' runs (`claims.csv`, `claim_points.csv`, `claim_runs.csv`).
    pub played: &'a Played,
    /// Section V's sweeps by the paper's method, where it was given.
    pub by_method: Option<&'a ByMethod>,
    /// The claims re-played until every task is processed, and their runs (setups in
    /// [`crate::horizon::UNTIL_DONE_SETUPS`] order).
    pub until_done: &'a horizon::UntilDone,
    /// Wall-clock seconds (the header only).
    pub wall_s: f64,
    /// Runs done by this invocation, and found done (the header only).
    pub runs: (usize, usize),
}

/// Writes `REPORT.md`, `cells.csv` and `figures/` into `dir`.
pub fn write(page: &Page<'_>, folder: &mut StagedFolder) -> Result<(), ReproduceError> {
    let mut md = String::new();
    let checked = Checked {
        claims: page.claims,
        outcomes: page.outcomes,
    };
    header(page, &checked, &mut md);
    findings_section(&checked, &mut md);
    claims_section(&checked, &mut md);
    if let Some(by) = page.by_method {
        by_method::section(by, (page.claims, &page.outcomes[0]), &mut md);
    }
    horizon::section(&rows(page), &mut md);
    why::section(&checked, page.results, &mut md);
    for figure in page.figures {
        figure_section(page, figure, folder, &mut md)?;
    }
    trajectory_section(page, folder, &mut md)?;
    convergence::section(page.convergence, folder, &mut md)?;
    folder.write("REPORT.md", md.as_bytes())?;
    folder.write("cells.csv", cells_csv(page).as_bytes())?;
    per_seed::write("", page.claims, page.played, folder)?;
    if let Some(by) = page.by_method {
        per_seed::write(by_method::FILE_PREFIX, &by.claims, &by.played, folder)?;
    }
    folder.write("until_done.csv", horizon::csv(&rows(page)).as_bytes())?;
    Ok(())
}

/// What the horizon's table reads of the page.
fn rows<'a>(page: &Page<'a>) -> horizon::Rows<'a> {
    horizon::Rows {
        claims: page.claims,
        outcomes: page.outcomes,
        until_done: page.until_done,
    }
}

/// The stem of `figures/NAME` in `folder`, its PNG and SVG listed in the manifest.
pub(crate) fn figure_stem(folder: &mut StagedFolder, name: &str) -> Result<PathBuf, OutputError> {
    folder.file(&format!("figures/{name}.svg"))?;
    let png = folder.file(&format!("figures/{name}.png"))?;
    Ok(png.with_file_name(name))
}

/// The claims of the table (the levers have no paper's word).
fn table_claims<'a>(c: &'a Checked<'_>) -> impl Iterator<Item = (usize, &'a Claim)> {
    c.claims
        .iter()
        .enumerate()
        .filter(|(_, k)| !k.paper.is_empty())
}

/// One sentence: what reproduces in a setup and what does not, counted in findings (each
/// one thing the paper says, its rows together: [`crate::claims::findings`]).
pub fn verdict_sentence(c: &Checked<'_>, setup: Setup) -> String {
    let s = SETUPS.iter().position(|&x| x == setup).unwrap_or(0);
    let tallies = findings::tally(c.claims, &c.outcomes[s]);
    let of = |v: FindingVerdict| -> Vec<String> {
        tallies
            .iter()
            .filter(|t| t.verdict == v)
            .map(|t| format!("`{}`", t.finding.id))
            .collect()
    };
    let (mut numbers, mut stated) = (0, 0);
    for (k, _) in table_claims(c) {
        if let Some(m) = c.outcomes[s][k].magnitude {
            stated += 1;
            numbers += usize::from(m);
        }
    }
    let named = |v: FindingVerdict| {
        let ids = of(v);
        match ids.len() {
            0 => format!("0 {}", v.word()),
            n => format!("{n} {} ({})", v.word(), ids.join(", ")),
        }
    };
    format!(
        "in the {} setup, of the paper's {} findings {} agree, {}, {}, {} and {}; {numbers} of the {stated} \
         numbers it states lie inside our 95 % interval",
        setup.name(),
        tallies.len(),
        of(FindingVerdict::Agrees).len(),
        named(FindingVerdict::Mixed),
        named(FindingVerdict::Flat),
        named(FindingVerdict::Opposite),
        named(FindingVerdict::Untestable),
    )
}

/// The findings table: each finding's verdict in every setup, with its rows' counts and its
/// flat rows named.
fn findings_section(c: &Checked<'_>, md: &mut String) {
    md.push_str(
        "## Findings\n\nThe claims below, grouped: one finding is one thing the paper says, tested by rows that are \
         not independent (one sweep at four user counts, their mean, their trend), so the headline counts findings, not \
         rows. A finding **agrees** when every testable row agrees, is **flat** or **opposite** when every one is, \
         **mixed** otherwise (`reproduce/src/claims/findings.rs`). Flat rows are named.\n\n\
         | finding | what the paper finds | calibrated | model | literal |\n|---|---|---|---|---|\n",
    );
    let per_setup: Vec<Vec<findings::Tally>> = c
        .outcomes
        .iter()
        .map(|o| findings::tally(c.claims, o))
        .collect();
    for (i, f) in findings::FINDINGS.iter().enumerate() {
        let cells: Vec<String> = per_setup
            .iter()
            .map(|t| {
                let t = &t[i];
                let flat = if t.flat_rows.is_empty() || t.verdict == FindingVerdict::Flat {
                    String::new()
                } else {
                    let ids: Vec<String> = t.flat_rows.iter().map(|r| format!("`{r}`")).collect();
                    format!("; flat: {}", ids.join(", "))
                };
                format!("**{}** ({}{flat})", t.verdict.word(), t.rows_text())
            })
            .collect();
        let _ = writeln!(md, "| `{}` | {} | {} |", f.id, f.text, cells.join(" | "));
    }
    md.push('\n');
}

fn header(page: &Page<'_>, c: &Checked<'_>, md: &mut String) {
    let o = page.opts;
    let p = &o.provenance;
    let reps = if o.quick { 2 } else { o.replications };
    let _ = write!(
        md,
        "# The paper's section V, reproduced by ntnsim\n\n\
         **In one sentence:** {}.\n\n{}\
         Made by `{}` at commit `{}` (ntnsim {}) in {:.0} s wall-clock ({} runs run, {} found done), its runs in the \
         sweep folders under `{}` (this line alone differs from one run to the next).\n\n\
         Every point is {reps} paired seeds (replication `r` of every point runs on seed `derive_seed({REPORT_MASTER}, r)`, \
         apart from the calibration's and the trainings' seeds); ± is one standard error of a paired difference. \
         {} runs in the figures; every cell is in `cells.csv`.\n\n",
        verdict_sentence(c, Setup::Calibrated),
        page.by_method.map_or(String::new(), |by| format!(
            "**Section V's sweeps by the paper's method:** {} (its section, below).\n\n",
            by_method::sentence(by)
        )),
        p.command,
        p.commit,
        env!("CARGO_PKG_VERSION"),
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
         | **calibrated** | **the reproduction setup**: the reading of what the paper leaves open that reproduces the most of section V, chosen by `ntnsim reproduce --calibrate` over the area's side, whether a UAV computes its buffer and B_n = B/N or fixed ([`docs/calibration/CALIBRATION.md`](../calibration/CALIBRATION.md): the score surface and the sensitivity rows); `scenarios/paper_calibrated.ron` |\n\
         | **model** | MODEL.md's paper scenario (`scenarios/paper.ron`): a 2 km × 2 km area; a sensitivity row |\n\
         | **literal** | the paper's setup text as written: a 200 km × 200 km area, the HAP above its centre; a sensitivity row |\n\n\
         Policies, one line style each in every figure: **max_age** (Max-Age-First, the best classical scheduler of \
         `ntnsim compare` among those that play the shared plan; the claims that name no method are measured with it), \
         **greedy** (MODEL.md's age-aware heuristic), **generalist** (the ES policy: one learned index over the shared \
         plan, `policies/generalist`) — these three order the users and play one hand-written plan (full power, CPUs \
         filled oldest first, flight to a centroid); **optimiser** (the resource optimiser: each slot's powers, \
         subchannels, both CPUs' shares and the flight solved from what the agents observe, `docs/optimiser.md`), in every \
         setup; **maddpg** and **p2p-vfrl** (the paper's methods as full-action learners: every output one of the \
         paper's decisions, decoded over the optimiser's solution; shared networks, training seed 1's last actor, `{}`, \
         trained in the model setup by `docs/full-action.md` and played unchanged in every setup — not retrained in \
         the reproduction or the literal setup; one training serves every point), in every setup; **full_power+…** \
         (Baseline 1: \
         the policy with every power at its maximum, the rest its own) and **Fixed** (Baseline 2, `world.mode: Fixed`). \
         Episodes end when every user has completed its 5 tasks or at the horizon, 200 slots.\n\n",
        o.learned.display()
    );
}

fn claims_section(c: &Checked<'_>, md: &mut String) {
    md.push_str(
        "## Claims\n\nEvery statement of section V, the figures' captions, the abstract and the conclusion that a run \
         can test, one row each. The rules (`reproduce/src/claims/mod.rs`, applied by code): the **sign agrees** when the \
         paired change has the paper's sign beyond two standard errors, is **flat** within two and **opposite** beyond \
         two the other way; where the paper states a number, the **number agrees** when it lies inside our 95 % interval \
         (change ± 1.96 s.e.); \"roughly halves\" is the ratio of the mean AoIs within 0.5 ± 0.1 (its s.e. by the delta \
         method on the paired seeds), Baseline 2 \"fails\" when under 1 % of its tasks complete and power allocation's \
         effect is \"marginal\" when the 95 % interval of its change from full power lies within ± 2 % (tolerances the \
         paper does not give: ours); \"the HAP's CPU matters more\" needs the HAP doubling to lower the AoI and by more \
         than the UAVs' doubling; a row over several training runs (`maddpg_vfrl`) takes its standard error from the \
         spread of the runs' means; a method's own rows (`b1_`, `b2_`, `csi_`, `trajectory_` of MADDPG and P2P-VFRL, \
         `b1_users`, `b1_marginal`) are made by each of its training runs on the same paired seeds: the mean over runs \
         and seeds of each run's paired change, its standard error the seeds' and the runs' spreads in quadrature \
         (`reproduce/src/claims/over_runs.rs`; conservative), with rliable's interquartile means of both worlds and \
         the probability that the second is below the first; **untestable** where no policy here does what the claim needs (the reason is given). \
         The paper made section V's sweeps with MADDPG; the rows here that name no method are measured with MaxAge, \
         and the figures carry the optimiser and both methods beside it. \
         Changes are of the mean slot AoI (negative: it fell). \"ntnsim's range\" marks x values the paper does not \
         state. The paper's overall figures (−10.81 %, −10.64 %) are the means of its four values, and so are ours.\n\n\
         | id | claim | where | paper | calibrated | model | literal |\n|---|---|---|---|---|---|---|\n",
    );
    for (k, claim) in table_claims(c) {
        // An untestable claim's reason is said once, in the first setup's column.
        let cols: Vec<String> = c
            .outcomes
            .iter()
            .enumerate()
            .map(|(s, o)| match o[k].verdict {
                Verdict::Untestable if s > 0 => "**untestable**".to_owned(),
                _ => o[k].cell_text(),
            })
            .collect();
        let _ = writeln!(
            md,
            "| `{}` | {} | {} | {} | {} |",
            claim.id,
            claim.text,
            claim.source.name(),
            claim.paper,
            cols.join(" | ")
        );
    }
    md.push('\n');
    for setup in SETUPS {
        let _ = writeln!(md, "- {}.", capitalise(&verdict_sentence(c, setup)));
    }
    md.push('\n');
}

fn capitalise(s: &str) -> String {
    let mut chars = s.chars();
    chars.next().map_or(String::new(), |f| {
        f.to_uppercase().collect::<String>() + chars.as_str()
    })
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
    let _ = write!(md, "## {}\n\nx: `{}`", figure.paper, figure.axis);
    if let Some(note) = figure.range_note {
        let _ = write!(md, " ({note})");
    }
    md.push_str(". Each panel is one user count, every panel on one y scale (the user counts compared as the paper compares them); bars are the 95 % interval of each mean. The paired changes are in the tables.\n\n");
    for setup in SETUPS {
        let policies = page.results.policies(figure.id, setup);
        if policies.is_empty() {
            continue;
        }
        let stem = figure_stem(folder, &format!("{}-{}", figure.id, setup.name()))?;
        charts::draw_figure(page.results, figure, setup, &stem)?;
        let xs = figure.values;
        let _ = write!(
            md,
            "### {} setup\n\n![{} {}](figures/{}-{}.png)\n\n\
             Mean slot AoI at x = {} → x = {}, the change, and the share of tasks done at the last x:\n\n| policy | mode |",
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
        let modes: &[&str] = if figure.modes {
            &["Elastic", "Fixed"]
        } else {
            &["Elastic"]
        };
        for policy in &policies {
            for mode in modes {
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

fn trajectory_section(
    page: &Page<'_>,
    folder: &mut StagedFolder,
    md: &mut String,
) -> Result<(), ReproduceError> {
    let policy = crate::methods(page.opts)
        .maddpg
        .unwrap_or(const { ntnsim_experiment::scenario::PolicySpec::built_in("max_age") });
    let horizon = page.opts.quick.then_some(30);
    let stem = figure_stem(folder, "trajectory")?;
    let (name, seed) = trajectory::draw(policy, horizon, &stem)?;
    let _ = write!(
        md,
        "## Fig. trajectory: Trajectory of UAV-BSs and users' movement\n\n\
         One episode of the reproduction setup with {} users and 2 UAVs (the paper's example), played by {name} on \
         seed {seed} (a full-action learner flies by its own velocity outputs, over the optimiser's flight); the UAVs' \
         tracks solid, {} users' dashed, each track's start a dot and its end a bar, the HAP a black dot. Whether \
         moving helps is the `trajectory` finding: the optimiser, both methods and MaxAge's centroid rule, each flying \
         against UAVs held at their start on paired seeds.\n\n\
         ![trajectory](figures/trajectory.png)\n\n",
        trajectory::USERS,
        trajectory::DRAWN,
    );
    Ok(())
}

fn cells_csv(page: &Page<'_>) -> String {
    let mut out = String::from(
        "figure,setup,x,users,policy,mode,runs,mean_slot_aoi,ci95,completed_percent\n",
    );
    for figure in page.figures {
        for setup in SETUPS {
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
