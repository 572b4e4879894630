//! The user → UAV channels against the standards' numbers and numbers worked by hand, their
//! invariants (property tests), and how their draws are addressed.

use ntnsim_engine::RandomStreams;
use ntnsim_models::channel::tr38811::{Band, GRID_DEG};
use ntnsim_models::channel::{
    AerialScenario, AirToGround, ChannelConfig, ElevationRule, Environment, Fading, FreeSpace,
    GainBlock, LargeScale, Link, LinkDraws, NtnEnvironment, PathLossConfig, Tr36777, Tr38811,
    Tr38811Model,
};
use ntnsim_models::geometry::{Aerial, Ground};
use ntnsim_models::units::Db;
use proptest::prelude::*;

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol
}

/// A UAV `height_m` up whose elevation seen from the origin is `elevation_deg`.
fn at_elevation(elevation_deg: f64, height_m: f64) -> Aerial {
    Aerial::new(height_m / elevation_deg.to_radians().tan(), 0.0, height_m)
}

const ORIGIN: Ground = Ground::new(0.0, 0.0);

#[test]
fn free_space_gain_at_the_paper_altitude() {
    // β0 = 1e-6, d = 400 m straight down: g = 1e-6 / 160 000 = 6.25e-12.
    let g = FreeSpace::default().mean_gain(&ORIGIN, &Aerial::new(0.0, 0.0, 400.0));
    assert!((g - 6.25e-12).abs() < 1e-24);
}

#[test]
fn al_hourani_los_probability_by_hand() {
    // Urban at 45°: 1 / (1 + 9.61·exp(−0.16·(45 − 9.61))) = 1 / (1 + 9.61·exp(−5.6624))
    //             = 1 / (1 + 9.61·0.0034744) = 1 / 1.033388 = 0.967692.
    let m = AirToGround::default();
    let p = m.los_probability(&ORIGIN, &Aerial::new(300.0, 0.0, 300.0));
    assert!((p - 0.967_692).abs() < 1e-5, "{p}");
    // High-rise urban at 10°: 1 / (1 + 27.23·exp(−0.08·(10 − 27.23))) = 1 / (1 + 27.23·3.9684)
    //                      = 1 / 109.06 = 0.009169.
    let m = AirToGround {
        environment: Environment::HighRiseUrban,
        carrier_hz: 2e9,
    };
    let p = m.los_probability(&ORIGIN, &at_elevation(10.0, 100.0));
    assert!((p - 0.009_169).abs() < 2e-6, "{p}");
}

#[test]
fn air_to_ground_losses_by_hand() {
    // d = 1000 m, f = 2 GHz: FSPL = 20 log10(4π·1000·2e9 / 299 792 458) = 98.4684 dB.
    // Suburban adds 0.1 dB with a line of sight, 21 dB without.
    let m = AirToGround {
        environment: Environment::Suburban,
        carrier_hz: 2e9,
    };
    let (los, nlos) = m.conditional_gains(&ORIGIN, &Aerial::new(0.0, 0.0, 1000.0));
    assert!(close(Db::from_linear(los).0, -98.5684, 1e-3));
    assert!(close(Db::from_linear(nlos).0, -119.4684, 1e-3));
}

#[test]
fn tr36777_uma_av_by_hand() {
    // h = 100 m, d_2D = 300 m, f_c = 2 GHz; d_3D = √(300² + 100²) = 316.228, log10 = 2.5.
    // Table B-1: p1 = 4300·log10(100) − 3800 = 4800, d1 = max(460·2 − 700, 18) = 220;
    //   P_LoS = 220/300 + exp(−300/4800)(1 − 220/300) = 0.733333 + 0.939413·0.266667 = 0.983843.
    // Table B-2 LoS: 28 + 22·2.5 + 20 log10 2 = 28 + 55 + 6.0206 = 89.0206 dB,
    //   σ = 4.64 exp(−0.0066·100) = 4.64·0.516851 = 2.39819 dB.
    // NLoS: −17.5 + (46 − 7·2)·2.5 + 20 log10(40π·2/3) = −17.5 + 80 + 38.4624 = 100.9624 dB, σ 6.
    let m = Tr36777::default();
    let b = m.budget(&ORIGIN, &Aerial::new(300.0, 0.0, 100.0));
    assert!(close(b.los_probability, 0.983_843, 1e-6), "{b:?}");
    assert!(close(b.path_loss_db_los, 89.0206, 1e-4));
    assert!(close(b.shadow_fading_sigma_db_los, 2.398_19, 1e-5));
    assert!(close(b.path_loss_db_nlos.unwrap(), 100.9624, 1e-4));
    assert_eq!(b.shadow_fading_sigma_db_nlos, Some(6.0));
    // Above 100 m, Table B-1 gives P_LoS = 1 and Table B-2 no NLoS formula.
    let b = m.budget(&ORIGIN, &Aerial::new(3000.0, 0.0, 200.0));
    assert_eq!((b.los_probability, b.path_loss_db_nlos), (1.0, None));
}

#[test]
fn tr36777_umi_av_and_rma_av_by_hand() {
    // UMi-AV, h = 100 m, d_2D = 300 m: p1 = 233.98·2 − 0.95 = 467.01,
    //   d1 = max(294.05·2 − 432.94, 18) = 155.16;
    //   P_LoS = 155.16/300 + exp(−300/467.01)(1 − 0.5172) = 0.5172 + 0.526037·0.4828 = 0.771170.
    // LoS: max(FSPL, 30.9 + (22.25 − 0.5·2)·2.5 + 6.0206) = max(38.4624 + 50, 90.0456) = 90.0456,
    //   σ = max(5 e^−1, 2) = max(1.839, 2) = 2.
    // NLoS: max(PL_LoS, 32.4 + (43.2 − 7.6·2)·2.5 + 6.0206) = 108.4206, σ 8.
    let m = Tr36777 {
        scenario: AerialScenario::UmiAv,
        carrier_hz: 2e9,
    };
    let b = m.budget(&ORIGIN, &Aerial::new(300.0, 0.0, 100.0));
    assert!(close(b.los_probability, 0.771_170, 1e-6), "{b:?}");
    assert!(close(b.path_loss_db_los, 90.0456, 1e-4));
    assert_eq!(b.shadow_fading_sigma_db_los, 2.0);
    assert!(close(b.path_loss_db_nlos.unwrap(), 108.4206, 1e-4));
    // RMa-AV, h = 30 m, d_2D = 500 m: log10 30 = 1.477121, d_3D = 500.899 (log10 2.699750).
    //   p1 = max(15021·1.477121 − 16053, 1000) = 6134.84, d1 = max(1350.8·1.477121 − 1602, 18)
    //   = 393.295; P_LoS = 0.786591 + exp(−500/6134.84)·0.213409 = 0.786591 + 0.921731·0.213409
    //   = 0.983297.
    // LoS: max(23.9 − 1.8·1.477121, 20)·2.699750 + 38.4624 = 21.241182·2.699750 + 38.4624
    //   = 95.8083, σ = 4.2 exp(−0.138) = 3.65861.
    // NLoS: max(PL_LoS, −12 + (35 − 5.3·1.477121)·2.699750 + 38.4624) = −12 + 27.171257·2.69975
    //   + 38.4624 = 99.8180.
    let m = Tr36777 {
        scenario: AerialScenario::RmaAv,
        carrier_hz: 2e9,
    };
    let b = m.budget(&ORIGIN, &Aerial::new(500.0, 0.0, 30.0));
    assert!(close(b.los_probability, 0.983_297, 1e-6), "{b:?}");
    assert!(close(b.path_loss_db_los, 95.8083, 1e-4));
    assert!(close(b.shadow_fading_sigma_db_los, 3.658_61, 1e-5));
    assert!(close(b.path_loss_db_nlos.unwrap(), 99.8180, 1e-4));
}

#[test]
fn tr36777_refuses_heights_outside_its_range_by_name() {
    let uma = Tr36777::default();
    assert!(
        uma.check_height(22.5).is_err(),
        "22.5 m is TR 38.901's, not Annex B's"
    );
    assert!(uma.check_height(22.6).is_ok() && uma.check_height(300.0).is_ok());
    let e = uma.check_height(400.0).unwrap_err();
    assert!(e.contains("UMa-AV") && e.contains("22.5 < h ≤ 300"), "{e}");
    let rma = Tr36777 {
        scenario: AerialScenario::RmaAv,
        carrier_hz: 2e9,
    };
    assert!(rma.check_height(10.5).is_ok() && rma.check_height(10.0).is_err());
}

/// TR 38.811 Table 6.6.1-1 (LoS probability, %) and Tables 6.6.2-1 to 6.6.2-3 (σ_LoS,
/// σ_NLoS, CL, dB), S band then Ka band, rows 10° to 90°, as printed in the standard.
const STANDARD: [(NtnEnvironment, [f64; 9], [[f64; 6]; 9]); 3] = [
    (
        NtnEnvironment::DenseUrban,
        [28.2, 33.1, 39.8, 46.8, 53.7, 61.2, 73.8, 82.0, 98.1],
        [
            [3.5, 15.5, 34.3, 2.9, 17.1, 44.3],
            [3.4, 13.9, 30.9, 2.4, 17.1, 39.9],
            [2.9, 12.4, 29.0, 2.7, 15.6, 37.5],
            [3.0, 11.7, 27.7, 2.4, 14.6, 35.8],
            [3.1, 10.6, 26.8, 2.4, 14.2, 34.6],
            [2.7, 10.5, 26.2, 2.7, 12.6, 33.8],
            [2.5, 10.1, 25.8, 2.6, 12.1, 33.3],
            [2.3, 9.2, 25.5, 2.8, 12.3, 33.0],
            [1.2, 9.2, 25.5, 0.6, 12.3, 32.9],
        ],
    ),
    (
        NtnEnvironment::Urban,
        [24.6, 38.6, 49.3, 61.3, 72.6, 80.5, 91.9, 96.8, 99.2],
        [
            [4.0, 6.0, 34.3, 4.0, 6.0, 44.3],
            [4.0, 6.0, 30.9, 4.0, 6.0, 39.9],
            [4.0, 6.0, 29.0, 4.0, 6.0, 37.5],
            [4.0, 6.0, 27.7, 4.0, 6.0, 35.8],
            [4.0, 6.0, 26.8, 4.0, 6.0, 34.6],
            [4.0, 6.0, 26.2, 4.0, 6.0, 33.8],
            [4.0, 6.0, 25.8, 4.0, 6.0, 33.3],
            [4.0, 6.0, 25.5, 4.0, 6.0, 33.0],
            [4.0, 6.0, 25.5, 4.0, 6.0, 32.9],
        ],
    ),
    (
        NtnEnvironment::Suburban,
        [78.2, 86.9, 91.9, 92.9, 93.5, 94.0, 94.9, 95.2, 99.8],
        [
            [1.79, 8.93, 19.52, 1.9, 10.7, 29.5],
            [1.14, 9.08, 18.17, 1.6, 10.0, 24.6],
            [1.14, 8.78, 18.42, 1.9, 11.2, 21.9],
            [0.92, 10.25, 18.28, 2.3, 11.6, 20.0],
            [1.42, 10.56, 18.63, 2.7, 11.8, 18.7],
            [1.56, 10.74, 17.68, 3.1, 10.8, 17.8],
            [0.85, 10.17, 16.5, 3.0, 10.8, 17.2],
            [0.72, 11.52, 16.3, 3.6, 10.8, 16.9],
            [0.72, 11.52, 16.3, 0.4, 10.8, 16.8],
        ],
    ),
];

#[test]
fn tr38811_reads_every_table_entry_at_its_elevation() {
    for (environment, los, sf_cl) in STANDARD {
        let environments = if environment == NtnEnvironment::Suburban {
            vec![NtnEnvironment::Suburban, NtnEnvironment::Rural]
        } else {
            vec![environment]
        };
        for env in environments {
            for (band, carrier_hz, col) in [(Band::S, 2e9, 0), (Band::Ka, 20e9, 3)] {
                for rule in [ElevationRule::Nearest, ElevationRule::Linear] {
                    let m = Tr38811Model::from(Tr38811 {
                        environment: env,
                        carrier_hz,
                        elevation_rule: rule,
                        atmosphere: None,
                    });
                    for (i, &theta) in GRID_DEG.iter().enumerate() {
                        let b = m.budget(&ORIGIN, &at_elevation(theta, 400.0));
                        let row = sf_cl[i];
                        let at = format!("{env:?} {band:?} {theta}° {rule:?}");
                        assert!(close(b.los_probability, los[i] / 100.0, 1e-9), "{at}");
                        assert!(close(b.shadow_fading_sigma_db_los, row[col], 1e-9), "{at}");
                        let nlos = b.shadow_fading_sigma_db_nlos.unwrap();
                        assert!(close(nlos, row[col + 1], 1e-9), "{at}");
                        assert!(
                            close(b.clutter_loss_db.unwrap(), row[col + 2], 1e-9),
                            "{at}"
                        );
                    }
                }
            }
        }
    }
}

#[test]
fn tr38811_path_loss_and_mean_gain_by_hand() {
    // Urban, S band, straight up (90°) 400 m at 2 GHz: FSPL = 32.45 + 20 log10 2 + 20 log10 400
    //   = 32.45 + 6.0206 + 52.0412 = 90.5118 dB; NLoS adds the 90° clutter loss, 25.5 dB.
    // Mean: 10^(−9.05118) = 8.88833e-10; log-normal factors exp((σ ln10/10)²/2) = 1.52829
    //   (σ 4) and 2.59696 (σ 6); 0.992·8.88833e-10·1.52829 + 0.008·2.50507e-12·2.59696
    //   = 1.347582e-9.
    let m = Tr38811Model::from(Tr38811::default());
    let b = m.budget(&ORIGIN, &Aerial::new(0.0, 0.0, 400.0));
    assert!(close(b.path_loss_db_los, 90.5118, 1e-4), "{b:?}");
    assert!(close(b.path_loss_db_nlos.unwrap(), 116.0118, 1e-4));
    assert!(
        close(b.mean_gain / 1.347_582e-9, 1.0, 1e-6),
        "{}",
        b.mean_gain
    );
    // 1000 m at 2 GHz: 32.45 + 6.0206 + 60 = 98.4706 dB, whatever the elevation.
    let b = m.budget(&ORIGIN, &at_elevation(30.0, 500.0));
    assert!(close(b.path_loss_db_los, 98.4706, 1e-4));
}

#[test]
fn tr38811_elevation_rules_between_rows() {
    let model = |rule| {
        Tr38811Model::from(Tr38811 {
            environment: NtnEnvironment::DenseUrban,
            elevation_rule: rule,
            ..Tr38811::default()
        })
    };
    let los_at = |rule, theta| {
        model(rule)
            .budget(&ORIGIN, &at_elevation(theta, 400.0))
            .los_probability
    };
    // Nearest: 34.9° reads the 30° row (39.8 %), 35.1° the 40° row (46.8 %).
    assert!(close(los_at(ElevationRule::Nearest, 34.9), 0.398, 1e-12));
    assert!(close(los_at(ElevationRule::Nearest, 35.1), 0.468, 1e-12));
    // Linear: 35° is half-way, (39.8 + 46.8)/2 = 43.3 %; 32.5° a quarter: 39.8 + 1.75 = 41.55 %.
    assert!(close(los_at(ElevationRule::Linear, 35.0), 0.433, 1e-9));
    assert!(close(los_at(ElevationRule::Linear, 32.5), 0.4155, 1e-9));
    // Below the table: the 10° row (28.2 %) by both rules.
    for rule in [ElevationRule::Nearest, ElevationRule::Linear] {
        assert!(close(los_at(rule, 5.0), 0.282, 1e-12));
    }
}

#[test]
fn bad_channel_parameters_are_named() {
    let c = ChannelConfig {
        path_loss: PathLossConfig::AirToGround(AirToGround {
            environment: Environment::Urban,
            carrier_hz: 0.0,
        }),
        fading: Fading::Rician { k_factor: -1.0 },
    };
    let fields: Vec<_> = c.validate().into_iter().map(|i| i.path).collect();
    assert_eq!(fields, ["path_loss.carrier_hz", "fading.k_factor"]);
    // TR 38.811 at 200 GHz: outside the standard's 0.5–100 GHz.
    let c = ChannelConfig {
        path_loss: PathLossConfig::Tr38811(Tr38811 {
            carrier_hz: 200e9,
            ..Tr38811::default()
        }),
        fading: Fading::Rayleigh,
    };
    let issues = c.validate();
    assert_eq!(issues.len(), 1, "{issues:?}");
    assert!(issues[0].message.contains("[5e8, 1e11]"), "{}", issues[0]);
}

/// Every model, for the properties below.
fn models() -> Vec<Box<dyn LargeScale>> {
    let mut out: Vec<Box<dyn LargeScale>> = vec![Box::new(FreeSpace::default())];
    for environment in [
        Environment::Suburban,
        Environment::Urban,
        Environment::DenseUrban,
        Environment::HighRiseUrban,
    ] {
        out.push(Box::new(AirToGround {
            environment,
            carrier_hz: 2e9,
        }));
    }
    for scenario in [
        AerialScenario::UmaAv,
        AerialScenario::UmiAv,
        AerialScenario::RmaAv,
    ] {
        out.push(Box::new(Tr36777 {
            scenario,
            carrier_hz: 2e9,
        }));
    }
    for environment in [
        NtnEnvironment::DenseUrban,
        NtnEnvironment::Urban,
        NtnEnvironment::Rural,
    ] {
        for elevation_rule in [ElevationRule::Nearest, ElevationRule::Linear] {
            for carrier_hz in [2e9, 30e9] {
                out.push(Box::new(Tr38811Model::from(Tr38811 {
                    environment,
                    carrier_hz,
                    elevation_rule,
                    atmosphere: None,
                })));
            }
        }
    }
    out
}

proptest! {
    #[test]
    fn los_probability_is_a_probability_and_path_loss_grows_with_distance(
        r in 0.0f64..3_900.0, extra in 1.0f64..2_000.0, h in 30.0f64..300.0,
        theta in 10.0f64..90.0, stretch in 1.01f64..2.0,
    ) {
        for m in models() {
            let (near, far) = (Aerial::new(r, 0.0, h), Aerial::new(r + extra, 0.0, h));
            let (a, b) = (m.budget(&ORIGIN, &near), m.budget(&ORIGIN, &far));
            prop_assert!((0.0..=1.0).contains(&a.los_probability), "{m:?}: {a:?}");
            prop_assert!(a.mean_gain > 0.0 && a.mean_gain.is_finite(), "{m:?}: {a:?}");
            // At one height, the LoS path loss grows with the horizontal distance…
            prop_assert!(b.path_loss_db_los > a.path_loss_db_los, "{m:?}: {a:?} {b:?}");
            // …and at one elevation, every state's path loss grows along the ray.
            let low = (h / 2.0).max(30.0);
            let (c, d) = (
                m.budget(&ORIGIN, &at_elevation(theta, low)),
                m.budget(&ORIGIN, &at_elevation(theta, (low * stretch).min(300.0))),
            );
            prop_assert!(d.path_loss_db_los >= c.path_loss_db_los, "{m:?}: {c:?} {d:?}");
            if let (Some(x), Some(y)) = (c.path_loss_db_nlos, d.path_loss_db_nlos) {
                prop_assert!(y >= x, "{m:?}: {c:?} {d:?}");
            }
        }
    }

    #[test]
    fn line_of_sight_grows_with_elevation_where_the_tables_do(
        low in 10.0f64..89.0, more in 0.5f64..40.0, h in 30.0f64..300.0,
    ) {
        let high = (low + more).min(90.0);
        for m in models() {
            let a = m.budget(&ORIGIN, &at_elevation(low, h)).los_probability;
            let b = m.budget(&ORIGIN, &at_elevation(high, h)).los_probability;
            prop_assert!(b >= a - 1e-12, "{m:?}: {low}° {a} vs {high}° {b}");
        }
    }
}

#[test]
fn states_and_shadowing_come_out_with_their_distributions() {
    let n = 100_000;
    let model = Tr38811Model::from(Tr38811 {
        environment: NtnEnvironment::DenseUrban,
        ..Tr38811::default()
    });
    let urban = Tr38811Model::from(Tr38811::default());
    let mut rng = RandomStreams::new(3).stream("tr38811");
    let tolerance = |sd: f64| 5.0 * sd / (n as f64).sqrt();
    for theta in [10.0, 40.0, 80.0] {
        let uav = at_elevation(theta, 300.0);
        // Without shadowing, a realization is one state's gain: LoS with its probability.
        let mut s = model.states(&ORIGIN, &uav);
        let p = s.los_probability;
        s.los.sigma_db = 0.0;
        s.nlos = s.nlos.map(|mut c| {
            c.sigma_db = 0.0;
            c
        });
        let los = s.los.gain_at(0.0);
        let freq = (0..n).filter(|_| s.sample(&mut rng) == los).count() as f64 / n as f64;
        assert!(
            (freq - p).abs() < tolerance((p * (1.0 - p)).sqrt()),
            "{theta}°: {freq} vs {p}"
        );
        // With a line of sight for sure, the loss in dB is normal around the state's: its
        // mean and standard deviation are PL and σ.
        let mut s = model.states(&ORIGIN, &uav);
        s.los_probability = 1.0;
        let losses: Vec<f64> = (0..n)
            .map(|_| -Db::from_linear(s.sample(&mut rng)).0)
            .collect();
        let mean = losses.iter().sum::<f64>() / n as f64;
        let sd = (losses.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n as f64).sqrt();
        assert!(
            close(mean, s.los.path_loss_db, tolerance(s.los.sigma_db)),
            "{mean}"
        );
        assert!(close(sd, s.los.sigma_db, 0.02 * s.los.sigma_db), "{sd}");
        // And the mean gain of the mixture is the log-normal mean the model reports (urban's
        // σ of 4 and 6 dB: dense urban's 15 dB would need far more draws to average).
        let s = urban.states(&ORIGIN, &uav);
        let sampled = (0..n).map(|_| s.sample(&mut rng)).sum::<f64>() / n as f64;
        assert!(
            close(sampled / s.mean_gain(), 1.0, 0.05),
            "{theta}°: {sampled} vs {}",
            s.mean_gain()
        );
    }
}

/// The gains one link's block gives, with the large-scale stream and the fading stream each
/// fresh from `seed`.
fn block_of(config: ChannelConfig, count: usize, seed: u64) -> Vec<f64> {
    let model = config.build();
    let streams = RandomStreams::new(seed);
    let mut large = streams.stream(model.large_scale_stream().unwrap_or("none"));
    let mut fading = streams.stream("fading");
    let (ground, uav) = (Ground::new(120.0, 340.0), Aerial::new(400.0, 90.0, 150.0));
    let mut out = Vec::new();
    let draws = LinkDraws {
        large_scale: &mut large,
        fading: &mut fading,
    };
    let link = Link {
        ground: &ground,
        aerial: &uav,
    };
    model.sample_gains(
        link,
        draws,
        GainBlock {
            count,
            divisor: 3.5e-14,
        },
        &mut out,
    );
    out
}

#[test]
fn a_large_scale_model_changes_no_fading_draw() {
    // Each model draws its state and shadowing once per block from its own stream, and the
    // same fading factors |h|² multiply it: the gains of any two models differ by one factor
    // per block, and the first k gains of a block do not depend on how many are drawn.
    let configs: Vec<PathLossConfig> = vec![
        PathLossConfig::FreeSpace(FreeSpace::default()),
        PathLossConfig::AirToGround(AirToGround::default()),
        PathLossConfig::Tr36777(Tr36777::default()),
        PathLossConfig::Tr38811(Tr38811::default()),
    ];
    for fading in [Fading::Rayleigh, Fading::Rician { k_factor: 3.0 }] {
        let reference = block_of(
            ChannelConfig {
                path_loss: configs[0],
                fading,
            },
            16,
            17,
        );
        for &path_loss in &configs {
            let gains = block_of(ChannelConfig { path_loss, fading }, 16, 17);
            let factor = gains[0] / reference[0];
            for (g, r) in gains.iter().zip(&reference) {
                assert!(
                    close(g / r / factor, 1.0, 1e-12),
                    "{path_loss:?} {fading:?}"
                );
            }
            let fewer = block_of(ChannelConfig { path_loss, fading }, 5, 17);
            assert_eq!(fewer[..], gains[..5], "{path_loss:?}");
        }
    }
}

/// The table of models: every variant has a family in the catalogue, and every model of it
/// answers the interface — a label, its carrier, clean checks at its defaults, a channel
/// whose mean gain falls with distance — and reads back from its scenario form.
#[test]
fn every_model_of_the_table_answers_the_interface() {
    use ntnsim_models::channel::{ChannelConfig, Fading, PathLossConfig};
    let catalogue = PathLossConfig::catalogue(2e9);
    let variant = |m: &PathLossConfig| {
        let text = ron::to_string(m).expect("serialised");
        text.split('(').next().unwrap_or("").to_owned()
    };
    let mut variants: Vec<String> = catalogue.iter().map(variant).collect();
    variants.dedup();
    assert_eq!(variants, ["FreeSpace", "AirToGround", "Tr36777", "Tr38811"]);
    for m in &catalogue {
        assert!(!m.label().is_empty());
        let carrier = m.carrier_hz();
        assert!(carrier.is_none() || carrier == Some(2e9), "{}", m.label());
        let cfg = ChannelConfig {
            path_loss: *m,
            fading: Fading::Rayleigh,
        };
        assert!(
            cfg.validate().is_empty(),
            "{}: {:?}",
            m.label(),
            cfg.validate()
        );
        let channel = cfg.build();
        let near = channel.mean_gain(&Ground::new(0.0, 0.0), &Aerial::new(100.0, 0.0, 100.0));
        let far = channel.mean_gain(&Ground::new(0.0, 0.0), &Aerial::new(3000.0, 0.0, 100.0));
        assert!(near > far && far > 0.0, "{}: {near} {far}", m.label());
        let back: PathLossConfig = ron::from_str(&ron::to_string(m).expect("ron")).expect("back");
        assert_eq!(&back, m);
    }
}
