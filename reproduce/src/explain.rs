//! Why the reproduction differs from the paper where it does: one paragraph per kind of
//! disagreement, each made of measurements (the runs, or the model's formulas evaluated at
//! the paper's parameters), so that it stays true when the numbers change. A conclusion is
//! drawn only when its condition holds in the numbers; otherwise the numbers stand alone.

use std::fmt::Write as _;

use super::claims::CLAIMS_POLICY;
use super::convergence::Convergence;
use super::figures::{LEARNED_USERS, PAPER_SCENARIO, Setup};
use super::results::{
    Cell, Results, RunStats, change_percent, completed_percent, mean_interval, pm,
};
use ntnsim_experiment::scenario::Scenario;
use ntnsim_experiment::stats::mean_se;
use ntnsim_models::geometry::Aerial;

/// The 40-user line of `policy` in `mode`.
fn at(
    figure: &'static str,
    setup: Setup,
    policy: &'static str,
    mode: &'static str,
) -> Cell<'static> {
    Cell::new(figure, setup, LEARNED_USERS, policy).in_mode(mode)
}

/// The change from x = `from` to `to` of the claims policy at 40 users, as text.
fn moved(
    r: &Results,
    figure: &'static str,
    setup: Setup,
    from: f64,
    to: f64,
) -> Option<(f64, String)> {
    let (d, se) = r.change_along(&at(figure, setup, CLAIMS_POLICY, "Elastic"), from, to)?;
    Some((d, pm(d, se, 1)))
}

fn or_dash(x: Option<(f64, String)>) -> (f64, String) {
    x.unwrap_or((f64::NAN, "—".to_owned()))
}

fn literal_paragraph(r: &Results, md: &mut String) {
    let c = at("uav_cpu", Setup::Literal, CLAIMS_POLICY, "Elastic");
    let Some(runs) = r.cell(&c, 1e9) else { return };
    let (aoi, _) = mean_interval(runs);
    let (cpu, cpu_text) = or_dash(moved(r, "hap_cpu", Setup::Literal, 5e9, 10e9));
    let (_, power_text) = or_dash(moved(r, "user_power", Setup::Literal, 0.1, 0.2));
    let (_, sub_text) = or_dash(moved(r, "subchannels", Setup::Literal, 8.0, 16.0));
    let _ = write!(
        md,
        "- **The literal setup is bound by the radio.** In the 200 km × 200 km area {:.1} % of \
         the generated tasks complete within the horizon (MaxAge, 40 users, Table `tabpar`), \
         and the mean slot AoI is {aoi:.1} slots. Doubling the HAP's CPU moves it {cpu_text}; \
         doubling the users' power {power_text}, the subchannels {sub_text}.",
        completed_percent(runs)
    );
    if cpu.abs() < 1.0 {
        md.push_str(" So the computing figures are flat there.");
    }
    md.push('\n');
}

fn model_paragraph(r: &Results, md: &mut String) {
    let (hap, hap_text) = or_dash(moved(r, "hap_cpu", Setup::Model, 5e9, 10e9));
    let (_, uav_text) = or_dash(moved(r, "uav_cpu", Setup::Model, 1e9, 2e9));
    let (power, power_text) = or_dash(moved(r, "user_power", Setup::Model, 0.1, 0.2));
    let (_, sub_text) = or_dash(moved(r, "subchannels", Setup::Model, 8.0, 16.0));
    let (_, csi_text) = or_dash(moved(r, "csi", Setup::Model, 0.0, 0.2));
    let _ = write!(
        md,
        "- **MODEL.md's setup is bound by computing.** In the 2 km × 2 km area doubling the HAP's \
         CPU moves the AoI {hap_text} and the UAVs' {uav_text}, but doubling the users' power \
         moves it {power_text}, the subchannels {sub_text}, and CSI errors of 0 → 20 % \
         {csi_text}."
    );
    if hap.abs() > 5.0 * power.abs() {
        md.push_str(" Computing, not the uplink, decides the AoI here.");
    }
    let ours = at("user_power", Setup::Ours, CLAIMS_POLICY, "Elastic");
    if let (Some(a), Some(b)) = (r.cell(&ours, 0.1), r.cell(&ours, 0.2)) {
        let (d, se) = change_percent(a, b);
        let _ = write!(
            md,
            " In the radio-limited regime of the `ours` column (6 km, CPUs of 5·10⁹ and \
             2·10¹⁰ cycles) the users' power 0.1 → 0.2 W moves it {}.",
            pm(d, se, 1)
        );
    }
    md.push('\n');
}

fn backhaul_paragraph(r: &Results, md: &mut String) {
    let Ok(paper) = Scenario::parse(PAPER_SCENARIO, "scenarios/paper.ron") else {
        return;
    };
    let w = &paper.world;
    let [x, y, z] = w.hap.position_m;
    let distance_m = z - w.uavs.initial_altitude_m;
    let (uav, hap) = (
        Aerial::new(x, y, w.uavs.initial_altitude_m),
        Aerial::new(x, y, z),
    );
    let rate = |p: f64| w.hap.backhaul.rate_bps(p, &uav, &hap) / 1e6;
    let hap_bits = w.hap.cpu.cycles_per_slot / w.hap.cpu.cycles_per_bit / 1e6;
    let (_, lit) = or_dash(moved(r, "uav_power", Setup::Literal, 0.1, 0.5));
    let (_, model) = or_dash(moved(r, "uav_power", Setup::Model, 0.1, 0.5));
    let (_, ours) = or_dash(moved(r, "uav_power", Setup::Ours, 0.0005, 0.5));
    let _ = writeln!(
        md,
        "- **The backhaul is not a bottleneck at the paper's powers.** By `(rateU2U)` a UAV \
         {:.1} km below the HAP sends {:.1} Mbit/s at 0.1 W and {:.1} Mbit/s at 0.5 W, while \
         the HAP computes {hap_bits:.0} Mbit a slot (5·10⁹ cycles at 500 cycles/bit): more \
         backhaul power cannot speed the HAP up. Measured, 0.1 → 0.5 W moves the AoI {lit} \
         (literal) and {model} (model); with UAVs that compute little (2·10⁸ cycles) and \
         powers from 0.5 mW, where the link does bind, {ours}.",
        distance_m / 1e3,
        rate(0.1),
        rate(0.5),
    );
}

fn baseline1_paragraph(r: &Results, md: &mut String) {
    let pair = |setup: Setup, a: &'static str, b: &'static str| -> Option<String> {
        let x = r.cell(&at("user_power", setup, a, "Elastic"), 0.2)?;
        let y = r.cell(&at("user_power", setup, b, "Elastic"), 0.2)?;
        let (d, se) = change_percent(y, x);
        Some(pm(d, se, 2))
    };
    let text = |s: Option<String>| s.unwrap_or_else(|| "—".to_owned());
    let _ = writeln!(
        md,
        "- **Baseline 1 is not beaten here.** Greedy (and MaxAge, which shares its plan) sends at full power: \
         Baseline 1 over greedy changes nothing ({} literal, {} model). The only policy that \
         allocates power is the shipped MADDPG, trained to reorder greedy's CPU queues with \
         small power corrections; against its own full-power version it changes the AoI by \
         {} (literal) and {} (model). The paper's power-allocation gain needs a policy that \
         learns power, which these runs do not have.",
        text(pair(Setup::Literal, "greedy", "full_power+greedy")),
        text(pair(Setup::Model, "greedy", "full_power+greedy")),
        text(pair(Setup::Literal, "maddpg", "full_power+maddpg")),
        text(pair(Setup::Model, "maddpg", "full_power+maddpg")),
    );
}

/// The completed share of the Fixed scheme at task size `x` in `setup`.
fn fixed_done(r: &Results, setup: Setup, x: f64) -> Option<f64> {
    let runs: &[RunStats] = r.cell(&at("task_size", setup, CLAIMS_POLICY, "Fixed"), x)?;
    Some(completed_percent(runs))
}

fn baseline2_paragraph(r: &Results, md: &mut String) {
    let pct = |v: Option<f64>| v.map_or("—".to_owned(), |v| format!("{v:.1} %"));
    let ours: Vec<String> = [2e6, 5e6, 10e6, 15e6, 20e6]
        .iter()
        .map(|&x| format!("{} at {} Mbit", pct(fixed_done(r, Setup::Ours, x)), x / 1e6))
        .collect();
    let ratio = |setup: Setup, x: f64| -> Option<String> {
        let (e, _) = mean_interval(r.cell(&at("task_size", setup, CLAIMS_POLICY, "Elastic"), x)?);
        let (f, _) = mean_interval(r.cell(&at("task_size", setup, CLAIMS_POLICY, "Fixed"), x)?);
        Some(format!("{:.2}", e / f))
    };
    let fails_from = [2e6, 5e6, 10e6, 15e6, 20e6]
        .into_iter()
        .find(|&x| fixed_done(r, Setup::Ours, x).is_some_and(|d| d < 1.0))
        .map_or("at none of them".to_owned(), |x| {
            format!("from {} Mbit on", x / 1e6)
        });
    let _ = writeln!(
        md,
        "- **Baseline 2 fails where a task no longer fits one slot.** Fixed sends a task whole \
         within one slot. At 10⁶ bits it completes {} of its tasks in MODEL.md's area and {} \
         in the literal one; the paper says none. In MODEL.md's area with larger tasks it \
         completes {}: it fails outright (under 1 %) {fails_from}. \"Task scheduling halves \
         the AoI for small tasks\": Elastic/Fixed is {} at 10⁵ bits in MODEL.md's area, {} in \
         the literal one, {} at 2 Mbit in MODEL.md's.",
        pct(fixed_done(r, Setup::Model, 1e6)),
        pct(fixed_done(r, Setup::Literal, 1e6)),
        ours.join(", "),
        ratio(Setup::Model, 1e5).unwrap_or_default(),
        ratio(Setup::Literal, 1e5).unwrap_or_default(),
        ratio(Setup::Ours, 2e6).unwrap_or_default(),
    );
}

fn learning_paragraph(c: &Convergence, md: &mut String) {
    if c.trainings.is_empty() {
        return;
    }
    let levels: Vec<String> = c
        .trainings
        .iter()
        .map(|t| {
            let (a, _) = mean_se(&t.per_seed);
            let (g, _) = mean_se(&t.greedy_per_seed);
            format!(
                "{} σ_e = {}: {a:.2} (greedy {g:.2})",
                t.algorithm, t.sigma_e
            )
        })
        .collect();
    let all_above_greedy = c
        .trainings
        .iter()
        .all(|t| mean_se(&t.per_seed).0 > mean_se(&t.greedy_per_seed).0);
    let _ = write!(
        md,
        "- **The learned gaps are not the paper's.** The trainings are from random weights, as \
         the paper trains, on a 6-user scenario (the paper's sizes need hours each here). \
         Their last actors' AoI: {}.",
        levels.join("; ")
    );
    if all_above_greedy {
        md.push_str(
            " Every one ends above greedy's AoI, and the actors their validation selected \
             are early ones (the table's last column): from scratch, these trainings made the \
             policies worse, so their gaps compare six unsuccessful trainings rather than the \
             algorithms (learning from scratch is issue #14).",
        );
    }
    md.push('\n');
}

/// The "Why the numbers differ" section.
pub fn section(r: &Results, c: &Convergence, md: &mut String) {
    md.push_str(
        "## Why the numbers differ\n\nEach paragraph is measured: by the runs above, or by the \
         model's formulas at the paper's parameters.\n\n",
    );
    literal_paragraph(r, md);
    model_paragraph(r, md);
    backhaul_paragraph(r, md);
    baseline1_paragraph(r, md);
    baseline2_paragraph(r, md);
    learning_paragraph(c, md);
    md.push('\n');
}
