//! Why the reproduction differs from the paper where it does: what limits the AoI in each
//! setup (one resource changed at a time, [`levers`]) and one paragraph per kind of
//! disagreement, each made of measurements — the runs, or the model's formulas at the setup's
//! geometry — so that it stays true when the numbers change. A conclusion is drawn only when
//! its condition holds in the numbers.

use std::fmt::Write as _;

use serde_json::json;

use ntnsim_models::geometry::Aerial;

use crate::claims::check::{Outcome, Point, Test};
use crate::claims::list::CLAIM_USERS;
use crate::claims::{Claim, Source, Verdict};
use crate::figures::{SETUPS, Setup};
use crate::results::{Cell, Results, change_percent, completed_percent, mean_interval, pm};

/// What the limits table changes, one resource at a time, from Table `tabpar`'s value (MaxAge,
/// 40 users); the last is the model setup's users'-power claim with a UAV that computes its
/// buffer.
pub fn levers() -> Vec<Claim> {
    let u = CLAIM_USERS;
    let one = |id: &str,
               text: &str,
               path: &'static str,
               from: serde_json::Value,
               to: serde_json::Value| Claim {
        id: id.to_owned(),
        text: text.to_owned(),
        paper: String::new(),
        source: Source::Results,
        test: Test::Change {
            from: Point::at(u, &[(path, from)]),
            to: Point::at(u, &[(path, to)]),
            falls: true,
            paper: None,
        },
    };
    let buffered = ("world.uavs.compute_buffered", json!(true));
    vec![
        one(
            "l_uav",
            "UAV CPU ×2",
            "world.uavs.cpu.cycles_per_slot",
            json!(1e9),
            json!(2e9),
        ),
        one(
            "l_hap",
            "HAP CPU ×2",
            "world.hap.cpu.cycles_per_slot",
            json!(5e9),
            json!(10e9),
        ),
        one(
            "l_up",
            "users' power ×2",
            "world.users.max_power_w",
            json!(0.1),
            json!(0.2),
        ),
        one(
            "l_bp",
            "UAVs' power ×5",
            "world.hap.backhaul.max_power_w",
            json!(0.1),
            json!(0.5),
        ),
        one(
            "l_n",
            "subchannels ×2",
            "world.radio.subchannels",
            json!(8),
            json!(16),
        ),
        one(
            "l_csi",
            "CSI error 0 → 20 %",
            "world.csi.sigma_e",
            json!(0.0),
            json!(0.2),
        ),
        Claim {
            id: "l_up_buffered".into(),
            text: "users' power ×2, a UAV computing its buffer".into(),
            paper: String::new(),
            source: Source::Results,
            test: Test::Change {
                from: Point::at(
                    u,
                    &[("world.users.max_power_w", json!(0.1)), buffered.clone()],
                ),
                to: Point::at(u, &[("world.users.max_power_w", json!(0.2)), buffered]),
                falls: true,
                paper: None,
            },
        },
    ]
}

/// The claims and levers with their outcomes, by setup.
pub struct Checked<'a> {
    /// The claims, then the levers.
    pub claims: &'a [Claim],
    /// `outcomes[setup][claim]`, setups in [`SETUPS`] order.
    pub outcomes: &'a [Vec<Outcome>],
}

impl Checked<'_> {
    /// The outcome of claim `id` in `setup`.
    pub fn get(&self, setup: Setup, id: &str) -> Option<&Outcome> {
        let s = SETUPS.iter().position(|&x| x == setup)?;
        let k = self.claims.iter().position(|c| c.id == id)?;
        self.outcomes.get(s)?.get(k)
    }

    fn text(&self, setup: Setup, id: &str) -> String {
        self.get(setup, id)
            .map_or("—".to_owned(), |o| o.text.clone())
    }

    /// The outcome's number alone: its text up to the aggregates that follow a `;`.
    fn number(&self, setup: Setup, id: &str) -> String {
        let text = self.text(setup, id);
        text.split_once("; ")
            .map_or(text.clone(), |(n, _)| n.to_owned())
    }

    fn is(&self, setup: Setup, id: &str, v: Verdict) -> bool {
        self.get(setup, id).is_some_and(|o| o.verdict == v)
    }
}

/// The limits table: each lever's change in each setup, and the tasks completed.
fn limits(c: &Checked<'_>, r: &Results, md: &mut String) {
    md.push_str(
        "## What limits the AoI in each setup\n\nThe AoI change when one resource grows from Table \
         `tabpar`'s value, everything else at the setup's (MaxAge, 40 users), and the share of the \
         generated tasks that complete within the horizon. A resource that does not bound the AoI \
         cannot show the paper's trend, whatever the physics of its formula.\n\n| setup | tasks completed |",
    );
    let all = levers();
    for l in &all {
        let _ = write!(md, " {} |", l.text);
    }
    let _ = write!(md, "\n|---|---|{}\n", "---|".repeat(all.len()));
    for setup in SETUPS {
        let base = Cell::new("user_power", setup, CLAIM_USERS, "max_age");
        let done = r.cell(&base, 0.2).map_or("—".to_owned(), |runs| {
            format!("{:.1} %", completed_percent(runs))
        });
        let _ = write!(md, "| {} | {done} |", setup.name());
        for l in &all {
            let _ = write!(md, " {} |", c.text(setup, &l.id));
        }
        md.push('\n');
    }
    md.push('\n');
}

/// A UAV at a corner of the setup's area and the HAP above its centre, by `(rateU2U)`.
fn backhaul(setup: Setup) -> Option<(f64, f64, f64, f64)> {
    let s = setup.scenario().ok()?;
    let w = &s.world;
    let [x, y, z] = w.hap.position_m;
    let uav = Aerial::new(0.0, 0.0, w.uavs.initial_altitude_m);
    let hap = Aerial::new(x, y, z);
    let d_km = (x * x + y * y + (z - w.uavs.initial_altitude_m).powi(2)).sqrt() / 1e3;
    let rate = |p: f64| w.hap.backhaul.rate_bps(p, &uav, &hap) / 1e6;
    let hap_mbit = w.hap.cpu.cycles_per_slot / w.hap.cpu.cycles_per_bit / 1e6;
    Some((d_km, rate(0.1), rate(0.5), hap_mbit))
}

/// The paired change of `policy`'s AoI in `figure` of the reproduction setup (40 users) from
/// `x0` to `x1`, as the report prints it, and whether it is a rise beyond two standard errors.
fn figure_change(
    r: &Results,
    figure: &'static str,
    policy: &str,
    x0: f64,
    x1: f64,
) -> (String, bool) {
    let at = Cell::new(figure, Setup::Calibrated, CLAIM_USERS, policy);
    match (r.cell(&at, x0), r.cell(&at, x1)) {
        (Some(a), Some(b)) => {
            let (d, se) = change_percent(a, b);
            (pm(d, se, 2), Verdict::of(d, se, false) == Verdict::Agrees)
        }
        _ => ("—".to_owned(), false),
    }
}

/// Where more computing does not lower the AoI in the reproduction setup: the numbers, and
/// whether the policy that paces its uploads to the CPUs sees the same.
fn computing_paragraph(c: &Checked<'_>, r: &Results, md: &mut String) {
    let cal = Setup::Calibrated;
    if c.is(cal, "uav", Verdict::Opposite) || c.is(cal, "hap", Verdict::Opposite) {
        let done = |x: f64| {
            r.cell(&Cell::new("uav_cpu", cal, CLAIM_USERS, "max_age"), x)
                .map_or("—".to_owned(), |runs| {
                    format!("{:.1} %", completed_percent(runs))
                })
        };
        let uav = figure_change(r, "uav_cpu", "optimiser", 0.5e9, 3e9);
        let hap = figure_change(r, "hap_cpu", "optimiser", 2e9, 10e9);
        let both_rise = uav.1 && hap.1;
        let _ = writeln!(
            md,
            "- **In the reproduction setup more computing does not lower MaxAge's AoI.** The uplink binds there (doubling \
             the users' power moves the AoI {}, the UAVs' CPU {}), and more CPU raised it: UAV CPU 0.5 → 3·10⁹ {}, HAP CPU \
             2 → 10·10⁹ {}, while the tasks completed stay {} → {}. MaxAge plays the shared plan, which sends whatever it \
             can whatever the CPUs can take; ntnsim's AoI of a delivered task is its age `t − F` (MODEL.md, `(aooi)`), and \
             a faster CPU hands a user its next task sooner, which then waits in the congested uplink (our reading of the \
             mechanism; the change and the completions are what is measured). {} the optimiser, which paces each slot's \
             uploads to what the CPUs can take, moves the AoI {} (UAV CPU 0.5 → 3·10⁹) and {} (HAP CPU 2 → 10·10⁹) on the \
             same seeds (the figures' 40-user points){} MODEL.md's 2 km area, where computing binds: UAV CPU {}, HAP CPU \
             {} (MaxAge).",
            c.text(cal, "l_up"),
            c.text(cal, "l_uav"),
            c.text(cal, "uav"),
            c.text(cal, "hap"),
            done(0.5e9),
            done(3e9),
            if both_rise {
                "Not the plan's alone:"
            } else {
                "The plan's, not the model's:"
            },
            uav.0,
            hap.0,
            if both_rise {
                ", so in this setup faster computing raises the AoI under a policy that decides the allocation too."
            } else {
                "."
            },
            c.text(Setup::Model, "uav"),
            c.text(Setup::Model, "hap"),
        );
    }
}

/// The section: the limits table, then the measured reasons.
pub fn section(c: &Checked<'_>, r: &Results, md: &mut String) {
    limits(c, r, md);
    md.push_str("## Why the numbers differ\n\nEach paragraph is measured: by the runs above, or by the model's formulas at the setup's parameters.\n\n");
    let cal = Setup::Calibrated;
    computing_paragraph(c, r, md);
    if let Some((d, lo, hi, hap)) = backhaul(cal) {
        let _ = writeln!(
            md,
            "- **The backhaul is not a bottleneck at the paper's powers, in any setup.** By `(rateU2U)` a UAV at a \
             corner of the reproduction area, {d:.1} km from the HAP, sends {lo:.1} Mbit/s at 0.1 W and {hi:.1} Mbit/s \
             at 0.5 W; the HAP computes {hap:.0} Mbit a slot and a user's uplink carries far less. UAVs' power ×5 moves \
             the AoI {} (calibrated), {} (model), {} (literal).",
            c.text(cal, "l_bp"),
            c.text(Setup::Model, "l_bp"),
            c.text(Setup::Literal, "l_bp"),
        );
    }
    let _ = writeln!(
        md,
        "- **Baseline 1 against the policies that allocate power.** MaxAge, greedy and the generalist send at full \
         power (Baseline 1 is themselves). Against its own Baseline 1, in the reproduction setup: the optimiser {}, \
         MADDPG {}, P2P-VFRL {}; in the model setup the optimiser {}, MADDPG {}. The abstract's \"marginal\": {}.",
        c.number(cal, "b1_optimiser"),
        c.number(cal, "b1_maddpg"),
        c.number(cal, "b1_p2pvfrl"),
        c.number(Setup::Model, "b1_optimiser"),
        c.number(Setup::Model, "b1_maddpg"),
        c.number(cal, "b1_marginal"),
    );
    let _ = writeln!(
        md,
        "- **Baseline 2 fails only where a task no longer fits a slot's uplink.** Of its 8·10⁵- and 10⁶-bit tasks \
         Fixed completes: {} (calibrated), {} (model), {} (literal); the paper says none. Elastic/Fixed at 10⁵ bits: \
         {} (calibrated), {} (model), {} (literal).",
        c.text(cal, "b2fails").replace(" of tasks completed", ""),
        c.text(Setup::Model, "b2fails")
            .replace(" of tasks completed", ""),
        c.text(Setup::Literal, "b2fails")
            .replace(" of tasks completed", ""),
        c.text(cal, "halves"),
        c.text(Setup::Model, "halves"),
        c.text(Setup::Literal, "halves"),
    );
    let _ = writeln!(
        md,
        "- **The paper's default task cannot be sent by its own Baseline 2.** Table `tabpar` sets α = 10 Mbit for \
         every figure, yet the task-size figure has Baseline 2 fail from 0.8 Mbit, a twelfth of it: at the default size \
         a task fitting no slot's uplink would leave Baseline 2 with nothing sent in every other figure. The paper \
         compares Baseline 2 in the task-size figure only, and so does this report; at 10 Mbit its Fixed rows would \
         test the uplink, not the scheduling.",
    );
    let model = Setup::Model;
    if c.is(model, "l_up", Verdict::Opposite) {
        let removed = !c.is(model, "l_up_buffered", Verdict::Opposite);
        let _ = writeln!(
            md,
            "- **In MODEL.md's 2 km area a stronger uplink raises the AoI.** Users' power ×2 moves it {} there, and {} \
             when a UAV also computes the bits it holds from earlier slots (`compute_buffered: true`){}",
            c.text(model, "l_up"),
            c.text(model, "l_up_buffered"),
            if removed {
                ": in paper mode a UAV never computes its buffer, so a faster uplink moves more bits onto the \
                 slower HAP path."
            } else {
                "."
            }
        );
    }
    learned_paragraph(r, md);
}

/// The paper's methods and the ES policy against MaxAge at the table's values, 40 users.
fn learned_paragraph(r: &Results, md: &mut String) {
    let level = |policy: &str| {
        r.cell(
            &Cell::new("user_power", Setup::Calibrated, CLAIM_USERS, policy),
            0.2,
        )
        .map(|runs| mean_interval(runs).0)
    };
    let Some(max_age) = level("max_age") else {
        return;
    };
    let mut parts = Vec::new();
    for p in ["optimiser", "maddpg", "p2p-vfrl", "generalist", "greedy"] {
        if let Some(a) = level(p) {
            let d = 100.0 * (a - max_age) / max_age;
            let sign = if d < 0.0 { "−" } else { "+" };
            parts.push(format!("{p} {a:.2} ({sign}{:.1} %)", d.abs()));
        }
    }
    let _ = writeln!(
        md,
        "- **The allocating policies and the learned methods against MaxAge.** At Table `tabpar`'s values in the \
         reproduction setup (40 users) MaxAge's mean slot AoI is {max_age:.2}; {}. One training serves every \
         point; across all of them (every figure, x and user count of the setup, Elastic) each policy's AoI \
         against MaxAge's at the same point: {}.\n",
        parts.join(", "),
        ["optimiser", "maddpg", "p2p-vfrl"]
            .iter()
            .filter_map(|p| spread_against_max_age(r, p))
            .collect::<Vec<_>>()
            .join("; ")
    );
}

/// The lowest, median and highest relative difference of `policy` from MaxAge over every
/// Elastic point of the reproduction setup, and where the highest is.
fn spread_against_max_age(r: &Results, policy: &str) -> Option<String> {
    let mut diffs: Vec<(f64, String)> = Vec::new();
    for figure in crate::figures::figures() {
        for u in crate::figures::USER_COUNTS {
            let at = Cell::new(figure.id, Setup::Calibrated, u, policy);
            let reference = Cell::new(figure.id, Setup::Calibrated, u, "max_age");
            for x in r.xs(&at) {
                let (Some(a), Some(m)) = (r.cell(&at, x), r.cell(&reference, x)) else {
                    continue;
                };
                let (a, m) = (mean_interval(a).0, mean_interval(m).0);
                let place = format!("{} = {}, {u} users", figure.id, crate::results::fmt_x(x));
                diffs.push((100.0 * (a - m) / m, place));
            }
        }
    }
    diffs.sort_by(|a, b| a.0.total_cmp(&b.0));
    let (lo, mid, hi) = (diffs.first()?, &diffs[diffs.len() / 2], diffs.last()?);
    let pct = |d: f64| format!("{}{:.1} %", if d < 0.0 { "−" } else { "+" }, d.abs());
    Some(format!(
        "{policy} from {} to {} (median {}, {} points; the highest at {})",
        pct(lo.0),
        pct(hi.0),
        pct(mid.0),
        diffs.len(),
        hi.1
    ))
}
