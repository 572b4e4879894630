//! The world under the standard's channels: a snapshot of one short trajectory under each
//! new model, the same results at any thread count, and a model that changes nothing but the
//! channel (the users walk and their tasks arrive as under the paper's).

use ntnsim_agents::Policy;
use ntnsim_agents::baselines::GreedyPolicy;
use ntnsim_agents::episode::run_episode;
use ntnsim_env::Env;
use ntnsim_models::atmosphere::Atmosphere;
use ntnsim_models::atmosphere::rain::Rain;
use ntnsim_models::channel::{
    AerialScenario, ElevationRule, NtnEnvironment, PathLossConfig, Tr36777, Tr38811,
};
use ntnsim_models::world::WorldConfig;
use serde::Serialize;

/// A small world (6 users, 2 UAVs at 250 m, 4 subchannels) with `path_loss` on the users'
/// links and `atmosphere` on the backhaul.
fn world(
    path_loss: PathLossConfig,
    atmosphere: Option<Atmosphere>,
    carrier_hz: f64,
) -> WorldConfig {
    let mut cfg = WorldConfig::default();
    cfg.users.count = 6;
    cfg.radio.subchannels = 4;
    cfg.tasks.tasks_per_user = 2;
    cfg.horizon_slots = 8;
    cfg.area.width_m = 800.0;
    cfg.area.height_m = 800.0;
    cfg.hap.position_m = [400.0, 400.0, 20_000.0];
    cfg.uavs.initial_altitude_m = 250.0;
    cfg.uavs.kinematics.altitude_max_m = 300.0;
    cfg.channel.path_loss = path_loss;
    cfg.hap.backhaul.atmosphere = atmosphere;
    cfg.hap.backhaul.carrier_hz = carrier_hz;
    cfg
}

/// The models: TR 36.777 UMa-AV, TR 38.811 dense urban (linear rule) with the reference
/// atmosphere on the backhaul, and TR 38.811 urban at 30 GHz with rain on both links.
fn models() -> Vec<(&'static str, WorldConfig)> {
    let rain = Atmosphere {
        rain: Some(Rain::default()),
        ..Atmosphere::default()
    };
    vec![
        (
            "tr36777_uma_av",
            world(
                PathLossConfig::Tr36777(Tr36777 {
                    scenario: AerialScenario::UmaAv,
                    carrier_hz: 2e9,
                }),
                None,
                2.4e9,
            ),
        ),
        (
            "tr38811_dense_urban",
            world(
                PathLossConfig::Tr38811(Tr38811 {
                    environment: NtnEnvironment::DenseUrban,
                    elevation_rule: ElevationRule::Linear,
                    ..Tr38811::default()
                }),
                Some(Atmosphere::default()),
                2.4e9,
            ),
        ),
        (
            "tr38811_ka_rain",
            world(
                PathLossConfig::Tr38811(Tr38811 {
                    carrier_hz: 30e9,
                    atmosphere: Some(rain),
                    ..Tr38811::default()
                }),
                Some(rain),
                30e9,
            ),
        ),
    ]
}

/// Six significant digits: what survives a libm that differs in the last bit.
fn r6(x: f64) -> f64 {
    if x == 0.0 || !x.is_finite() {
        return x;
    }
    let scale = 10f64.powi(5 - x.abs().log10().floor() as i32);
    (x * scale).round() / scale
}

#[derive(Serialize, PartialEq, Debug)]
struct Slot {
    slot: u64,
    slot_aoi: Vec<u64>,
    users_xy: Vec<(f64, f64)>,
    uavs_xyz: Vec<(f64, f64, f64)>,
    backhaul_mbps: Vec<f64>,
    bits: [u64; 5],
}

fn trajectory(cfg: &WorldConfig, seed: u64, policy: &mut dyn Policy) -> (Vec<Slot>, String) {
    let mut env = Env::new(cfg.clone()).unwrap();
    let mut slots = Vec::new();
    run_episode(&mut env, policy, seed, |env, step| {
        let w = env.world();
        let b = w.bits_breakdown();
        slots.push(Slot {
            slot: step.info.slot,
            slot_aoi: w.users().iter().map(|u| u.slot_age.get()).collect(),
            users_xy: w
                .users()
                .iter()
                .map(|u| (r6(u.mobility.position.x), r6(u.mobility.position.y)))
                .collect(),
            uavs_xyz: w
                .uavs()
                .iter()
                .map(|u| (r6(u.position.x), r6(u.position.y), r6(u.position.z)))
                .collect(),
            backhaul_mbps: w
                .uavs()
                .iter()
                .map(|u| r6(u.backhaul_rate_bps / 1e6))
                .collect(),
            bits: [
                b.generated,
                b.at_users,
                b.in_uav_buffers,
                b.at_hap,
                b.computed,
            ],
        });
    })
    .unwrap();
    (slots, env.fingerprint().unwrap().hex())
}

#[test]
fn trajectory_snapshots_under_the_standard_channels() {
    insta::with_settings!({prepend_module_to_snapshot => false, snapshot_path => "../../../snapshots/agents"}, {
        for (name, cfg) in models() {
            let (slots, fingerprint) = trajectory(&cfg, 2026, &mut GreedyPolicy::default());
            insta::assert_yaml_snapshot!(format!("channel_{name}"), slots);
            insta::assert_snapshot!(format!("channel_{name}_fingerprint"), fingerprint);
        }
    });
}

#[test]
fn results_do_not_depend_on_the_thread_count() {
    for (name, cfg) in models() {
        let seeds: Vec<u64> = (0..4).collect();
        let alone: Vec<String> = seeds
            .iter()
            .map(|&s| trajectory(&cfg, s, &mut GreedyPolicy::default()).1)
            .collect();
        let together: Vec<String> = std::thread::scope(|scope| {
            let handles: Vec<_> = seeds
                .chunks(2)
                .map(|chunk| {
                    let cfg = &cfg;
                    scope.spawn(move || {
                        chunk
                            .iter()
                            .map(|&s| trajectory(cfg, s, &mut GreedyPolicy::default()).1)
                            .collect::<Vec<_>>()
                    })
                })
                .collect();
            handles
                .into_iter()
                .flat_map(|h| h.join().unwrap())
                .collect()
        });
        assert_eq!(alone, together, "{name}");
    }
}

#[test]
fn a_channel_model_changes_nothing_but_the_channel() {
    // The users' walks come from their mobility streams, which no channel touches: the same
    // positions slot by slot under the paper's channel and the standard's.
    let (paper, _) = trajectory(
        &world(PathLossConfig::FreeSpace(Default::default()), None, 2.4e9),
        7,
        &mut GreedyPolicy::default(),
    );
    for (name, cfg) in models() {
        let (other, _) = trajectory(&cfg, 7, &mut GreedyPolicy::default());
        let walks = |t: &[Slot]| t.iter().map(|s| s.users_xy.clone()).collect::<Vec<_>>();
        assert_eq!(walks(&paper), walks(&other), "{name}");
        assert_ne!(paper, other, "{name}: the channel changed nothing at all");
    }
}
