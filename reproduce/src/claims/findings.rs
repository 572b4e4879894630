//! The claims grouped into findings: one finding is one thing the paper says (the users'
//! power helps, by these amounts, the more so with more users), tested by several rows that
//! are not independent (the same sweep at four user counts, their mean, their trend). The
//! headline counts findings, not rows, so a trend stated eight ways is counted once.
//!
//! A finding's verdict, by written rule ([`FindingVerdict::of`]), over its testable rows:
//! **agrees** when every one agrees, **flat** when every one is flat, **opposite** when every
//! one is opposite, **mixed** otherwise (the counts are given), **untestable** when none is
//! testable.

use super::check::Outcome;
use super::{Claim, Verdict};

/// One finding of the paper: its id, what the paper says, and which claims test it.
#[derive(Debug, Clone, Copy)]
pub struct Finding {
    /// A short id.
    pub id: &'static str,
    /// What the paper finds, in a few words.
    pub text: &'static str,
    /// Whether a claim id is one of its rows.
    pub holds: fn(&str) -> bool,
}

/// Every finding, in the paper's order. Each claim of the table belongs to exactly one (a
/// test holds it).
pub const FINDINGS: [Finding; 14] = [
    Finding {
        id: "user_power",
        text: "more users' power lowers the AoI, by the paper's amounts, more with more users",
        holds: |c| c.starts_with("up"),
    },
    Finding {
        id: "uav_power",
        text: "more UAV (backhaul) power lowers the AoI, by the paper's amounts, more with more users",
        holds: |c| c.starts_with("bp"),
    },
    Finding {
        id: "subchannels",
        text: "more subchannels lower the AoI, more with more users",
        holds: |c| c.starts_with('n') && c != "n_vs_cpu",
    },
    Finding {
        id: "uav_cpu",
        text: "more UAV CPU lowers the AoI",
        holds: |c| c == "uav",
    },
    Finding {
        id: "hap_cpu",
        text: "more HAP CPU lowers the AoI",
        holds: |c| c == "hap",
    },
    Finding {
        id: "cpu_order",
        text: "the HAP's CPU matters more than the UAVs'",
        holds: |c| c == "cpu",
    },
    Finding {
        id: "n_vs_cpu",
        text: "subchannels matter less than computing",
        holds: |c| c == "n_vs_cpu",
    },
    Finding {
        id: "task_size",
        text: "the AoI grows with the task size",
        holds: |c| c == "size",
    },
    Finding {
        id: "csi",
        text: "the AoI grows with the CSI uncertainty (the classical scheduler, both methods, the table)",
        holds: |c| c.starts_with("csi") || c.starts_with("t_"),
    },
    Finding {
        id: "baseline2_fails",
        text: "Baseline 2 sends no large task",
        holds: |c| c == "b2fails",
    },
    Finding {
        id: "scheduling",
        text: "task scheduling beats Baseline 2: it halves the small tasks' AoI, the more so the larger the task",
        holds: |c| c == "halves" || c == "b2worse" || c.starts_with("b2_"),
    },
    Finding {
        id: "baseline1",
        text: "power allocation beats full power (Baseline 1), more with more users (§V); marginally (abstract)",
        holds: |c| c.starts_with("b1_"),
    },
    Finding {
        id: "trajectory",
        text: "the UAV-BSs' flight lowers the AoI",
        holds: |c| c.starts_with("trajectory"),
    },
    Finding {
        id: "maddpg_vfrl",
        text: "MADDPG is ahead of P2P-VFRL",
        holds: |c| c == "maddpg_vfrl",
    },
];

/// The finding claim `id` belongs to.
pub fn finding_of(id: &str) -> Option<&'static Finding> {
    FINDINGS.iter().find(|f| (f.holds)(id))
}

/// A finding's verdict in one setup.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FindingVerdict {
    /// Every testable row agrees.
    Agrees,
    /// Every testable row is flat.
    Flat,
    /// Every testable row is opposite.
    Opposite,
    /// The testable rows differ.
    Mixed,
    /// No row is testable.
    Untestable,
}

impl FindingVerdict {
    /// The word in the table.
    pub fn word(self) -> &'static str {
        match self {
            FindingVerdict::Agrees => "agrees",
            FindingVerdict::Flat => "flat",
            FindingVerdict::Opposite => "opposite",
            FindingVerdict::Mixed => "mixed",
            FindingVerdict::Untestable => "untestable",
        }
    }

    /// The rule of the module doc, over the verdicts of a finding's rows.
    pub fn of(rows: &[Verdict]) -> FindingVerdict {
        let testable: Vec<Verdict> = rows
            .iter()
            .copied()
            .filter(|&v| v != Verdict::Untestable)
            .collect();
        let all = |v: Verdict| testable.iter().all(|&x| x == v);
        match testable.first() {
            None => FindingVerdict::Untestable,
            Some(_) if all(Verdict::Agrees) => FindingVerdict::Agrees,
            Some(_) if all(Verdict::Flat) => FindingVerdict::Flat,
            Some(_) if all(Verdict::Opposite) => FindingVerdict::Opposite,
            Some(_) => FindingVerdict::Mixed,
        }
    }
}

/// One finding's rows in one setup: the claims' indices and how many rows of each verdict.
#[derive(Debug, Clone)]
pub struct Tally {
    /// The finding.
    pub finding: &'static Finding,
    /// Its verdict.
    pub verdict: FindingVerdict,
    /// Rows that agree, are flat, opposite, untestable.
    pub counts: [usize; 4],
    /// The ids of its flat rows.
    pub flat_rows: Vec<String>,
}

impl Tally {
    /// "3 agree, 1 flat" — the rows behind a mixed verdict.
    pub fn rows_text(&self) -> String {
        let words = ["agree", "flat", "opposite", "untestable"];
        let parts: Vec<String> = self
            .counts
            .iter()
            .zip(words)
            .filter(|(n, _)| **n > 0)
            .map(|(n, w)| format!("{n} {w}"))
            .collect();
        parts.join(", ")
    }
}

/// Every finding's tally in one setup, from the claims (those with a paper's word: the
/// levers have none) and their outcomes there.
pub fn tally(claims: &[Claim], outcomes: &[Outcome]) -> Vec<Tally> {
    FINDINGS
        .iter()
        .map(|f| {
            let rows: Vec<(&Claim, &Outcome)> = claims
                .iter()
                .zip(outcomes)
                .filter(|(c, _)| !c.paper.is_empty() && (f.holds)(&c.id))
                .collect();
            let verdicts: Vec<Verdict> = rows.iter().map(|(_, o)| o.verdict).collect();
            let mut counts = [0; 4];
            for v in &verdicts {
                counts[match v {
                    Verdict::Agrees => 0,
                    Verdict::Flat => 1,
                    Verdict::Opposite => 2,
                    Verdict::Untestable => 3,
                }] += 1;
            }
            Tally {
                finding: f,
                verdict: FindingVerdict::of(&verdicts),
                counts,
                flat_rows: rows
                    .iter()
                    .filter(|(_, o)| o.verdict == Verdict::Flat)
                    .map(|(c, _)| c.id.clone())
                    .collect(),
            }
        })
        .collect()
}
