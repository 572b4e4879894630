//! The paper's horizon: its agents "allocate resources until all tasks are processed", while
//! the figures' episodes stop at 200 slots. Every row MaxAge or the optimiser plays is played
//! again with episodes that run until every user has completed its tasks (capped at
//! [`UNTIL_DONE_CAP_SLOTS`]), and the report sets each finding's verdict at both horizons
//! side by side (`until_done.csv` has every row).

use std::fmt::Write as _;

use crate::claims::check::Outcome;
use crate::claims::findings::{self, FindingVerdict};
use crate::claims::{self, Claim, Verdict};
use crate::figures::{self, SETUPS, Setup};
use crate::results::completed_percent;
use crate::{Options, ReproduceError, scale};
use ntnsim_experiment::progress::Progress;

/// The paper's horizon: episodes run until every task is processed, capped at this many
/// slots (the paper: "until all tasks are processed"; the figures' 200-slot episodes end
/// earlier when tasks remain).
pub const UNTIL_DONE_CAP_SLOTS: u64 = 2000;

/// The setups the until-done rows are played in: the literal setup's episodes need some 3,300
/// slots to finish (16 times the figures' cost), so it is left out and the report says so.
pub const UNTIL_DONE_SETUPS: [Setup; 2] = [Setup::Calibrated, Setup::Model];

/// The claims re-played until every task is processed (those of MaxAge and of the optimiser:
/// the learned policies are not re-played), in [`UNTIL_DONE_SETUPS`].
pub(crate) fn check_until_done(
    opts: &Options,
    progress: &dyn Progress,
) -> Result<(Vec<claims::Claim>, claims::play::Played), ReproduceError> {
    let claims: Vec<claims::Claim> = claims::list::report_claims(&claims::list::Methods::default())
        .into_iter()
        // b1_marginal is played by MADDPG in the main table, by the optimiser without it.
        .filter(|c| !matches!(c.test, claims::check::Test::Untestable(_)) && c.id != "b1_marginal")
        .collect();
    let bases = UNTIL_DONE_SETUPS
        .iter()
        .map(|s| s.scenario())
        .collect::<Result<Vec<_>, _>>()?;
    let plan = claims::play::Plan {
        replications: scale(opts).replications,
        master: figures::REPORT_MASTER,
        horizon_slots: Some(if opts.quick { 60 } else { UNTIL_DONE_CAP_SLOTS }),
    };
    let work = || claims::play::outcomes(&bases, &claims, plan, progress);
    let played = ntnsim_experiment::threads::install(opts.threads, work)??;
    Ok((claims, played))
}

/// What the horizon's table reads: the report's rows at 200 slots, and the re-played ones.
pub struct Rows<'a> {
    /// The report's claims (and levers).
    pub claims: &'a [Claim],
    /// Their outcomes, `[setup][claim]`, setups in [`SETUPS`] order.
    pub outcomes: &'a [Vec<Outcome>],
    /// The re-played claims and their runs, setups in [`UNTIL_DONE_SETUPS`] order.
    pub until_done: (&'a [Claim], &'a claims::play::Played),
}

/// The 200-slot outcomes of the re-played rows, from the main table (setups in
/// [`UNTIL_DONE_SETUPS`] order).
fn short_outcomes(page: &Rows<'_>) -> Vec<Vec<Outcome>> {
    let claims = page.until_done.0;
    UNTIL_DONE_SETUPS
        .iter()
        .map(|&setup| {
            let s = SETUPS.iter().position(|&x| x == setup).unwrap_or(0);
            claims
                .iter()
                .map(|c| {
                    let k = page.claims.iter().position(|p| p.id == c.id);
                    k.map_or_else(
                        || Outcome {
                            text: String::new(),
                            verdict: Verdict::Untestable,
                            magnitude: None,
                        },
                        |k| page.outcomes[s][k].clone(),
                    )
                })
                .collect()
        })
        .collect()
}

/// The findings at the figures' 200-slot horizon against episodes that run until every task
/// is processed (the paper's), in the setups where that was played.
pub fn section(page: &Rows<'_>, md: &mut String) {
    let (claims, played) = page.until_done;
    let _ = write!(
        md,
        "## The paper's horizon: until every task is processed\n\n\
         The paper's agents \"allocate resources until all tasks are processed\"; the figures above stop at 200 slots, \
         when some tasks may remain. Here every row that MaxAge or the optimiser plays is played again with episodes \
         that run until each user has completed its 5 tasks, capped at {} slots, on the same seeds; the learned \
         policies are not re-played. The literal setup is left out: its episodes need some 3,300 slots to finish. \
         Each cell: the finding's verdict over these rows at 200 slots → until done.\n\n\
         | finding | {} |\n|---|{}\n",
        UNTIL_DONE_CAP_SLOTS,
        UNTIL_DONE_SETUPS.map(|s| s.name().to_owned()).join(" | "),
        "---|".repeat(UNTIL_DONE_SETUPS.len()),
    );
    let short = short_outcomes(page);
    let done: Vec<String> = (0..UNTIL_DONE_SETUPS.len())
        .map(|s| {
            let runs: Vec<_> = played
                .points
                .iter()
                .filter(|p| p.setup == s)
                .flat_map(|p| p.runs.iter().copied())
                .collect();
            format!("{:.1} %", completed_percent(&runs))
        })
        .collect();
    let long: Vec<Vec<findings::Tally>> = played
        .outcomes
        .iter()
        .map(|o| findings::tally(claims, o))
        .collect();
    let before: Vec<Vec<findings::Tally>> =
        short.iter().map(|o| findings::tally(claims, o)).collect();
    for (i, f) in findings::FINDINGS.iter().enumerate() {
        if long
            .iter()
            .all(|t| t[i].verdict == FindingVerdict::Untestable)
        {
            continue;
        }
        let cells: Vec<String> = (0..long.len())
            .map(|s| {
                let (a, b) = (before[s][i].verdict, long[s][i].verdict);
                let mark = if a == b { "" } else { " (**changes**)" };
                format!("{} → **{}**{mark}", a.word(), b.word())
            })
            .collect();
        let _ = writeln!(md, "| `{}` | {} |", f.id, cells.join(" | "));
    }
    let _ = writeln!(
        md,
        "\nTasks completed until done: {}. Every row's outcome at both horizons is in `until_done.csv`.\n",
        UNTIL_DONE_SETUPS
            .iter()
            .zip(&done)
            .map(|(s, d)| format!("{d} ({})", s.name()))
            .collect::<Vec<_>>()
            .join(", ")
    );
}

/// `until_done.csv`: each re-played row's outcome until done, beside its 200-slot one.
pub fn csv(page: &Rows<'_>) -> String {
    let (claims, played) = page.until_done;
    let mut out = String::from(
        "setup,claim,verdict_200_slots,ours_200_slots,verdict_until_done,ours_until_done\n",
    );
    for (s, setup) in UNTIL_DONE_SETUPS.iter().enumerate() {
        let main = SETUPS.iter().position(|x| x == setup).unwrap_or(0);
        for (k, claim) in claims.iter().enumerate() {
            let Some(at) = page.claims.iter().position(|p| p.id == claim.id) else {
                continue;
            };
            let (a, b) = (&page.outcomes[main][at], &played.outcomes[s][k]);
            let _ = writeln!(
                out,
                "{},{},{},\"{}\",{},\"{}\"",
                setup.name(),
                claim.id,
                a.verdict.word(),
                a.text.replace('"', "\"\""),
                b.verdict.word(),
                b.text.replace('"', "\"\"")
            );
        }
    }
    out
}
