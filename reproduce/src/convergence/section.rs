//! The convergence section of the report: how the trainings were read and scored, the
//! figure ([`crate::charts::draw_convergence`]) and the table of every case.

use std::fmt::Write as _;

use ntnsim_experiment::output::{OutputError, StagedFolder};
use ntnsim_experiment::stats::mean_se;

use super::{Convergence, TRAINING_SEEDS};
use crate::charts;
use crate::markdown::figure_stem;
use crate::results::pm;

/// When the trainings scored their actors, in words: the episodes and the first point's
/// updates (the most of any training), e.g. "after training episodes 2, 4, …, 20 of seed 1's
/// MADDPG; the first point after at most 0 updates".
fn scoring_cadence(c: &Convergence) -> String {
    let Some(t) = c.cases.first().and_then(|k| k.trainings.first()) else {
        return "no training read".into();
    };
    let episodes: Vec<String> = t.validation.iter().map(|v| v.episode.to_string()).collect();
    let listed = if episodes.len() > 4 {
        let last = &episodes[episodes.len() - 1];
        format!("{}, {}, …, {last}", episodes[0], episodes[1])
    } else {
        episodes.join(", ")
    };
    let first_updates = (c.cases.iter().flat_map(|k| &k.trainings))
        .filter_map(|t| t.validation.first().map(|v| v.updates))
        .max()
        .unwrap_or(0);
    let first = if first_updates == 0 {
        "before any update".to_owned()
    } else {
        format!("after at most {first_updates} updates")
    };
    format!(
        "after training episodes {listed} of seed {}'s {}; the first point {first}",
        t.seed, c.cases[0].algorithm
    )
}

/// The convergence section: how the trainings were read and scored, the figure, and the
/// table of every case.
pub fn section(
    c: &Convergence,
    folder: &mut StagedFolder,
    md: &mut String,
) -> Result<(), OutputError> {
    let _ = write!(
        md,
        "## Fig. reward: convergence of MADDPG and P2P-VFRL, and Table tab:performancereward\n\n\
         From the trainings in `{}` (read, never trained here; how they were made: its README): each method at each \
         CSI error from {} training seeds, in the reproduction setup (each training's `scenario.ron`, named `{}`). Every training's last actors, MaxAge, greedy and random play \
         the same {} held-out seeds (`ntnsim train`'s evaluation indices under the report's master seed); a case's \
         AoI on a seed is the mean of its trainings'. The gap is the paper's, `(A_ref − A) / A_ref` with `A_ref` \
         MADDPG's at perfect CSI (negative: worse), its standard error from the spread of the trainings' means (so the \
         training seeds' spread is in it); a gap gets a verdict only where the trainings of both cases beat random. \
         These are the ranked learners of `policies/reproduction`'s recipe (they learn the order over the shared plan), \
         not the figures' full-action ones. The figure draws the paper's quantity, the reward, as each training scored \
         its actors while it learned ({}): the actors without noise on the training's {} fixed validation seeds \
         (`episodes.csv`'s `validation_mean_slot_aoi`; the reward per slot, `−(1/M) Σ_m A_m(t)` averaged over the slots, \
         is minus that AoI). The worlds stay the same from point to point, so a line moves only with what the actors \
         learned; the mean over the training seeds, bars their lowest and highest. The dashed levels are MaxAge, greedy \
         and random on the same validation seeds (greedy's checked against the score each training recorded there).\n\n",
        c.folder.display(),
        TRAINING_SEEDS.len(),
        c.scenario,
        c.seeds,
        scoring_cadence(c),
        super::VALIDATION_EPISODES,
    );
    if !c.missing.is_empty() {
        let _ = write!(md, "Missing trainings: {}.\n\n", c.missing.join(", "));
    }
    if c.cases.is_empty() {
        return Ok(());
    }
    charts::draw_convergence(c, &figure_stem(folder, "convergence")?)?;
    md.push_str(
        "![convergence](figures/convergence.png)\n\n\
         | method | σ_e | trainings | reward rise on the validation seeds, first → last point (± s.e. over the trainings) | last actors' AoI (mean of the trainings ± their s.d.) | each training's | beats random | MaxAge | greedy | random |\n|---|---|---|---|---|---|---|---|---|---|\n",
    );
    for case in &c.cases {
        let each: Vec<String> = case
            .trainings
            .iter()
            .map(|t| format!("{:.2} (seed {})", mean_se(&t.per_seed).0, t.seed))
            .collect();
        let level = |f: fn(&super::Levels) -> &Vec<f64>| {
            c.levels_at(case.sigma_e)
                .map_or("—".to_owned(), |l| format!("{:.2}", mean_se(f(l)).0))
        };
        let _ = writeln!(
            md,
            "| {} | {} | {} | {} | {:.2} ± {:.2} | {} | {} | {} | {} | {} |",
            case.algorithm,
            case.sigma_e,
            case.trainings.len(),
            super::rise(case).map_or("—".to_owned(), |(d, se)| pm(d, se, 2)),
            mean_se(&case.per_seed).0,
            super::spread(case),
            each.join(", "),
            if c.beats_random(case) {
                "yes"
            } else {
                "**no**"
            },
            level(|l| &l.max_age),
            level(|l| &l.greedy),
            level(|l| &l.random),
        );
    }
    md.push_str(
        "\nA rise within two standard errors of zero is no learning trend: the curves are flat where the \
         trainings' first actors already score what their last do. The table's rows are in the claims table above \
         (`table`).\n\n",
    );
    Ok(())
}
