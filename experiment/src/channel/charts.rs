//! The probe's charts (`ntnsim channel … --plot`): every model side by side at the
//! scenario's carrier and altitude — on the user link the mean path loss and the LoS
//! probability against the horizontal distance, on the backhaul the path loss and the
//! atmosphere's losses against the elevation.

use ntnsim_models::atmosphere::Atmosphere;
use ntnsim_models::atmosphere::rain::Rain;
use ntnsim_models::backhaul::BackhaulLink;
use ntnsim_models::channel::{ChannelConfig, PathLossConfig};
use ntnsim_models::geometry::{Aerial, Ground};
use ntnsim_models::units::Db;
use ntnsim_models::world::WorldConfig;

use super::{ProbeLink, backhaul_label, model_range};
use std::path::{Path, PathBuf};

use crate::output::{OutputError, io_at};
use crate::plot::{Chart, PALETTE, Series, range, save, with_suffix};

/// Draws the charts of `link` to `STEM_<chart>.png` and `.svg`, each written whole, making
/// the stem's folder if it is missing; the stems written.
pub fn save_charts(
    world: &WorldConfig,
    link: ProbeLink,
    stem: &Path,
) -> Result<Vec<PathBuf>, OutputError> {
    if let Some(parent) = stem.parent().filter(|p| !p.as_os_str().is_empty()) {
        std::fs::create_dir_all(parent).map_err(io_at(parent))?;
    }
    let mut written = Vec::new();
    for (suffix, chart) in charts(world, link) {
        let path = with_suffix(stem, &format!("_{suffix}"));
        save(&chart, &path)?;
        written.push(path);
    }
    Ok(written)
}

/// Points per line.
const STEPS: usize = 120;

/// The charts of `link` in `world`, each with the suffix of its file name.
pub fn charts(world: &WorldConfig, link: ProbeLink) -> Vec<(&'static str, Chart)> {
    match link {
        ProbeLink::UserUav => user_charts(world),
        ProbeLink::UavHap => backhaul_charts(world),
    }
}

/// The user-link models drawn: the scenario's, then each family's at its carrier.
fn user_models(world: &WorldConfig) -> Vec<(String, PathLossConfig)> {
    let carrier_hz = world.channel.path_loss.carrier_hz().unwrap_or(2e9);
    let mut out = vec![(
        format!("this scenario: {}", world.channel.path_loss.label()),
        world.channel.path_loss,
    )];
    out.extend(
        PathLossConfig::catalogue(carrier_hz)
            .into_iter()
            .map(|m| (m.label(), m)),
    );
    out
}

fn series(i: usize, label: String, points: Vec<(f64, f64)>) -> Series {
    Series {
        label,
        points,
        color: PALETTE[i % PALETTE.len()],
        width: if i == 0 { 4 } else { 2 },
        error_bars: Vec::new(),
        dashed: i >= PALETTE.len(),
    }
}

fn user_charts(world: &WorldConfig) -> Vec<(&'static str, Chart)> {
    let h = world.uavs.initial_altitude_m;
    let reach_m = world.area.width_m.hypot(world.area.height_m);
    let (mut loss, mut los, mut skipped) = (Vec::new(), Vec::new(), Vec::new());
    for (i, (label, path_loss)) in user_models(world).into_iter().enumerate() {
        let model = ChannelConfig {
            path_loss,
            fading: world.channel.fading,
        }
        .build();
        let (mut l, mut p) = (Vec::new(), Vec::new());
        for k in 0..=STEPS {
            let x = reach_m * k as f64 / STEPS as f64;
            let uav = Aerial::new(x, 0.0, h);
            if model_range(&path_loss, &uav, "--distance-m").is_err() {
                continue;
            }
            let b = model.budget(&Ground::new(0.0, 0.0), &uav);
            l.push((x, -Db::from_linear(b.mean_gain).0));
            p.push((x, b.los_probability));
        }
        if l.is_empty() {
            skipped.push(label);
            continue;
        }
        loss.push(series(i, label.clone(), l));
        los.push(series(i, label, p));
    }
    // A model whose range the UAV's altitude is outside is named, not silently left out.
    let note = if skipped.is_empty() {
        String::new()
    } else {
        format!(
            " ({} models not drawn: outside their heights)",
            skipped.len()
        )
    };
    let title = |what: &str| format!("{what}, UAV {h} m up{note}");
    vec![
        (
            "path_loss",
            chart(
                title("Mean path loss"),
                "horizontal distance (m)",
                "mean path loss (dB)",
                loss,
            ),
        ),
        (
            "los_probability",
            Chart {
                y_range: (0.0, 1.0),
                ..chart(
                    title("LoS probability"),
                    "horizontal distance (m)",
                    "P(LoS)",
                    los,
                )
            },
        ),
    ]
}

/// The backhauls drawn: the scenario's, free space, the reference atmosphere, with rain,
/// and the same at 30 GHz (Ka band, where the atmosphere matters).
fn backhauls(world: &WorldConfig) -> Vec<(String, BackhaulLink)> {
    let b = world.hap.backhaul;
    let ghz = b.carrier_hz / 1e9;
    let mut out = vec![(format!("this scenario: {}", backhaul_label(&b)), b)];
    let air = Some(Atmosphere::default());
    let rain = Some(Atmosphere {
        rain: Some(Rain::default()),
        ..Atmosphere::default()
    });
    let with = |atmosphere, carrier_hz| BackhaulLink {
        atmosphere,
        carrier_hz,
        ..b
    };
    out.push((format!("free space, {ghz} GHz"), with(None, b.carrier_hz)));
    if Atmosphere::carrier_issue(b.carrier_hz).is_none() {
        out.push((format!("atmosphere, {ghz} GHz"), with(air, b.carrier_hz)));
        out.push((
            format!("atmosphere and rain, {ghz} GHz"),
            with(rain, b.carrier_hz),
        ));
    }
    out.push(("atmosphere, 30 GHz".into(), with(air, 30e9)));
    out.push(("atmosphere and rain, 30 GHz".into(), with(rain, 30e9)));
    out
}

fn backhaul_charts(world: &WorldConfig) -> Vec<(&'static str, Chart)> {
    let h = world.uavs.initial_altitude_m;
    let top = world.hap.position_m[2];
    let (mut loss, mut parts) = (Vec::new(), Vec::new());
    for (i, (label, link)) in backhauls(world).into_iter().enumerate() {
        let prepared = link.prepare();
        let mut l = Vec::new();
        let mut split = [Vec::new(), Vec::new(), Vec::new()];
        for k in 0..=STEPS {
            let e = 5.0 + 85.0 * k as f64 / STEPS as f64;
            let r = e.to_radians();
            let (uav, hap) = (
                Aerial::new(0.0, 0.0, h),
                Aerial::new((top - h) * r.cos() / r.sin(), 0.0, top),
            );
            let b = prepared.budget(&uav, &hap);
            l.push((e, b.free_space_loss_db() + b.atmospheric.total_db()));
            let a = b.atmospheric;
            for (s, v) in split
                .iter_mut()
                .zip([a.gases_db, a.scintillation_db, a.rain_db])
            {
                s.push((e, v));
            }
        }
        loss.push(series(i, label.clone(), l));
        // The losses' parts of the scenario's own atmosphere and of the lines with rain (the
        // others' gases and scintillation are the same as these).
        let rain = link.atmosphere.is_some_and(|a| a.rain.is_some());
        if link.atmosphere.is_some() && (i == 0 || rain) {
            for (s, part) in split.into_iter().zip(["gases", "scintillation", "rain"]) {
                if s.iter().any(|&(_, v)| v > 0.0) {
                    let n = parts.len();
                    parts.push(series(n + 1, format!("{part}: {label}"), s));
                }
            }
        }
    }
    vec![
        (
            "path_loss",
            chart(
                format!("UAV → HAP path loss, UAV {h} m, HAP {top} m"),
                "elevation (°)",
                "path loss (dB)",
                loss,
            ),
        ),
        (
            "atmosphere",
            chart(
                "The atmosphere's losses (TR 38.811 §6.6.4–6.6.6)".into(),
                "elevation (°)",
                "loss (dB)",
                parts,
            ),
        ),
    ]
}

fn chart(title: String, x_label: &str, y_label: &str, series: Vec<Series>) -> Chart {
    let xs = range(series.iter().flat_map(|s| s.points.iter().map(|p| p.0)));
    let ys = range(series.iter().flat_map(|s| s.points.iter().map(|p| p.1)));
    // A margin of 5 % around the values, never below zero for losses that cannot be.
    let pad = 0.05 * (ys.1 - ys.0);
    let low = if ys.0 >= 0.0 {
        (ys.0 - pad).max(0.0)
    } else {
        ys.0 - pad
    };
    Chart {
        title,
        x_label: x_label.into(),
        y_label: y_label.into(),
        x_range: xs,
        y_range: (low, ys.1 + pad),
        series,
        square: false,
    }
}
