//! The claims table: every quantitative statement of the paper's section V and conclusion,
//! the paper's number, ours in each setup, and whether the trend agrees. A trend agrees when
//! the paired change has the paper's sign and is more than two standard errors from zero;
//! within two it is flat; beyond two the other way it is opposite.

use super::figures::{LEARNED_USERS, Setup, USER_COUNTS};
use super::results::{
    Cell, Results, RunStats, change_percent, completed_percent, fmt_x, mean_interval,
    overall_change_percent, pm,
};

/// The policy the claims are measured with: the best classical scheduler of `ntnsim compare`
/// (MaxAge), the stand-in for the paper's optimised allocation at every user count.
pub const CLAIMS_POLICY: &str = "max_age";

/// How a measured trend compares with the paper's.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Verdict {
    /// The paper's sign, beyond two standard errors.
    Agrees,
    /// Within two standard errors of no change.
    Flat,
    /// The other sign, beyond two standard errors.
    Opposite,
    /// The paper's direction, far from the paper's extent (a failure that is partial).
    Partly,
}

impl Verdict {
    /// The word in the table.
    pub fn word(self) -> &'static str {
        match self {
            Verdict::Agrees => "agrees",
            Verdict::Flat => "flat",
            Verdict::Opposite => "opposite",
            Verdict::Partly => "partly",
        }
    }

    /// The verdict of a change `d ± se` the paper says is negative (`falls`) or positive.
    pub fn of(d: f64, se: f64, falls: bool) -> Verdict {
        let signed = if falls { -d } else { d };
        if signed.abs() <= 2.0 * se || !signed.is_finite() {
            Verdict::Flat
        } else if signed > 0.0 {
            Verdict::Agrees
        } else {
            Verdict::Opposite
        }
    }
}

impl Verdict {
    /// Baseline 2 "fails" at a task size when under 1 % of its tasks complete there (the
    /// paper: none is sent); `done` is the percentage that completed.
    pub fn of_share_failed(done: f64) -> Verdict {
        if done < 1.0 {
            Verdict::Agrees
        } else {
            Verdict::Opposite
        }
    }
}

/// The magnitude rule: the paper's number `paper` lies inside our 95 % interval `d ± 1.96 se`
/// (a normal interval: every cell has ≥ 30 paired seeds in the full run).
pub fn magnitude_agrees(paper: f64, d: f64, se: f64) -> bool {
    (paper - d).abs() <= 1.96 * se
}

/// One setup's measurement of a claim.
#[derive(Debug, Clone)]
pub struct Measured {
    /// The number, as the table shows it.
    pub text: String,
    /// The verdict.
    pub verdict: Verdict,
}

/// One row of the claims table.
#[derive(Debug, Clone)]
pub struct ClaimRow {
    /// The paper's statement.
    pub claim: String,
    /// The paper's number.
    pub paper: String,
    /// Ours, per setup (none where the setup does not run the figure or the policy).
    pub measured: Vec<(Setup, Option<Measured>)>,
}

const SETUPS: [Setup; 3] = [Setup::Literal, Setup::Model, Setup::Ours];

/// The two x values a change claim compares in `setup`: the paper's, or where the setup's
/// axis lacks one of them, its own first and last.
fn endpoints(r: &Results, at: &Cell<'_>, from: f64, to: f64) -> Option<(f64, f64)> {
    let xs = r.xs(at);
    if xs.contains(&from) && xs.contains(&to) {
        return Some((from, to));
    }
    Some((*xs.first()?, *xs.last()?))
}

fn change_text(d: f64, se: f64, from: f64, to: f64, paper: (f64, f64)) -> String {
    let note = if (from, to) == paper {
        String::new()
    } else {
        format!(" ({}→{})", fmt_x(from), fmt_x(to))
    };
    format!("{}{note}", pm(d, se, 2))
}

/// A change of AoI along a figure's axis, for one user count or summed over all (`None`).
fn change(
    r: &Results,
    spec: (&'static str, f64, f64, bool),
    users: Option<u32>,
    policy: &str,
) -> Vec<(Setup, Option<Measured>)> {
    let (figure, from, to, falls) = spec;
    let counts: Vec<u32> = users.map_or(USER_COUNTS.to_vec(), |u| vec![u]);
    per_setup(|setup| {
        let probe = Cell::new(figure, setup, counts[0], policy);
        let (a, b) = endpoints(r, &probe, from, to)?;
        let pairs = counts
            .iter()
            .map(|&u| {
                let at = Cell::new(figure, setup, u, policy);
                Some((r.cell(&at, a)?, r.cell(&at, b)?))
            })
            .collect::<Option<Vec<(&[RunStats], &[RunStats])>>>()?;
        let (d, se) = if pairs.len() == 1 {
            change_percent(pairs[0].0, pairs[0].1)
        } else {
            overall_change_percent(&pairs)
        };
        Some(Measured {
            text: change_text(d, se, a, b, (from, to)),
            verdict: Verdict::of(d, se, falls),
        })
    })
}

fn per_users_rows(
    r: &Results,
    what: &str,
    spec: (&'static str, f64, f64, bool),
    paper: [&str; 5],
    learned: bool,
) -> Vec<ClaimRow> {
    let mut rows: Vec<ClaimRow> = USER_COUNTS
        .iter()
        .zip(paper)
        .map(|(&u, p)| ClaimRow {
            claim: format!("{what}, {u} users"),
            paper: p.to_owned(),
            measured: change(r, spec, Some(u), CLAIMS_POLICY),
        })
        .collect();
    if !paper[4].is_empty() {
        rows.push(ClaimRow {
            claim: format!("{what}, overall"),
            paper: paper[4].to_owned(),
            measured: change(r, spec, None, CLAIMS_POLICY),
        });
    }
    if learned {
        rows.push(ClaimRow {
            claim: format!("{what}, {LEARNED_USERS} users, the shipped MADDPG"),
            paper: "(the paper's figures are MADDPG's)".to_owned(),
            measured: change(r, spec, Some(LEARNED_USERS), "maddpg"),
        });
    }
    rows
}

/// A claim measured in every setup by `measure` (none where the setup lacks its cells).
fn per_setup(measure: impl Fn(Setup) -> Option<Measured>) -> Vec<(Setup, Option<Measured>)> {
    SETUPS
        .iter()
        .map(|&setup| (setup, measure(setup)))
        .collect()
}

/// `policy` against `other` at one point: the AoI change from `other` to `policy`, percent.
fn versus(
    r: &Results,
    figure: &'static str,
    x: f64,
    (policy, other): (&str, &str),
) -> Vec<(Setup, Option<Measured>)> {
    per_setup(|setup| {
        let a = Cell::new(figure, setup, LEARNED_USERS, policy);
        let b = Cell::new(figure, setup, LEARNED_USERS, other);
        let (d, se) = change_percent(r.cell(&b, x)?, r.cell(&a, x)?);
        Some(Measured {
            text: pm(d, se, 2),
            verdict: Verdict::of(d, se, true),
        })
    })
}

/// Doubling the HAP's CPU (5·10⁹ → 10¹⁰) against doubling the UAVs' (10⁹ → 2·10⁹).
fn cpu_comparison(r: &Results) -> Vec<(Setup, Option<Measured>)> {
    per_setup(|setup| {
        let hap = Cell::new("hap_cpu", setup, LEARNED_USERS, CLAIMS_POLICY);
        let uav = Cell::new("uav_cpu", setup, LEARNED_USERS, CLAIMS_POLICY);
        let (dh, sh) = change_percent(r.cell(&hap, 5e9)?, r.cell(&hap, 10e9)?);
        let (du, su) = change_percent(r.cell(&uav, 1e9)?, r.cell(&uav, 2e9)?);
        let se = (sh * sh + su * su).sqrt();
        Some(Measured {
            text: format!("HAP ×2: {}, UAV ×2: {}", pm(dh, sh, 2), pm(du, su, 2)),
            verdict: Verdict::of(dh - du, se, true),
        })
    })
}

/// Baseline 2 (Fixed) at the task sizes the paper says it fails at: the tasks it completes.
fn fixed_fails(r: &Results) -> Vec<(Setup, Option<Measured>)> {
    per_setup(|setup| {
        let at = Cell::new("task_size", setup, LEARNED_USERS, CLAIMS_POLICY).in_mode("Fixed");
        let big = [r.cell(&at, 8e5)?, r.cell(&at, 1e6)?].concat();
        let done = completed_percent(&big);
        Some(Measured {
            text: format!("{done:.1} % of tasks completed"),
            verdict: match done {
                d if d < 1.0 => Verdict::Agrees,
                d if d < 50.0 => Verdict::Partly,
                _ => Verdict::Opposite,
            },
        })
    })
}

/// Elastic against Fixed at the smallest task size of each setup: the ratio of their AoI; the
/// trend agrees when Elastic's is lower beyond two standard errors of the paired change.
fn halves(r: &Results) -> Vec<(Setup, Option<Measured>)> {
    per_setup(|setup| {
        let elastic = Cell::new("task_size", setup, LEARNED_USERS, CLAIMS_POLICY);
        let fixed = elastic.in_mode("Fixed");
        let x = *r.xs(&elastic).first()?;
        let (e_runs, f_runs) = (r.cell(&elastic, x)?, r.cell(&fixed, x)?);
        let (e, _) = mean_interval(e_runs);
        let (f, _) = mean_interval(f_runs);
        let (d, se) = change_percent(f_runs, e_runs);
        Some(Measured {
            text: format!("Elastic/Fixed = {:.2} at {} bits", e / f, fmt_x(x)),
            verdict: Verdict::of(d, se, true),
        })
    })
}

/// Every claim of section V and the conclusion that the figures' runs measure (MADDPG against
/// P2P-VFRL is the convergence section's).
pub fn claims(r: &Results) -> Vec<ClaimRow> {
    let mut rows = per_users_rows(
        r,
        "users' power 0.1 → 0.2 W: AoI change",
        ("user_power", 0.1, 0.2, true),
        ["−9.98 %", "−9.92 %", "−10.86 %", "−12.48 %", "−10.81 %"],
        true,
    );
    rows.extend(per_users_rows(
        r,
        "UAVs' power 0.1 → 0.5 W: AoI change",
        ("uav_power", 0.1, 0.5, true),
        ["−8.22 %", "−8.32 %", "−11.20 %", "−14.82 %", "−10.64 %"],
        true,
    ));
    rows.extend(per_users_rows(
        r,
        "subchannels 2 → 16: AoI change",
        ("subchannels", 2.0, 16.0, true),
        ["−6.98 %", "−7.01 %", "−10.35 %", "−11.98 %", ""],
        // The shipped flat-layout MLP runs at 8 subchannels only: no change to measure.
        false,
    ));
    rows.extend(trend_claims(r));
    rows.extend(baseline_claims(r));
    rows
}

fn row(claim: String, paper: &str, measured: Vec<(Setup, Option<Measured>)>) -> ClaimRow {
    ClaimRow {
        claim,
        paper: paper.to_owned(),
        measured,
    }
}

/// The trends of the computing, task-size and CSI figures, at the learned policy's user count.
fn trend_claims(r: &Results) -> Vec<ClaimRow> {
    let u = LEARNED_USERS;
    vec![
        row(
            format!("UAV CPU 0.5 → 3·10⁹: AoI falls ({u} users)"),
            "falls",
            change(r, ("uav_cpu", 0.5e9, 3e9, true), Some(u), CLAIMS_POLICY),
        ),
        row(
            format!("HAP CPU 2 → 10·10⁹: AoI falls ({u} users)"),
            "falls",
            change(r, ("hap_cpu", 2e9, 10e9, true), Some(u), CLAIMS_POLICY),
        ),
        row(
            format!(
                "the HAP's CPU matters more than the UAVs' ({u} users; each doubled from the table's value)"
            ),
            "HAP's effect larger",
            cpu_comparison(r),
        ),
        row(
            format!("AoI grows with the task size, Elastic ({u} users)"),
            "grows",
            change(r, ("task_size", 1e5, 1e6, false), Some(u), CLAIMS_POLICY),
        ),
        row(
            format!("AoI grows with CSI uncertainty 0 → 20 % ({u} users)"),
            "grows",
            change(r, ("csi", 0.0, 0.2, false), Some(u), CLAIMS_POLICY),
        ),
        row(
            format!("AoI grows with CSI uncertainty 0 → 20 %, the shipped MADDPG ({u} users)"),
            "grows",
            change(r, ("csi", 0.0, 0.2, false), Some(u), "maddpg"),
        ),
    ]
}

/// The claims against Baselines 1 and 2, at the learned policy's user count.
fn baseline_claims(r: &Results) -> Vec<ClaimRow> {
    let u = LEARNED_USERS;
    vec![
        row(
            format!(
                "power allocation beats Baseline 1, users' power 0.2 W (MADDPG against full_power+maddpg, {u} users)"
            ),
            "lower AoI",
            versus(r, "user_power", 0.2, ("maddpg", "full_power+maddpg")),
        ),
        row(
            format!(
                "power allocation beats Baseline 1, UAVs' power 0.5 W (MADDPG against full_power+maddpg, {u} users)"
            ),
            "lower AoI",
            versus(r, "uav_power", 0.5, ("maddpg", "full_power+maddpg")),
        ),
        row(
            "…and by more as users grow (not measurable: the shipped MLP runs at 40 users only)"
                .to_owned(),
            "grows with users",
            per_setup(|_| None),
        ),
        row(
            format!(
                "Baseline 1 over greedy equals greedy (greedy already sends at full power; users' power 0.2 W, {u} users)"
            ),
            "(ours)",
            versus(r, "user_power", 0.2, ("greedy", "full_power+greedy")),
        ),
        row(
            format!("Baseline 2 fails to transmit 8·10⁵ and 10⁶-bit tasks ({u} users)"),
            "no task sent",
            fixed_fails(r),
        ),
        row(
            format!("task scheduling roughly halves AoI for small tasks ({u} users)"),
            "≈ 0.5",
            halves(r),
        ),
    ]
}
