//! The claims grouped into findings: every row in exactly one, and the finding's rule.

use ntnsim_experiment::scenario::PolicySpec;
use ntnsim_reproduce::claims::Verdict;
use ntnsim_reproduce::claims::findings::{FINDINGS, FindingVerdict};
use ntnsim_reproduce::claims::methods::{Methods, report_claims};

/// Both methods with two training runs each (seed 1's on the figures).
pub(crate) fn two_runs_each() -> Methods {
    let at = |d: &str| PolicySpec::Checkpoint(d.into());
    Methods {
        maddpg: Some(at("maddpg-s1-last")),
        vfrl: Some(at("vfrl-s1-last")),
        maddpg_runs: vec![at("maddpg-s1-last"), at("maddpg-s2-last")],
        vfrl_runs: vec![at("vfrl-s1-last"), at("vfrl-s2-last")],
    }
}

fn every_claim() -> Vec<ntnsim_reproduce::claims::Claim> {
    report_claims(&two_runs_each())
}

#[test]
fn every_row_of_the_table_is_in_exactly_one_finding() {
    for claim in every_claim() {
        let holders: Vec<&str> = FINDINGS
            .iter()
            .filter(|f| (f.holds)(&claim.id))
            .map(|f| f.id)
            .collect();
        assert_eq!(holders.len(), 1, "{}: in {holders:?}", claim.id);
    }
    // The CSI trend is stated eight ways (the scheduler, both methods, the table's five
    // rows): one finding.
    let csi = FINDINGS.iter().find(|f| f.id == "csi").map(|f| f.holds);
    let rows = every_claim()
        .iter()
        .filter(|c| csi.is_some_and(|h| h(&c.id)))
        .count();
    assert_eq!(rows, 8);
}

#[test]
fn a_finding_agrees_only_when_every_testable_row_does() {
    use Verdict::{Agrees, Flat, Opposite, Untestable};
    let of = FindingVerdict::of;
    assert_eq!(of(&[Agrees, Agrees, Untestable]), FindingVerdict::Agrees);
    assert_eq!(of(&[Agrees, Flat]), FindingVerdict::Mixed);
    assert_eq!(of(&[Flat, Flat]), FindingVerdict::Flat);
    assert_eq!(of(&[Opposite, Untestable]), FindingVerdict::Opposite);
    assert_eq!(of(&[Opposite, Agrees]), FindingVerdict::Mixed);
    assert_eq!(of(&[Untestable]), FindingVerdict::Untestable);
    assert_eq!(of(&[]), FindingVerdict::Untestable);
}
