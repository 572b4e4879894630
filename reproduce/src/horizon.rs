//! The paper's horizon: its agents "allocate resources until all tasks are processed", while
//! the figures' episodes stop at 200 slots. Every row MaxAge or the optimiser plays is played
//! again with episodes that run until every user has completed its tasks (capped at
//! [`UNTIL_DONE_CAP_SLOTS`]), and the report sets each finding's verdict at both horizons
//! side by side (`until_done.csv` has every row).

use std::fmt::Write as _;

use crate::claims::check::Outcome;
use crate::claims::findings::{self, FindingVerdict};
use crate::claims::{self, Claim};
use crate::figures::{self, SETUPS, Setup};
use crate::per_seed::field;
use crate::results::completed_percent;
use crate::{Options, ReproduceError, scale};
use ntnsim_experiment::progress::Progress;
use ntnsim_experiment::scenario::PolicySpec;

/// The paper's horizon: episodes run until every task is processed, capped at this many
/// slots (the paper: "until all tasks are processed"; the figures' 200-slot episodes end
/// earlier when tasks remain).
pub const UNTIL_DONE_CAP_SLOTS: u64 = 2000;

/// The setups the until-done rows are played in: the literal setup's episodes need some 3,300
/// slots to finish (16 times the figures' cost), so it is left out and the report says so.
pub const UNTIL_DONE_SETUPS: [Setup; 2] = [Setup::Calibrated, Setup::Model];

/// The rows re-played until done, and what they found.
pub struct UntilDone {
    /// Indices into the report's claims of the rows re-played.
    pub rows: Vec<usize>,
    /// Their runs and outcomes, setups in [`UNTIL_DONE_SETUPS`] order, rows in `rows` order.
    pub played: claims::play::Played,
}

/// Whether `policy` is learned (a checkpoint, or Baseline 1 over one).
fn learned(policy: &PolicySpec) -> bool {
    match policy {
        PolicySpec::Checkpoint(_) => true,
        PolicySpec::FullPowerOf(inner) => learned(inner),
        _ => false,
    }
}

/// Re-plays, until every task is processed, the rows of the report's `claims` (those with
/// the paper's word) that only MaxAge and the optimiser play — the learned policies are not
/// re-played — in [`UNTIL_DONE_SETUPS`].
pub(crate) fn check_until_done(
    opts: &Options,
    claims: &[Claim],
    progress: &dyn Progress,
) -> Result<UntilDone, ReproduceError> {
    let rows: Vec<usize> = (0..claims.len())
        .filter(|&k| {
            let c = &claims[k];
            let points = c.test.points();
            !c.paper.is_empty()
                && !points.is_empty()
                && points
                    .iter()
                    .all(|p| !p.policy.as_ref().is_some_and(learned))
        })
        .collect();
    let replayed: Vec<Claim> = rows.iter().map(|&k| claims[k].clone()).collect();
    let bases = UNTIL_DONE_SETUPS
        .iter()
        .map(|s| s.scenario())
        .collect::<Result<Vec<_>, _>>()?;
    let plan = claims::play::Plan {
        replications: scale(opts).replications,
        master: figures::REPORT_MASTER,
        horizon_slots: Some(if opts.quick { 60 } else { UNTIL_DONE_CAP_SLOTS }),
        claims_policy: PolicySpec::built_in(claims::CLAIMS_POLICY),
    };
    let work = || claims::play::outcomes(&bases, &replayed, &plan, progress);
    let played = ntnsim_experiment::threads::install(opts.threads, work)??;
    Ok(UntilDone { rows, played })
}

/// What the horizon's table reads: the report's rows at 200 slots, and the re-played ones.
pub struct Rows<'a> {
    /// The report's claims (and levers).
    pub claims: &'a [Claim],
    /// Their outcomes, `[setup][claim]`, setups in [`SETUPS`] order.
    pub outcomes: &'a [Vec<Outcome>],
    /// The rows re-played until done.
    pub until_done: &'a UntilDone,
}

impl Rows<'_> {
    /// The re-played rows' claims.
    fn replayed(&self) -> Vec<Claim> {
        self.until_done
            .rows
            .iter()
            .map(|&k| self.claims[k].clone())
            .collect()
    }

    /// The re-played rows' outcomes at 200 slots, in setup `s` of [`UNTIL_DONE_SETUPS`].
    fn short(&self, s: usize) -> Vec<Outcome> {
        let main = SETUPS
            .iter()
            .position(|&x| x == UNTIL_DONE_SETUPS[s])
            .unwrap_or(0);
        self.until_done
            .rows
            .iter()
            .map(|&k| self.outcomes[main][k].clone())
            .collect()
    }
}

/// The findings at the figures' 200-slot horizon against episodes that run until every task
/// is processed (the paper's), in the setups where that was played.
pub fn section(page: &Rows<'_>, md: &mut String) {
    let (claims, played) = (&page.replayed(), &page.until_done.played);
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
    let before: Vec<Vec<findings::Tally>> = (0..UNTIL_DONE_SETUPS.len())
        .map(|s| findings::tally(claims, &page.short(s)))
        .collect();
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
    let played = &page.until_done.played;
    let mut out = String::from(
        "setup,claim,verdict_200_slots,ours_200_slots,verdict_until_done,ours_until_done\n",
    );
    for (s, setup) in UNTIL_DONE_SETUPS.iter().enumerate() {
        let short = page.short(s);
        for (i, &k) in page.until_done.rows.iter().enumerate() {
            let (a, b) = (&short[i], &played.outcomes[s][i]);
            let _ = writeln!(
                out,
                "{},{},{},{},{},{}",
                setup.name(),
                page.claims[k].id,
                a.verdict.word(),
                field(&a.text),
                b.verdict.word(),
                field(&b.text)
            );
        }
    }
    out
}
