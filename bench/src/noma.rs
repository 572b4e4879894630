//! `ntnsim bench noma`: the uplink NOMA rate computation, all users scheduled up to the caps.

use std::hint::black_box;
use std::time::Instant;

use ntnsim_engine::{RandomStreams, StreamRng};
use ntnsim_models::channel::{Fading, FreeSpace, LargeScale};
use ntnsim_models::geometry::{Aerial, Ground};
use ntnsim_models::ids::{SubchannelId, UavId, UserId};
use ntnsim_models::noma::{GridError, NomaGrid, NomaParams, NomaSolver, SicOrder, Transmission};
use ntnsim_models::units::{Dbm, noise_power_w};
use rand::RngExt;
use serde::{Deserialize, Serialize};

use super::{MachineInfo, median};

/// What one `bench noma` invocation measured.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct NomaReport {
    /// Users in the world.
    pub users: usize,
    /// UAVs.
    pub uavs: usize,
    /// Subchannels per UAV.
    pub subchannels: usize,
    /// Transmissions scheduled (user-subchannel pairs).
    pub links: usize,
    /// Solver calls per timed run.
    pub calls: u64,
    /// Timed runs.
    pub runs: usize,
    /// Median seconds of one run.
    pub seconds: f64,
    /// Calls per second of the median run.
    pub calls_per_sec: f64,
    /// Nanoseconds per call of the median run.
    pub ns_per_call: f64,
    /// The machine.
    pub machine: MachineInfo,
}

/// Errors of the NOMA benchmark.
#[derive(Debug, thiserror::Error)]
pub enum NomaBenchError {
    /// The arguments are out of range.
    #[error("{0}")]
    Argument(String),
    /// The grid refused a transmission.
    #[error(transparent)]
    Grid(#[from] GridError),
}

const USERS_PER_CELL: usize = 4;
const SUBCHANNELS_PER_USER: usize = 2;

/// Builds the benchmark's grid: user `m` is served by UAV `m mod U`; each UAV fills its
/// subchannels round-robin, two subchannels per user and four users per subchannel, until
/// full. Users stand uniformly in a 2 km square, UAVs on a ring at 400 m; gains are β0/d²
/// with Rayleigh fading, to the serving UAV and to every other one.
pub fn paper_like_grid(
    users: usize,
    uavs: usize,
    subchannels: usize,
    seed: u64,
) -> Result<NomaGrid, NomaBenchError> {
    if users == 0 || uavs == 0 || subchannels == 0 {
        return Err(NomaBenchError::Argument(
            "--users, --uavs and --subchannels must be at least 1".into(),
        ));
    }
    // The counts fit their ids, so every index below them does.
    if UavId::from_index(uavs).is_none()
        || SubchannelId::from_index(subchannels).is_none()
        || UserId::from_index(users).is_none()
    {
        return Err(NomaBenchError::Argument(
            "--users, --uavs or --subchannels is too large for an id".into(),
        ));
    }
    let streams = RandomStreams::new(seed);
    let mut place = streams.stream("init");
    let mut fading = streams.stream("fading");
    let positions: Vec<Ground> = (0..users)
        .map(|_| {
            Ground::new(
                place.random::<f64>() * 2000.0,
                place.random::<f64>() * 2000.0,
            )
        })
        .collect();
    let uav_positions: Vec<Aerial> = (0..uavs)
        .map(|u| {
            let angle = std::f64::consts::TAU * u as f64 / uavs as f64;
            Aerial::new(
                1000.0 + 500.0 * angle.cos(),
                1000.0 + 500.0 * angle.sin(),
                400.0,
            )
        })
        .collect();
    // Free space with Rayleigh fading, the paper's channel, one gain at a time.
    let free_space = FreeSpace::default();
    let channel = |ground: &Ground, uav: &Aerial, rng: &mut StreamRng| {
        free_space.mean_gain(ground, uav) * Fading::Rayleigh.sample(rng)
    };
    let sigma2 = noise_power_w(Dbm(-174.0), 10e6 / subchannels as f64);
    let mut grid = NomaGrid::new(uavs, subchannels, USERS_PER_CELL)?;
    let capacity = subchannels * USERS_PER_CELL;
    let mut links_of_uav = vec![0usize; uavs];
    for (m, ground) in positions.iter().enumerate() {
        let u = m % uavs;
        for _ in 0..SUBCHANNELS_PER_USER {
            let link = links_of_uav[u];
            if link >= capacity {
                break;
            }
            links_of_uav[u] += 1;
            let n = link % subchannels;
            let own = channel(ground, &uav_positions[u], &mut fading) / sigma2;
            let tx = Transmission {
                user: UserId::at(m),
                power_w: 0.1,
                gain_est: own,
                gain_plan: own,
                gain_true: own,
            };
            let fading = &mut fading;
            grid.push(UavId::at(u), SubchannelId::at(n), tx, |v| {
                let g = channel(ground, &uav_positions[v.index()], fading) / sigma2;
                (g, g)
            })?;
        }
    }
    Ok(grid)
}

/// Times `calls` solver calls, `runs` times, on [`paper_like_grid`].
pub fn run(
    users: usize,
    uavs: usize,
    subchannels: usize,
    calls: u64,
    runs: usize,
) -> Result<NomaReport, NomaBenchError> {
    if calls == 0 || runs == 0 {
        return Err(NomaBenchError::Argument(
            "--calls and --runs must be at least 1".into(),
        ));
    }
    let grid = paper_like_grid(users, uavs, subchannels, 1)?;
    let params = NomaParams {
        subchannel_bandwidth_hz: 10e6 / subchannels as f64,
        order: SicOrder::AscendingGain,
        inter_cell_interference: true,
    };
    let mut solver = NomaSolver::new();
    solver.solve(&grid, &params);
    let mut run_seconds = Vec::with_capacity(runs);
    for _ in 0..runs {
        let start = Instant::now();
        for _ in 0..calls {
            black_box(solver.solve(black_box(&grid), &params));
        }
        run_seconds.push(start.elapsed().as_secs_f64());
    }
    let seconds = median(&run_seconds).unwrap_or(f64::NAN);
    Ok(NomaReport {
        users,
        uavs,
        subchannels,
        links: grid.len(),
        calls,
        runs,
        seconds,
        calls_per_sec: calls as f64 / seconds,
        ns_per_call: seconds * 1e9 / calls as f64,
        machine: MachineInfo::current(),
    })
}
