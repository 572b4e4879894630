//! The claims of section V's sweeps, as data: what each compares and what the paper says.
//! The calibration scores [`calibration_claims`] (those a classical scheduler can test); the
//! report checks [`sweep_claims`] and, beside them, what the paper says of its methods
//! ([`super::methods`]).

use serde_json::{Value, json};

use super::check::{Point, Test};
use super::{Claim, Source};
use crate::figures::USER_COUNTS;
use crate::paper_numbers::{
    SUBCHANNELS_CHANGE, UAV_POWER_CHANGE, UAV_POWER_OVERALL, USER_POWER_CHANGE, USER_POWER_OVERALL,
};

const UAV_CPU: &str = "world.uavs.cpu.cycles_per_slot";
const HAP_CPU: &str = "world.hap.cpu.cycles_per_slot";
const SIZE: &str = "world.tasks.size_bits";
const USER_POWER: &str = "world.users.max_power_w";
const UAV_POWER: &str = "world.hap.backhaul.max_power_w";
const SUBCHANNELS: &str = "world.radio.subchannels";

/// The user count of the claims the paper makes for one network (its largest).
pub const CLAIM_USERS: u32 = 40;

/// A line of one of the paper's per-user-count figures: its id, what changes, the axis, its
/// two ends, the paper's changes.
struct Family {
    id: &'static str,
    what: &'static str,
    axis: &'static str,
    ends: [f64; 2],
    paper: &'static [f64; 4],
    overall: Option<f64>,
}

const FAMILIES: [Family; 3] = [
    Family {
        id: "up",
        what: "users' power 0.1 → 0.2 W",
        axis: USER_POWER,
        ends: [0.1, 0.2],
        paper: &USER_POWER_CHANGE,
        overall: Some(USER_POWER_OVERALL),
    },
    Family {
        id: "bp",
        what: "UAVs' power 0.1 → 0.5 W (ntnsim's range)",
        axis: UAV_POWER,
        ends: [0.1, 0.5],
        paper: &UAV_POWER_CHANGE,
        overall: Some(UAV_POWER_OVERALL),
    },
    Family {
        id: "n",
        what: "subchannels 2 → 16 (ntnsim's range)",
        axis: SUBCHANNELS,
        ends: [2.0, 16.0],
        paper: &SUBCHANNELS_CHANGE,
        overall: None,
    },
];

impl Family {
    fn value(&self, x: f64) -> Value {
        if self.axis == SUBCHANNELS {
            json!(x as u64)
        } else {
            json!(x)
        }
    }

    fn line(&self, users: u32) -> (Point, Point) {
        let at = |x: f64| Point::at(users, &[(self.axis, self.value(x))]);
        (at(self.ends[0]), at(self.ends[1]))
    }
}

fn pct(x: f64) -> String {
    format!("{}{:.2} %", if x < 0.0 { "−" } else { "+" }, x.abs())
}

pub(super) fn claim(id: &str, text: String, paper: &str, source: Source, test: Test) -> Claim {
    Claim {
        id: id.to_owned(),
        text,
        paper: paper.to_owned(),
        source,
        test,
    }
}

pub(super) fn change(from: Point, to: Point, falls: bool) -> Test {
    Test::Change {
        from,
        to,
        falls,
        paper: None,
    }
}

fn per_user_claims(f: &Family) -> Vec<Claim> {
    USER_COUNTS
        .iter()
        .zip(f.paper)
        .map(|(&u, &p)| {
            let (from, to) = f.line(u);
            let test = Test::Change {
                from,
                to,
                falls: true,
                paper: Some(p),
            };
            let text = format!("{}: AoI change, {u} users", f.what);
            claim(
                &format!("{}{u}", f.id),
                text,
                &pct(p),
                Source::Results,
                test,
            )
        })
        .collect()
}

pub(super) fn size(bits: u64, fixed: bool) -> Point {
    let mut set = vec![(SIZE, json!(bits))];
    if fixed {
        set.push(("world.mode", json!("Fixed")));
    }
    Point::at(CLAIM_USERS, &set)
}

/// The computing, task and CSI trends the paper states without a number (MaxAge, 40 users).
fn trend_claims() -> Vec<Claim> {
    let u = CLAIM_USERS;
    let cpu = |path: &'static str, x: f64| Point::at(u, &[(path, json!(x))]);
    vec![
        claim(
            "uav",
            "UAV CPU 0.5 → 3·10⁹ cycles: AoI falls".into(),
            "falls",
            Source::Results,
            change(cpu(UAV_CPU, 0.5e9), cpu(UAV_CPU, 3e9), true),
        ),
        claim(
            "hap",
            "HAP CPU 2 → 10·10⁹ cycles: AoI falls".into(),
            "falls",
            Source::Results,
            change(cpu(HAP_CPU, 2e9), cpu(HAP_CPU, 10e9), true),
        ),
        claim(
            "cpu",
            "the HAP's CPU matters more than the UAVs' (each doubled from Table tabpar's: HAP ×2 lowers the AoI, and more than UAV ×2)".into(),
            "HAP's larger",
            Source::Results,
            Test::LargerFall {
                base: Point::at(u, &[]),
                small: cpu(UAV_CPU, 2e9),
                large: cpu(HAP_CPU, 10e9),
                labels: ["UAV ×2", "HAP ×2"],
            },
        ),
        claim(
            "size",
            "AoI grows with the task size 10⁵ → 10⁶ bits (Elastic)".into(),
            "grows",
            Source::Results,
            change(size(100_000, false), size(1_000_000, false), false),
        ),
        claim(
            "csi",
            "AoI grows with the CSI uncertainty 0 → 20 %".into(),
            "grows",
            Source::Results,
            change(
                Point::at(u, &[]),
                Point::at(u, &[("world.csi.sigma_e", json!(0.2))]),
                false,
            ),
        ),
        claim(
            "b2fails",
            "Baseline 2 sends no 8·10⁵- or 10⁶-bit task".into(),
            "none sent",
            Source::Results,
            Test::Fails(vec![size(800_000, true), size(1_000_000, true)]),
        ),
        claim(
            "halves",
            "task scheduling roughly halves the AoI of 10⁵-bit tasks (Elastic/Fixed)".into(),
            "≈ 0.5",
            Source::Results,
            Test::Ratio {
                num: size(100_000, false),
                den: size(100_000, true),
                target: 0.5,
                tolerance: 0.1,
            },
        ),
        claim(
            "b2worse",
            "Baseline 2 is the worse the larger the task (Fixed/Elastic, 10⁵ → 10⁶ bits)".into(),
            "grows",
            Source::Results,
            Test::RatioGrows {
                small: (size(100_000, false), size(100_000, true)),
                large: (size(1_000_000, false), size(1_000_000, true)),
            },
        ),
    ]
}

/// The claims the calibration scores: those MaxAge can test in any setup.
pub fn calibration_claims() -> Vec<Claim> {
    let mut all: Vec<Claim> = FAMILIES.iter().flat_map(per_user_claims).collect();
    all.extend(trend_claims());
    all
}

/// Section V's sweeps: every row of the paper's parameter sweeps that names no method (the
/// calibration's claims, the overall changes and the gains that grow with the users, the
/// subchannels against computing). The paper made them with MADDPG; [`crate::by_method`]
/// plays them so.
pub fn sweep_claims() -> Vec<Claim> {
    let mut all = calibration_claims();
    all.extend(family_summaries());
    all.push(subchannels_against_computing());
    all
}

/// The overall changes and the gains that grow with the users.
fn family_summaries() -> Vec<Claim> {
    let mut all = Vec::new();
    for f in &FAMILIES {
        if let Some(p) = f.overall {
            let lines = USER_COUNTS.iter().map(|&u| f.line(u)).collect();
            all.push(claim(
                &format!("{}_all", f.id),
                format!("{}: AoI change, overall (the mean of the four)", f.what),
                &pct(p),
                Source::Results,
                Test::MeanChange { lines, paper: p },
            ));
        }
        let (small, large) = (f.line(USER_COUNTS[0]), f.line(CLAIM_USERS));
        all.push(claim(
            &format!("{}_users", f.id),
            format!(
                "{}: the gain at 40 users larger than at 10 ({} vs {})",
                f.what,
                pct(f.paper[3]),
                pct(f.paper[0])
            ),
            "grows with users",
            Source::Results,
            Test::FallsFurther { small, large },
        ));
    }
    all
}

/// Subchannels against computing (the claims policy, 40 users).
fn subchannels_against_computing() -> Claim {
    let u = CLAIM_USERS;
    let subchannels = Point::at(u, &[(SUBCHANNELS, json!(16))]);
    claim(
        "n_vs_cpu",
        "subchannels matter less than computing: N = 16 leaves the AoI above the UAVs' CPU doubled"
            .into(),
        "less than CPU",
        Source::Results,
        change(Point::at(u, &[(UAV_CPU, json!(2e9))]), subchannels, false),
    )
}
