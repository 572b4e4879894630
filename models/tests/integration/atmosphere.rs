//! The atmosphere's losses and the UAV → HAP link budget, against the ITU-R
//! recommendations' and the 3GPP tables' numbers and against numbers worked by hand.

use ntnsim_models::atmosphere::gases::{GasAbsorption, SurfaceAir};
use ntnsim_models::atmosphere::rain::{self, Polarization, Rain, RainPath};
use ntnsim_models::atmosphere::scintillation::{
    effective_diameter_m, fade_depth_db, wet_refractivity,
};
use ntnsim_models::atmosphere::{Atmosphere, AtmosphereAt, SlantPath};
use ntnsim_models::backhaul::BackhaulLink;
use ntnsim_models::geometry::Aerial;
use ntnsim_models::world::WorldConfig;

fn relative(a: f64, b: f64) -> f64 {
    (a / b - 1.0).abs()
}

/// TR 38.811 §6.6.4's reference atmosphere.
fn reference_air() -> SurfaceAir {
    Atmosphere::default().air()
}

#[test]
fn rain_coefficients_are_p838s() {
    // ITU-R P.838-3's own table of k and α (its Table 5): (f GHz, k_H, α_H, k_V, α_V).
    for (f, k_h, a_h, k_v, a_v) in [
        (1.0, 0.0000259, 0.9691, 0.0000308, 0.8592),
        (12.0, 0.02386, 1.1825, 0.02455, 1.1216),
        (20.0, 0.09164, 1.0568, 0.09611, 0.9847),
        (30.0, 0.2403, 0.9485, 0.2291, 0.9129),
    ] {
        let (kh, ah) = rain::coefficients(f, 0.0, Polarization::Horizontal);
        let (kv, av) = rain::coefficients(f, 0.0, Polarization::Vertical);
        for (got, want) in [(kh, k_h), (ah, a_h), (kv, k_v), (av, a_v)] {
            assert!(relative(got, want) < 2e-3, "{f} GHz: {got} vs {want}");
        }
        // Circular: k the mean, α weighted by k (eqs. (4)–(5) with τ = 45°).
        let (kc, ac) = rain::coefficients(f, 37.0, Polarization::Circular);
        assert!(relative(kc, (kh + kv) / 2.0) < 1e-12);
        assert!(relative(ac, (kh * ah + kv * av) / (kh + kv)) < 1e-12);
    }
}

#[test]
fn rain_attenuation_by_hand() {
    // 30 GHz, circular, 45° from a UAV 400 m up, R_0.01 = 30 mm/h, h_R = 3.36 km, 45° N.
    // k = (0.240308 + 0.229090)/2 = 0.234699, α = (0.240308·0.948457 + 0.229090·0.912923)
    //   /(2·0.234699) = 0.931115; γ = 0.234699·30^0.931115 = 5.57033 dB/km.
    // L_s = 2.96/sin 45° = 4.18607 km, L_G = 2.96 km;
    // r = 1/(1 + 0.78 √(2.96·5.57033/30) − 0.38(1 − e^−5.92)) = 0.833836;
    // ζ = atan(2.96/(2.96·0.833836)) = 50.18° > 45°: L_R = 2.96·0.833836/cos 45° = 3.49050 km;
    // χ = 0 (45° ≥ 36°); ν = 1/(1 + √sin45°·(31(1 − e^−45)·√(3.4905·5.57033)/30² − 0.45))
    //   = 1.334556; L_E = 4.65826 km; A_0.01 = 5.57033·4.65826 = 25.9481 dB.
    // p = 1 %: β = 0, exponent 0.655 + 0.033 ln 1 − 0.045 ln 25.9481 = 0.508476,
    //   A_1 = 25.9481·100^−0.508476 = 2.49548 dB; p = 0.1 %: 9.58551 dB.
    let rain = Rain::default();
    let path = RainPath {
        elevation_deg: 45.0,
        low_m: 400.0,
        high_m: 20_000.0,
    };
    let at_30 = rain::Coefficients::at(30.0);
    for (p, want) in [(0.01, 25.9481), (0.1, 9.58551), (1.0, 2.49548)] {
        let got = rain::attenuation_db(&rain, &at_30, path, p);
        assert!(relative(got, want) < 1e-5, "{p} %: {got} vs {want}");
    }
    // A path that ends below the rain height stops there; one above it sees no rain.
    let low = rain::attenuation_db(
        &rain,
        &at_30,
        RainPath {
            high_m: 1400.0,
            ..path
        },
        0.01,
    );
    assert!(low > 0.0 && low < 25.9481);
    let above = rain::attenuation_db(
        &rain,
        &at_30,
        RainPath {
            low_m: 4000.0,
            ..path
        },
        0.01,
    );
    assert_eq!(above, 0.0);
}

#[test]
fn zenith_gas_absorption_is_p676s() {
    // The zenith attenuation of P.676's reference atmosphere (7.5 g/m³) as TR 38.811
    // Figure 6.6.4-1 and P.676 Figure 6 plot it, read off at whole GHz (as ns-3 tabulates them
    // in three-gpp-propagation-loss-model.cc): Annex 2's approximation holds within 15 %.
    let air = reference_air();
    for (f, figure_db) in [
        (2.0, 0.035),
        (4.0, 0.039),
        (10.0, 0.053),
        (20.0, 0.25),
        (22.0, 0.4581),
        (30.0, 0.25),
        (35.0, 0.2907),
        (40.0, 0.40),
    ] {
        let z = GasAbsorption::new(f, &air).zenith_db();
        assert!(relative(z, figure_db) < 0.15, "{f} GHz: {z} vs {figure_db}");
    }
    // The water-vapour line at 22.235 GHz: more absorption there than 4 GHz either side.
    let z = |f| GasAbsorption::new(f, &air).zenith_db();
    assert!(z(22.235) > z(18.0) && z(22.235) > z(26.5));
    // Dry air absorbs nothing of the vapour's: ρ = 0 leaves oxygen alone.
    let dry = SurfaceAir {
        water_vapour_density_g_per_m3: 0.0,
        ..air
    };
    assert_eq!(GasAbsorption::new(22.235, &dry).water_vapour_db_per_km, 0.0);
}

#[test]
fn gas_absorption_on_the_paper_backhaul_by_hand() {
    // 2.4 GHz, reference air: γ_o = 0.00695615 dB/km, γ_w = 0.000330427 dB/km, h_o = 5.21931 km,
    // h_w = 1.66597 km. From 0.4 km to 20 km straight up:
    // 0.00695615·5.21931·(e^−0.076638 − e^−3.83192) + 0.000330427·1.66597·(e^−0.240101 − e^−12.005)
    //   = 0.0363063·(0.926225 − 0.021668) + 0.000550479·(0.786574 − 0.0000061) = 0.0332741 dB.
    let g = GasAbsorption::new(2.4, &reference_air());
    assert!(relative(g.oxygen_db_per_km, 0.006_956_15) < 1e-5, "{g:?}");
    assert!(relative(g.water_vapour_db_per_km, 0.000_330_427) < 1e-5);
    assert!(relative(g.oxygen_height_km, 5.219_31) < 1e-5);
    assert!(relative(g.water_vapour_height_km, 1.665_97) < 1e-5);
    assert!(relative(g.loss_db(0.4, 20.0, 19.6), 0.033_274_1) < 1e-5);
    // A slant path at 30° crosses the same columns over twice the length: twice the loss.
    assert!(relative(g.loss_db(0.4, 20.0, 39.2), 2.0 * 0.033_274_1) < 1e-5);
}

#[test]
fn scintillation_follows_tr38811s_table() {
    // TR 38.811 Table 6.6.6.2.1-1: the tropospheric scintillation at 20 GHz exceeded 1 % of
    // the time (Toulouse), 10° to 90°. P.618 §2.4.1 in the reference atmosphere
    // (N_wet = 3.732e5·9.97289/288.15² = 44.8255), a small antenna: within 30 %, and the
    // same fall with elevation (10° over 90°: 9.0 in the table).
    let table = [1.08, 0.48, 0.30, 0.22, 0.17, 0.13, 0.12, 0.12, 0.12];
    let air = reference_air();
    let n_wet = wet_refractivity(air.vapour_pressure_hpa(), air.temperature_k);
    assert!(relative(n_wet, 44.8255) < 1e-5, "{n_wet}");
    let aperture = effective_diameter_m(1.0, 20.0);
    let fade = |theta: f64| fade_depth_db(n_wet, 20.0, theta, aperture, 1.0);
    for (i, want) in table.into_iter().enumerate() {
        let theta = 10.0 * (i + 1) as f64;
        assert!(
            relative(fade(theta), want) < 0.3,
            "{theta}°: {} vs {want}",
            fade(theta)
        );
    }
    assert!(relative(fade(10.0) / fade(90.0), 1.08 / 0.12) < 0.1);
    // By hand at 90°: L = 2000/(√(1 + 2.35e-4) + 1) = 999.941 m; the isotropic aperture
    // √η D = λ/π = 0.00477135 m gives x = 1.22·0.00477135²·20/999.941 = 5.555e-7 and
    // g(x) = √(3.86·(x² + 1)^(11/12)·sin(11/6·atan(1/x)) − 7.08 x^(5/6)) = 0.999501;
    // σ = (0.0036 + 0.00448255)·20^(7/12)·g = 0.0463962·0.999501 = 0.0463731; a(1 %) = 3:
    // 0.139119 dB.
    assert!(relative(fade(90.0), 0.139_119) < 1e-5, "{}", fade(90.0));
    // A dish that averages the turbulence out sees none (x ≥ 7).
    assert_eq!(fade_depth_db(n_wet, 20.0, 90.0, 50.0, 1.0), 0.0);
}

#[test]
fn backhaul_rate_directly_below_the_hap() {
    // d = 20 000 − 400 = 19 600 m. c/(4π d f) = 299 792 458 / (4π · 19 600 · 2.4e9)
    //   = 299 792 458 / 5.91122e14 = 5.07158e-7, squared L_s = 2.57210e-13.
    // Received = 0.5 × 31.6228 × 2.57210e-13 = 4.06684e-12 W; noise k_B T B_h = 2.761298e-13 W;
    // SNR = 14.7280; R = 20e6 × log2(15.7280) = 20e6 × 3.97526 = 79.505 Mbit/s.
    let link = BackhaulLink::default();
    let (uav, hap) = (
        Aerial::new(0.0, 0.0, 400.0),
        Aerial::new(0.0, 0.0, 20_000.0),
    );
    assert!((link.rate_bps(0.5, &uav, &hap) / 1e6 - 79.505).abs() < 0.001);
    // With the reference atmosphere: gases 0.0332741 dB (above); scintillation through the
    // 1 km layer at 90°: the 15 dB antenna's √η D = (0.124914/π)·√31.6228 = 0.223594 m,
    // x = 1.22·0.223594²·2.4/999.941 = 1.4639e-4, g = 0.997761; σ = 0.00808255·2.4^(7/12)
    // ·0.997761 = 0.0134389; 3σ = 0.0403168 dB. SNR = 14.7280 / 10^0.00735909 = 14.48054,
    // R = 20e6 × log2(15.48054) = 79.048 Mbit/s.
    let with_air = BackhaulLink {
        atmosphere: Some(Atmosphere::default()),
        ..link
    };
    let prepared = with_air.prepare();
    let b = prepared.budget(&uav, &hap);
    assert!(
        relative(b.atmospheric.gases_db, 0.033_274_1) < 1e-4,
        "{b:?}"
    );
    assert!(relative(b.atmospheric.scintillation_db, 0.040_316_8) < 1e-4);
    assert_eq!(b.atmospheric.rain_db, 0.0);
    assert!((prepared.rate_bps(0.5, &uav, &hap) / 1e6 - 79.048).abs() < 0.001);
}

#[test]
fn backhaul_rate_from_ten_kilometres_aside() {
    // d = √(10 000² + 19 600²) = 22 003.6 m: L_s scales by (19 600 / 22 003.6)² = 0.793457,
    // SNR = 14.7280 × 0.793457 = 11.6860; R = 20e6 × log2(12.6860) = 20e6 × 3.66517 = 73.303 Mbit/s.
    let r = BackhaulLink::default().rate_bps(
        0.5,
        &Aerial::new(10_000.0, 0.0, 400.0),
        &Aerial::new(0.0, 0.0, 20_000.0),
    );
    assert!((r / 1e6 - 73.303).abs() < 0.001, "{r}");
}

#[test]
fn an_atmosphere_is_bounded_by_name() {
    let mut cfg = WorldConfig::default();
    cfg.hap.backhaul.carrier_hz = 60e9;
    cfg.hap.backhaul.atmosphere = Some(Atmosphere {
        water_vapour_density_g_per_m3: -1.0,
        exceedance_percent: 90.0,
        ..Atmosphere::default()
    });
    let paths: Vec<String> = cfg.validate().into_iter().map(|i| i.path).collect();
    assert_eq!(
        paths,
        [
            "hap.backhaul.atmosphere.water_vapour_density_g_per_m3",
            "hap.backhaul.atmosphere.exceedance_percent",
            "hap.backhaul.carrier_hz",
        ]
    );
    // A HAP so far off that a UAV sees it under 5° is refused with an atmosphere, not without.
    let mut cfg = WorldConfig::default();
    cfg.hap.position_m = [300_000.0, 0.0, 20_000.0];
    assert!(cfg.validate().is_empty());
    cfg.hap.backhaul.atmosphere = Some(Atmosphere::default());
    let issues = cfg.validate();
    assert_eq!(issues.len(), 1, "{issues:?}");
    assert_eq!(issues[0].path, "hap.position_m");
    assert!(
        issues[0].message.contains("at least 5° up"),
        "{}",
        issues[0]
    );
}

#[test]
fn a_path_below_the_turbulent_layer_has_no_scintillation() {
    // A ground user's link to a UAV 400 m up stays under P.618's 1 km layer.
    let a = AtmosphereAt::new(Atmosphere::default(), 20e9);
    let path = SlantPath {
        elevation_deg: 30.0,
        low_m: 0.0,
        high_m: 400.0,
        length_m: 800.0,
        effective_diameter_m: 0.01,
    };
    let l = a.losses(&path);
    assert_eq!(l.scintillation_db, 0.0);
    assert!(l.gases_db > 0.0 && l.gases_db < 0.2, "{l:?}");
    let through = a.losses(&SlantPath {
        high_m: 20_000.0,
        length_m: 39_200.0,
        ..path
    });
    assert!(through.scintillation_db > 0.0);
}
