//! `ntnsim channel`: the scenario's channel at one geometry (or at each of the standard
//! tables' elevations), and with `--plot` every model side by side.

use std::path::PathBuf;

use clap::{Args, ValueEnum};
use ntnsim_experiment::channel::charts::save_charts;
use ntnsim_experiment::channel::{Geometry, Probe, ProbeLink, ProbePoint, probe};

use super::{Failure, ScenarioArgs, bad, blamed, print_json, say};

#[derive(Args, Debug)]
pub(crate) struct ChannelArgs {
    #[command(flatten)]
    scenario: ScenarioArgs,
    /// The link: a ground user to a UAV, or a UAV to the HAP.
    #[arg(long, value_enum, default_value_t = LinkArg::UserUav)]
    link: LinkArg,
    /// The far end at this elevation, degrees (the UAV at --height-m or its starting altitude).
    #[arg(long, conflicts_with = "distance_m")]
    elevation_deg: Option<f64>,
    /// The two ends this far apart horizontally, m.
    #[arg(long)]
    distance_m: Option<f64>,
    /// The UAV's height, m (default: the scenario's starting altitude).
    #[arg(long)]
    height_m: Option<f64>,
    /// Print JSON instead of a table.
    #[arg(long)]
    json: bool,
    /// Also draw every model side by side: STEM_path_loss.{png,svg} and a second chart
    /// (the LoS probability, or on the backhaul the atmosphere's losses).
    #[arg(long, value_name = "STEM")]
    plot: Option<PathBuf>,
}

#[derive(Clone, Copy, Debug, ValueEnum)]
enum LinkArg {
    UserUav,
    UavHap,
}

pub(crate) fn execute(a: ChannelArgs, quiet: bool) -> Result<(), Failure> {
    let scenario = a.scenario.load()?;
    let link = match a.link {
        LinkArg::UserUav => ProbeLink::UserUav,
        LinkArg::UavHap => ProbeLink::UavHap,
    };
    let geometry = match (a.elevation_deg, a.distance_m) {
        (Some(elevation_deg), _) => Geometry::Elevation {
            elevation_deg,
            height_m: a.height_m,
        },
        (None, Some(distance_m)) => Geometry::Position {
            distance_m,
            height_m: a.height_m,
        },
        (None, None) if a.height_m.is_some() => {
            return Err(bad(
                "--height-m needs --elevation-deg or --distance-m (alone, the probe reads the \
                 tables' elevations at the scenario's starting altitude)"
                    .into(),
            ));
        }
        (None, None) => Geometry::Grid,
    };
    let report = probe(&scenario.world, link, geometry).map_err(blamed)?;
    if let Some(stem) = &a.plot {
        for path in save_charts(&scenario.world, link, stem).map_err(blamed)? {
            if !a.json {
                say(quiet, format!("drew {}.png and .svg\n", path.display()));
            }
        }
    }
    if a.json {
        return print_json(&report);
    }
    print!("{}", render(&report));
    Ok(())
}

/// A number of dB with two decimals, or `–` where the model has none.
fn db(v: Option<f64>) -> String {
    v.map_or("–".into(), |v| format!("{v:.2}"))
}

/// The probe as a table: one row per point.
fn render(p: &Probe) -> String {
    let carrier = p
        .carrier_hz
        .map_or(String::new(), |f| format!(" at {} GHz", f / 1e9));
    let mut out = format!("{}{carrier}\n", p.model);
    out += "  elev°   horiz m    dist m  height m  P(LoS)  PL LoS dB  PL NLoS dB  σ LoS  σ NLoS  \
            clutter  atmos dB  mean gain dB";
    let backhaul = p.points.iter().any(|q| q.rate_bps_at_max_power.is_some());
    out += if backhaul { "  rate Mbit/s\n" } else { "\n" };
    for q in &p.points {
        out += &row(q);
    }
    out
}

fn row(q: &ProbePoint) -> String {
    let rate = q
        .rate_bps_at_max_power
        .map_or(String::new(), |r| format!("  {:>11.3}", r / 1e6));
    format!(
        "  {:>5.1}  {:>8.1}  {:>8.1}  {:>8.1}  {:>6.4}  {:>9.2}  {:>10}  {:>5}  {:>6}  {:>7}  {:>8.3}  {:>12.2}{rate}\n",
        q.elevation_deg,
        q.horizontal_distance_m,
        q.distance_m,
        q.height_m,
        q.los_probability,
        q.path_loss_db_los,
        db(q.path_loss_db_nlos),
        db(Some(q.shadow_fading_sigma_db_los)),
        db(q.shadow_fading_sigma_db_nlos),
        db(q.clutter_loss_db),
        q.atmospheric_loss_db,
        q.mean_gain_db,
    )
}
