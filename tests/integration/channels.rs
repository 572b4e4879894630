//! The standard's channels from the command line: the probe's JSON at the tables' points and
//! at hand-worked geometries, its refusals, its charts; the models chosen by `--set`; and the
//! `ntn_3gpp_*` scenarios giving the same bytes at one and two threads.

use std::fs;

use crate::common::{ntnsim_in, root, scenario, scratch, stderr};
use serde_json::Value;

fn probe(args: &[&str]) -> Value {
    let mut all = vec!["channel"];
    all.extend_from_slice(args);
    all.push("--json");
    let o = ntnsim_in(&all, &root(), None);
    assert!(o.status.success(), "{args:?}: {}", stderr(&o));
    serde_json::from_slice(&o.stdout).expect("one JSON object")
}

fn number(v: &Value, field: &str) -> f64 {
    v[field]
        .as_f64()
        .unwrap_or_else(|| panic!("{field} in {v}"))
}

#[test]
fn the_probe_reads_tr38811s_tables_at_their_elevations() {
    // TR 38.811 Table 6.6.1-1 (dense urban LoS %) and Table 6.6.2-1 (S band clutter loss, dB).
    let los = [28.2, 33.1, 39.8, 46.8, 53.7, 61.2, 73.8, 82.0, 98.1];
    let clutter = [34.3, 30.9, 29.0, 27.7, 26.8, 26.2, 25.8, 25.5, 25.5];
    let p = probe(&[&scenario("ntn_3gpp_dense_urban.ron")]);
    assert_eq!(p["model"], "TR 38.811 DenseUrban");
    let points = p["points"].as_array().unwrap();
    assert_eq!(points.len(), 9, "one point per row of the tables");
    for (i, q) in points.iter().enumerate() {
        let theta = 10.0 * (i + 1) as f64;
        assert!((number(q, "elevation_deg") - theta).abs() < 1e-9, "{q}");
        assert!(
            (number(q, "los_probability") - los[i] / 100.0).abs() < 1e-12,
            "{q}"
        );
        assert!(
            (number(q, "clutter_loss_db") - clutter[i]).abs() < 1e-9,
            "{q}"
        );
        // NLoS = LoS + clutter; LoS = FSPL = 32.45 + 20 log10 2 + 20 log10 d.
        let d = number(q, "distance_m");
        let fspl = 32.45 + 20.0 * 2f64.log10() + 20.0 * d.log10();
        assert!((number(q, "path_loss_db_los") - fspl).abs() < 1e-9, "{q}");
        let gap = number(q, "path_loss_db_nlos") - number(q, "path_loss_db_los");
        assert!((gap - clutter[i]).abs() < 1e-9, "{q}");
    }
    // One geometry: 45° reads the 50° row by the nearest rule (round half up), 53.7 %.
    let p = probe(&[
        &scenario("ntn_3gpp_dense_urban.ron"),
        "--elevation-deg",
        "45",
    ]);
    assert!((number(&p["points"][0], "los_probability") - 0.537).abs() < 1e-12);
}

#[test]
fn the_probe_gives_tr36777_by_hand_and_refuses_heights_outside_it() {
    // UMa-AV, h = 100 m, d_2D = 300 m at 2 GHz (worked in models/tests/integration/channels.rs):
    // P_LoS = 0.983843, PL_LoS = 89.0206 dB, PL_NLoS = 100.9624 dB.
    let uma = scenario("ntn_3gpp_uma_av.ron");
    let p = probe(&[&uma, "--distance-m", "300", "--height-m", "100"]);
    let q = &p["points"][0];
    assert!(
        (number(q, "los_probability") - 0.983_843).abs() < 1e-6,
        "{q}"
    );
    assert!(
        (number(q, "path_loss_db_los") - 89.0206).abs() < 1e-4,
        "{q}"
    );
    assert!(
        (number(q, "path_loss_db_nlos") - 100.9624).abs() < 1e-4,
        "{q}"
    );
    // Above 300 m the model does not hold: refused, the flag and the range named.
    let o = ntnsim_in(
        &["channel", &uma, "--distance-m", "300", "--height-m", "400"],
        &root(),
        None,
    );
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("--height-m") && stderr(&o).contains("22.5 < h ≤ 300"),
        "{}",
        stderr(&o)
    );
    // The paper's UAVs fly up to 500 m: the scenario itself is refused under UMa-AV.
    let o = ntnsim_in(
        &[
            "check",
            &scenario("paper.ron"),
            "--set",
            r#"world.channel.path_loss={"Tr36777":{}}"#,
        ],
        &root(),
        None,
    );
    assert_eq!(o.status.code(), Some(2));
    let e = stderr(&o);
    assert!(
        e.contains("world.uavs.kinematics.altitude_max_m") && e.contains("UMa-AV"),
        "{e}"
    );
}

#[test]
fn a_model_is_chosen_by_set_and_the_backhaul_probe_counts_the_atmosphere() {
    let uma = scenario("ntn_3gpp_uma_av.ron");
    let p = probe(&[
        &uma,
        "--set",
        r#"world.channel.path_loss={"Tr36777":{"scenario":"RmaAv"}}"#,
    ]);
    assert_eq!(p["model"], "TR 36.777 RMa-AV");
    // Straight up from a UAV 400 m high at 30 GHz through rain: every loss is there.
    let ka = probe(&[
        &scenario("ntn_3gpp_ka_rain.ron"),
        "--link",
        "uav-hap",
        "--elevation-deg",
        "90",
    ]);
    let q = &ka["points"][0];
    assert!((number(q, "distance_m") - 19_600.0).abs() < 1e-6, "{q}");
    for part in ["gases_db", "scintillation_db", "rain_db"] {
        assert!(number(q, part) > 0.0, "{part}: {q}");
    }
    let sum = number(q, "gases_db") + number(q, "scintillation_db") + number(q, "rain_db");
    assert!((number(q, "atmospheric_loss_db") - sum).abs() < 1e-9);
    assert!(number(q, "rate_bps_at_max_power") > 0.0);
    // The paper's backhaul is free space: no atmosphere.
    let paper = probe(&[
        &scenario("paper.ron"),
        "--link",
        "uav-hap",
        "--elevation-deg",
        "90",
    ]);
    assert_eq!(number(&paper["points"][0], "atmospheric_loss_db"), 0.0);
    // 79.505 Mbit/s straight below the HAP (`models/tests/integration/atmosphere.rs`).
    let rate = number(&paper["points"][0], "rate_bps_at_max_power");
    assert!((rate / 1e6 - 79.505).abs() < 1e-3, "{rate}");
}

#[test]
fn the_probe_draws_every_model() {
    let tmp = scratch();
    let stem = tmp.path().join("charts").join("probe");
    let stem = stem.to_str().unwrap();
    let o = ntnsim_in(
        &["channel", &scenario("ntn_3gpp_urban.ron"), "--plot", stem],
        &root(),
        None,
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let o = ntnsim_in(
        &[
            "channel",
            &scenario("ntn_3gpp_urban.ron"),
            "--link",
            "uav-hap",
            "--plot",
            &format!("{stem}-hap"),
        ],
        &root(),
        None,
    );
    assert!(o.status.success(), "{}", stderr(&o));
    for name in [
        "probe_path_loss",
        "probe_los_probability",
        "probe-hap_path_loss",
        "probe-hap_atmosphere",
    ] {
        for ext in ["png", "svg"] {
            let path = tmp.path().join("charts").join(format!("{name}.{ext}"));
            assert!(
                fs::metadata(&path).is_ok_and(|m| m.len() > 1000),
                "{}",
                path.display()
            );
        }
    }
}

#[test]
fn the_standard_scenarios_give_the_same_bytes_at_one_and_two_threads() {
    let tmp = scratch();
    for name in [
        "ntn_3gpp_uma_av",
        "ntn_3gpp_dense_urban",
        "ntn_3gpp_ka_rain",
    ] {
        let s = scenario(&format!("{name}.ron"));
        let mut outs = Vec::new();
        for threads in ["1", "2"] {
            let out = format!("{name}-{threads}");
            let o = ntnsim_in(
                &[
                    "sweep",
                    &s,
                    "--out",
                    &out,
                    "-q",
                    "--threads",
                    threads,
                    "--set",
                    "world.horizon_slots=30",
                    "--set",
                    r#"sweep={"axes":[{"path":"world.users.count","values":[6,12]}],"replications":2}"#,
                ],
                tmp.path(),
                None,
            );
            assert!(o.status.success(), "{name}: {}", stderr(&o));
            outs.push(fs::read(tmp.path().join(&out).join("sweep.csv")).unwrap());
        }
        assert_eq!(
            outs[0], outs[1],
            "{name}: the thread count changed the results"
        );
    }
}
