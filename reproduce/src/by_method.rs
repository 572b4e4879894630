//! Section V's sweeps as the paper made them: the rows of its parameter sweeps that name no
//! method ([`crate::claims::list::sweep_claims`]) played by its method, MADDPG (the
//! full-action learner, training seed 1's last actor), in the reproduction setup, on the
//! headline's paired seeds, with the headline's MaxAge verdict beside each row and finding.
//! The headline stays MaxAge's: the calibration chose the setup on MaxAge's rows, and the
//! learner was trained in another setup.

use std::fmt::Write as _;

use ntnsim_experiment::progress::Progress;
use ntnsim_experiment::scenario::PolicySpec;

use crate::ReproduceError;
use crate::claims::check::Outcome;
use crate::claims::findings::{self, FindingVerdict, Tally};
use crate::claims::play::{self, Played};
use crate::claims::{Claim, list};
use crate::figures::Setup;

/// The start of the names of this section's per-seed files (`maddpg_claims.csv`, …).
pub const FILE_PREFIX: &str = "maddpg_";

/// The method that plays the sweeps, as the report names it.
pub const METHOD: &str = "MADDPG";

/// The sweeps' rows played by the paper's method, in the reproduction setup.
pub struct ByMethod {
    /// The policy that played them.
    pub policy: PolicySpec,
    /// The rows.
    pub claims: Vec<Claim>,
    /// Their outcomes (one setup: the reproduction setup) and runs.
    pub played: Played,
}

/// Plays [`list::sweep_claims`] by `maddpg` in the reproduction setup, as `plan` plays the
/// headline's (its seeds and horizon; its claims policy replaced).
pub fn play(
    maddpg: &PolicySpec,
    plan: &play::Plan,
    progress: &dyn Progress,
) -> Result<ByMethod, ReproduceError> {
    let claims = list::sweep_claims();
    let plan = play::Plan {
        claims_policy: maddpg.clone(),
        ..plan.clone()
    };
    let bases = [Setup::Calibrated.scenario()?];
    let played = play::outcomes(&bases, &claims, &plan, progress)?;
    Ok(ByMethod {
        policy: maddpg.clone(),
        claims,
        played,
    })
}

/// The findings with rows among `claims`, tallied.
fn tallies(claims: &[Claim], outcomes: &[Outcome]) -> Vec<Tally> {
    findings::tally(claims, outcomes)
        .into_iter()
        .filter(|t| t.counts.iter().sum::<usize>() > 0)
        .collect()
}

/// What the sweeps' findings are by the paper's method, for the report's header (no full
/// stop).
pub fn sentence(by: &ByMethod) -> String {
    let t = tallies(&by.claims, &by.played.outcomes[0]);
    let words: Vec<String> = [
        FindingVerdict::Agrees,
        FindingVerdict::Mixed,
        FindingVerdict::Flat,
        FindingVerdict::Opposite,
        FindingVerdict::Untestable,
    ]
    .into_iter()
    .filter_map(|v| {
        let ids: Vec<String> = (t.iter().filter(|x| x.verdict == v))
            .map(|x| format!("`{}`", x.finding.id))
            .collect();
        let word = if v == FindingVerdict::Agrees {
            "agree"
        } else {
            v.word()
        };
        (!ids.is_empty()).then(|| format!("{} {word} ({})", ids.len(), ids.join(", ")))
    })
    .collect();
    format!(
        "played by {} as the paper played them, their {} findings: {}",
        METHOD,
        t.len(),
        words.join(", ")
    )
}

/// The section: each finding and each row by MaxAge (the headline's, `headline` and its
/// outcomes in the reproduction setup) and by the method.
pub fn section(by: &ByMethod, headline: (&[Claim], &[Outcome]), md: &mut String) {
    let (claims, outcomes) = headline;
    let _ = write!(
        md,
        "## Section V's sweeps by the paper's method\n\n\
         The paper made its parameter sweeps with {m}; the rows above that name no method are MaxAge's (the \
         calibration chose the setup on them). Here the same {} rows are played by {m}, the full-action learner \
         (`{}`: training seed 1's last actor, trained in the model setup and not retrained here), in the reproduction \
         setup on the same paired seeds, by the same rules; MaxAge's verdict beside. The runs: `{p}claims.csv`, \
         `{p}claim_points.csv`, `{p}claim_runs.csv`.\n\n\
         A finding here is tallied over these rows alone, for both policies.\n\n\
         | finding | MaxAge | {m} |\n|---|---|---|\n",
        by.claims.len(),
        crate::results::policy_label(&by.policy),
        m = METHOD,
        p = FILE_PREFIX,
    );
    let ours = tallies(&by.claims, &by.played.outcomes[0]);
    // MaxAge's tally over the same rows (a finding's other rows name a method).
    let (same, same_outcomes): (Vec<Claim>, Vec<Outcome>) = (claims.iter().zip(outcomes))
        .filter(|(c, _)| by.claims.iter().any(|b| b.id == c.id))
        .map(|(c, o)| (c.clone(), o.clone()))
        .unzip();
    let theirs = findings::tally(&same, &same_outcomes);
    for t in &ours {
        let max_age = theirs.iter().find(|x| x.finding.id == t.finding.id);
        let cell = |t: &Tally| format!("**{}** ({})", t.verdict.word(), t.rows_text());
        let _ = writeln!(
            md,
            "| `{}` | {} | {} |",
            t.finding.id,
            max_age.map_or("—".to_owned(), cell),
            cell(t)
        );
    }
    md.push_str("\n| id | claim | paper | MaxAge | ");
    md.push_str(METHOD);
    md.push_str(" |\n|---|---|---|---|---|\n");
    for (claim, o) in by.claims.iter().zip(&by.played.outcomes[0]) {
        let max_age = (claims.iter().position(|c| c.id == claim.id))
            .map_or("—".to_owned(), |k| outcomes[k].cell_text());
        let _ = writeln!(
            md,
            "| `{}` | {} | {} | {max_age} | {} |",
            claim.id,
            claim.text,
            claim.paper,
            o.cell_text()
        );
    }
    md.push('\n');
}
