//! Fuzz tests of two inputs #43 found unchecked (issue #43): the channel probe's geometry and
//! a worker's results in the generalist's exchange. Neither panics; the probe answers every
//! geometry with finite numbers or an error naming a flag; the coordinator takes a result
//! only inside its possible range, and refuses any other naming the file.

use std::path::PathBuf;
use std::time::Duration;

use ntnsim_agents::generalist::net::IndexNet;
use ntnsim_experiment::channel::{Geometry, ProbeLink, probe};
use ntnsim_experiment::scenario::Scenario;
use ntnsim_experiment::suite::GeneralistError;
use ntnsim_experiment::suite::workers::{Exchange, ResultRange};
use proptest::prelude::*;

/// Numbers a hostile user types.
fn hostile_f64() -> impl Strategy<Value = f64> {
    prop_oneof![
        Just(f64::NAN),
        Just(f64::INFINITY),
        Just(f64::NEG_INFINITY),
        Just(0.0),
        Just(-0.0),
        Just(1e-300),
        Just(1e300),
        Just(f64::MIN_POSITIVE),
        -1e4..1e4f64,
        0.0..90.0f64,
        (-300.0..300.0f64).prop_map(|e| 10f64.powf(e)),
    ]
}

fn world(name: &str) -> ntnsim_models::world::WorldConfig {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../scenarios")
        .join(name);
    Scenario::load(&path).expect("a shipped scenario").world
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn the_probe_answers_every_geometry_with_finite_numbers_or_a_named_flag(
        file in prop::sample::select(vec![
            "paper.ron", "ntn_3gpp_ka_rain.ron", "ntn_3gpp_uma_av.ron", "ntn_3gpp_dense_urban.ron",
        ]),
        link in prop::sample::select(vec![ProbeLink::UserUav, ProbeLink::UavHap]),
        by_elevation in any::<bool>(),
        value in hostile_f64(),
        height in prop::option::of(hostile_f64()),
    ) {
        let w = world(file);
        let geometry = if by_elevation {
            Geometry::Elevation { elevation_deg: value, height_m: height }
        } else {
            Geometry::Position { distance_m: value, height_m: height }
        };
        match probe(&w, link, geometry) {
            Ok(p) => {
                for pt in &p.points {
                    for v in [pt.elevation_deg, pt.horizontal_distance_m, pt.distance_m,
                              pt.height_m, pt.los_probability, pt.path_loss_db_los,
                              pt.mean_gain, pt.mean_gain_db, pt.atmospheric_loss_db] {
                        prop_assert!(v.is_finite(), "{file} {geometry:?}: {pt:?}");
                    }
                    prop_assert!(pt.horizontal_distance_m <= 1e7);
                }
            }
            Err(e) => {
                let text = e.to_string();
                prop_assert!(text.starts_with("--"), "{text}");
                prop_assert!(!text.contains("NaN") || value.is_nan() || height.is_some_and(f64::is_nan), "{text}");
            }
        }
    }

    #[test]
    fn a_coordinator_takes_only_results_inside_their_range(
        log_aoi in prop_oneof![-1e308..1e308f64, -800.0..10.0f64, Just(-1e308), Just(1e308)],
        slots in prop_oneof![Just(0u64), Just(u64::MAX), 0..100u64, any::<u64>()],
        candidate in prop_oneof![Just(0usize), 0..4usize],
        generation in prop_oneof![Just(1u64), 0..3u64],
    ) {
        let dir = tempfile::tempdir().expect("a folder");
        let exchange = Exchange::new(dir.path(), Duration::from_millis(1)).expect("an exchange");
        let range = ResultRange { log_aoi: (-708.4, 5.0), slots: (2, 40) };
        let folder = dir.path().join("generation-000001");
        std::fs::create_dir_all(&folder).expect("the folder");
        let text = format!(
            "{{\"suite_digest\":\"d\",\"generation\":{generation},\"candidate\":{candidate},\"log_aoi\":{log_aoi:e},\"slots\":{slots}}}"
        );
        std::fs::write(folder.join("candidate-0000.json"), text).expect("written");
        let net = IndexNet { hidden: 1, weights: vec![0.0; IndexNet::weight_count(1)] };
        match exchange.evaluate("d", 1, range, &net, 1) {
            Ok(scores) => {
                let (l, s) = scores[0];
                prop_assert!((-708.4..=5.0).contains(&l) && (2..=40).contains(&s), "{l} {s}");
                prop_assert!(candidate == 0 && generation == 1);
            }
            Err(GeneralistError::Exchange { path, .. }) => {
                prop_assert!(path.ends_with("candidate-0000.json"), "{path}");
            }
            Err(other) => prop_assert!(false, "{other}"),
        }
    }
}
