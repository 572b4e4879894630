//! The claims' runs, published beside the report so that every row's paired ± and verdict
//! can be re-derived from files rather than taken on trust: `claims.csv` (each row's outcome
//! in each setup and the points it read), `claim_points.csv` (each distinct world played)
//! and `claim_runs.csv` (each point's mean slot AoI and tasks on every paired seed —
//! replication `r` on `derive_seed(3, r)` —, the numbers every rule of
//! [`crate::claims`] is applied to).

use std::fmt::Write as _;

use ntnsim_experiment::output::{OutputError, StagedFolder};

use crate::claims::Claim;
use crate::claims::findings::finding_of;
use crate::claims::play::Played;
use crate::figures::SETUPS;

/// A CSV field: quoted, inner quotes doubled.
pub(crate) fn field(text: &str) -> String {
    format!("\"{}\"", text.replace('"', "\"\""))
}

/// `claims.csv`: setup, claim, finding, verdict, whether the paper's number agrees, our
/// number, and the points read (ids of `claim_points.csv`, in the test's order).
pub fn claims_csv(claims: &[Claim], played: &Played) -> String {
    let mut out = String::from("setup,claim,finding,verdict,number_agrees,ours,points\n");
    // The setups played, in `SETUPS` order (section V's sweeps by the paper's method play the
    // first alone).
    for (s, setup) in SETUPS.iter().enumerate().take(played.outcomes.len()) {
        for (k, claim) in claims.iter().enumerate() {
            let o = &played.outcomes[s][k];
            let points: Vec<String> = played.index[s][k].iter().map(usize::to_string).collect();
            let _ = writeln!(
                out,
                "{},{},{},{},{},{},{}",
                setup.name(),
                claim.id,
                finding_of(&claim.id).map_or("", |f| f.id),
                o.verdict.word(),
                o.magnitude.map_or(String::new(), |m| m.to_string()),
                field(&o.text),
                points.join(" ")
            );
        }
    }
    out
}

/// `claim_points.csv`: each distinct world, as the first claim that needs it states it.
pub fn points_csv(played: &Played) -> String {
    let mut out = String::from("point,setup,users,policy,settings\n");
    for (i, p) in played.points.iter().enumerate() {
        let settings: Vec<String> = p
            .point
            .set
            .iter()
            .map(|(path, value)| format!("{path}={value}"))
            .collect();
        let _ = writeln!(
            out,
            "{i},{},{},{},{}",
            SETUPS[p.setup].name(),
            p.point.users,
            p.policy,
            field(&settings.join(" "))
        );
    }
    out
}

/// `claim_runs.csv`: every point's runs, in replication order.
pub fn runs_csv(played: &Played) -> String {
    let mut out = String::from("point,replication,mean_slot_aoi,tasks_completed,tasks_generated\n");
    for (i, p) in played.points.iter().enumerate() {
        for (r, run) in p.runs.iter().enumerate() {
            let _ = writeln!(
                out,
                "{i},{r},{:?},{},{}",
                run.aoi, run.completed, run.generated
            );
        }
    }
    out
}

/// Writes the three files into the report's folder, each name after `prefix`.
pub fn write(
    prefix: &str,
    claims: &[Claim],
    played: &Played,
    folder: &mut StagedFolder,
) -> Result<(), OutputError> {
    let claims_text = claims_csv(claims, played);
    folder.write(&format!("{prefix}claims.csv"), claims_text.as_bytes())?;
    folder.write(
        &format!("{prefix}claim_points.csv"),
        points_csv(played).as_bytes(),
    )?;
    folder.write(
        &format!("{prefix}claim_runs.csv"),
        runs_csv(played).as_bytes(),
    )?;
    Ok(())
}
