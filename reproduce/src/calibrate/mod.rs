//! `ntnsim reproduce --calibrate`: which reading of what the paper leaves open reproduces the
//! most of its section V. Every candidate setup (the area's side, whether a UAV computes its
//! buffer, `B_n = B/N` or a fixed `B_n`) plays every claim's points with MaxAge on the same
//! paired seeds, and is scored by the report's rules ([`crate::claims`]): one point a claim
//! whose sign agrees, one more where the paper's number is inside our 95 % interval. The
//! candidate best on the **selection set** ([`SELECTION_FINDINGS`]: the radio findings, whose
//! numbers the area sets) is **the** reproduction setup; every other claim is the **held-out
//! test set**, scored and reported but never used to choose. A seed bootstrap of the
//! selection scores gives the **plateau**: every candidate the choice cannot tell from the
//! chosen one. One-at-a-time variations around it (slot length, horizon, UAV altitude,
//! path-loss constant, the CSI outage level) are its sensitivity rows.
//!
//! The calibration's seeds (master seed [`CALIBRATION_MASTER`]) are not the report's
//! ([`crate::figures::REPORT_MASTER`]): the setup is selected on one set of seeds and reported
//! on another.

pub mod table;

use serde_json::{Value, json};

use ntnsim_experiment::progress::Progress;
use ntnsim_experiment::scenario::Scenario;

use crate::ReproduceError;
use crate::claims::check::{Outcome, evaluate};
use crate::claims::findings::finding_of;
use crate::claims::list::calibration_claims;
use crate::claims::play::{Plan, Played, outcomes};
use crate::claims::{Claim, Verdict};
use crate::figures::PAPER_SCENARIO;
use crate::results::RunStats;
use ntnsim_engine::RandomStreams;
use rand::RngExt;

/// The master seed of the calibration's runs (the report's is
/// [`crate::figures::REPORT_MASTER`], the trainings' the paper scenario's, 1).
pub const CALIBRATION_MASTER: u64 = 2;

/// The areas' sides the grid tries, km (2: MODEL.md's; 200: the paper's text).
pub const AREAS_KM: [f64; 9] = [2.0, 5.0, 10.0, 15.0, 20.0, 30.0, 50.0, 100.0, 200.0];

/// The fixed subchannel bandwidth tried, Hz: the paper's `B/N` at its N = 8.
pub const FIXED_BN_HZ: f64 = 1.25e6;

/// One reading of what the paper leaves open.
#[derive(Debug, Clone, PartialEq)]
pub struct Candidate {
    /// The area's side, km (the HAP above its centre).
    pub area_km: f64,
    /// `world.uavs.compute_buffered`: whether a UAV computes bits it holds from earlier slots.
    pub compute_buffered: bool,
    /// Whether `B_n` stays 1.25 MHz at every N (else `B/N`).
    pub fixed_bn: bool,
    /// A sensitivity row's one further setting: its path, value and label.
    pub extra: Option<(&'static str, Value, &'static str)>,
}

impl Candidate {
    /// How the tables name it.
    pub fn label(&self) -> String {
        let mut s = format!(
            "{} km, {}, B_n {}",
            self.area_km,
            if self.compute_buffered {
                "buffer computed"
            } else {
                "buffer forwarded"
            },
            if self.fixed_bn { "fixed" } else { "B/N" }
        );
        if let Some((_, _, label)) = &self.extra {
            s.push_str(", ");
            s.push_str(label);
        }
        s
    }

    /// Its settings over the paper scenario.
    pub fn overrides(&self) -> Vec<(&'static str, Value)> {
        let side_m = self.area_km * 1000.0;
        let mut set = vec![
            ("world.area.width_m", json!(side_m)),
            ("world.area.height_m", json!(side_m)),
            (
                "world.hap.position_m",
                json!([side_m / 2.0, side_m / 2.0, 20000.0]),
            ),
            ("world.uavs.compute_buffered", json!(self.compute_buffered)),
        ];
        if self.fixed_bn {
            set.push((
                "world.radio.subchannel_bandwidth",
                json!({ "Fixed": FIXED_BN_HZ }),
            ));
        }
        if let Some((path, value, _)) = &self.extra {
            set.push((path, value.clone()));
        }
        set
    }
}

/// The grid: every area × buffer rule × `B_n` rule.
pub fn grid(quick: bool) -> Vec<Candidate> {
    let areas: &[f64] = if quick { &[2.0, 200.0] } else { &AREAS_KM };
    let mut all = Vec::new();
    for &area_km in areas {
        for compute_buffered in [false, true] {
            for fixed_bn in [false, true] {
                all.push(Candidate {
                    area_km,
                    compute_buffered,
                    fixed_bn,
                    extra: None,
                });
            }
        }
    }
    all
}

/// The sensitivity rows: `chosen` with one further choice changed at a time.
pub fn variations(chosen: &Candidate, quick: bool) -> Vec<Candidate> {
    let extras: Vec<(&'static str, Value, &'static str)> = vec![
        ("world.slot_s", json!(0.5), "slot 0.5 s"),
        ("world.slot_s", json!(2.0), "slot 2 s"),
        ("world.horizon_slots", json!(100), "horizon 100 slots"),
        ("world.horizon_slots", json!(400), "horizon 400 slots"),
        (
            "world.uavs.initial_altitude_m",
            json!(100.0),
            "UAVs start at 100 m",
        ),
        (
            "world.uavs.initial_altitude_m",
            json!(500.0),
            "UAVs start at 500 m",
        ),
        (
            "world.channel.path_loss",
            json!({"FreeSpace": {"beta0": -50.0}}),
            "β₀ −50 dB",
        ),
        (
            "world.channel.path_loss",
            json!({"FreeSpace": {"beta0": -70.0}}),
            "β₀ −70 dB",
        ),
        (
            "world.csi.outage_probability",
            json!(0.01),
            "CSI outage 1 %",
        ),
        (
            "world.csi.outage_probability",
            json!(0.2),
            "CSI outage 20 %",
        ),
    ];
    let take = if quick { 1 } else { extras.len() };
    extras
        .into_iter()
        .take(take)
        .map(|extra| Candidate {
            extra: Some(extra),
            ..chosen.clone()
        })
        .collect()
}

/// How much to run: paired seeds per point, and the horizon (quick: 30 slots).
#[derive(Debug, Clone, Copy)]
pub struct CalibrationScale {
    /// Seeds per point.
    pub replications: u32,
    /// A shorter horizon, for tests.
    pub horizon_slots: Option<u64>,
    /// A two-area grid and one variation, for tests.
    pub quick: bool,
}

/// The findings the setup is chosen on (the selection set): the radio ones, whose numbers
/// the area — the link budget — sets directly. Every other claim is the held-out test set: a
/// setup fitted to the selection set is scored there on what it was not chosen for.
pub const SELECTION_FINDINGS: [&str; 3] = ["user_power", "uav_power", "subchannels"];

/// Whether `claim` is in the selection set.
pub fn selected(claim: &Claim) -> bool {
    finding_of(&claim.id).is_some_and(|f| SELECTION_FINDINGS.contains(&f.id))
}

/// Bootstrap replicates of the plateau.
pub const PLATEAU_REPLICATES: usize = 200;
/// A candidate is on the plateau when its selection score reaches the chosen one's in at
/// least this share of the replicates.
pub const PLATEAU_SHARE: f64 = 0.05;

/// The calibration: every candidate's outcome on every claim, the chosen one, its variations.
#[derive(Debug, Clone)]
pub struct Calibration {
    /// The claims scored.
    pub claims: Vec<Claim>,
    /// Every grid candidate with its outcomes (in `claims`' order).
    pub grid: Vec<(Candidate, Vec<Outcome>)>,
    /// The index in `grid` of the setup chosen (on the selection set).
    pub chosen: usize,
    /// Per grid candidate, the share of seed-bootstrap replicates in which its selection score
    /// reaches the chosen one's (the plateau: those at [`PLATEAU_SHARE`] or more).
    pub reach: Vec<f64>,
    /// The sensitivity rows.
    pub variations: Vec<(Candidate, Vec<Outcome>)>,
    /// The scale it ran at.
    pub scale: CalibrationScale,
}

/// A candidate's total score.
pub fn total(outcomes: &[Outcome]) -> u32 {
    outcomes.iter().map(Outcome::score).sum()
}

/// A candidate's score on the selection set (`selection`) or the test set.
pub fn part_score(claims: &[Claim], outcomes: &[Outcome], selection: bool) -> u32 {
    claims
        .iter()
        .zip(outcomes)
        .filter(|(c, _)| selected(c) == selection)
        .map(|(_, o)| o.score())
        .sum()
}

/// The best candidate on the selection set: the highest score there; then the most signs
/// agreeing there; then the fewest opposite; then the first in the grid's order (the
/// smaller area).
pub fn choose(claims: &[Claim], grid: &[(Candidate, Vec<Outcome>)]) -> usize {
    let key = |o: &[Outcome]| {
        let part = || {
            claims
                .iter()
                .zip(o)
                .filter(|(c, _)| selected(c))
                .map(|(_, o)| o)
        };
        let agree = part().filter(|o| o.verdict == Verdict::Agrees).count();
        let opposite = part().filter(|o| o.verdict == Verdict::Opposite).count();
        (part_score(claims, o, true), agree, usize::MAX - opposite)
    };
    let mut best = 0;
    for (i, (_, o)) in grid.iter().enumerate() {
        if key(o) > key(&grid[best].1) {
            best = i;
        }
    }
    best
}

/// Per candidate, the share of bootstrap replicates (the paired seeds resampled with
/// replacement, the same draw for every candidate) in which its selection score reaches the
/// chosen candidate's: how far the choice is inside its own noise.
pub fn reach(claims: &[Claim], played: &Played, chosen: usize) -> Vec<f64> {
    let seeds = played.points.first().map_or(0, |p| p.runs.len());
    let mut rng = RandomStreams::new(CALIBRATION_MASTER).stream("calibration-plateau");
    let mut hits = vec![0usize; played.index.len()];
    for _ in 0..PLATEAU_REPLICATES {
        let draw: Vec<usize> = (0..seeds).map(|_| rng.random_range(0..seeds)).collect();
        let score = |c: usize| -> u32 {
            claims
                .iter()
                .enumerate()
                .filter(|(_, k)| selected(k))
                .map(|(k, claim)| {
                    let runs: Vec<Vec<RunStats>> = played.index[c][k]
                        .iter()
                        .map(|&p| draw.iter().map(|&r| played.points[p].runs[r]).collect())
                        .collect();
                    let of: Vec<&[RunStats]> = runs.iter().map(Vec::as_slice).collect();
                    evaluate(&claim.test, &of).score()
                })
                .sum()
        };
        let best = score(chosen);
        for (c, hit) in hits.iter_mut().enumerate() {
            *hit += usize::from(c == chosen || score(c) >= best);
        }
    }
    hits.iter()
        .map(|&h| h as f64 / PLATEAU_REPLICATES as f64)
        .collect()
}

/// Every candidate's outcome on every claim, on the calibration's seeds.
pub fn score_candidates(
    candidates: &[Candidate],
    claims: &[Claim],
    scale: CalibrationScale,
    progress: &dyn Progress,
) -> Result<Played, ReproduceError> {
    let paper = Scenario::parse(PAPER_SCENARIO, "scenarios/paper.ron")?;
    let bases = candidates
        .iter()
        .map(|c| {
            c.overrides()
                .into_iter()
                .try_fold(paper.clone(), |s, (path, value)| {
                    s.with_override(path, value)
                })
        })
        .collect::<Result<Vec<Scenario>, _>>()?;
    let plan = Plan {
        replications: scale.replications,
        master: CALIBRATION_MASTER,
        horizon_slots: scale.horizon_slots,
        claims_policy: ntnsim_experiment::scenario::PolicySpec::built_in(
            crate::claims::CLAIMS_POLICY,
        ),
    };
    outcomes(&bases, claims, &plan, progress)
}

/// The whole calibration: the grid, the choice, its plateau, the variations around it.
pub fn calibrate(
    scale: CalibrationScale,
    progress: &dyn Progress,
) -> Result<Calibration, ReproduceError> {
    let claims = calibration_claims();
    let candidates = grid(scale.quick);
    let played = score_candidates(&candidates, &claims, scale, progress)?;
    let grid: Vec<(Candidate, Vec<Outcome>)> = candidates
        .into_iter()
        .zip(played.outcomes.iter().cloned())
        .collect();
    let chosen = choose(&claims, &grid);
    let reach = reach(&claims, &played, chosen);
    let around = variations(&grid[chosen].0, scale.quick);
    let outcomes = score_candidates(&around, &claims, scale, progress)?.outcomes;
    Ok(Calibration {
        claims,
        grid,
        chosen,
        reach,
        variations: around.into_iter().zip(outcomes).collect(),
        scale,
    })
}
