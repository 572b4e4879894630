//! `ntnsim bench noma`: the uplink NOMA rate computation, all users scheduled up to the caps,
//! and beside it (`--reference numpy`) the same rates in vectorised numpy
//! (`bench/reference/numpy_noma.py`), run by [`crate::python`] on the same links and checked
//! against ntnsim's link by link.

use std::hint::black_box;
use std::time::Instant;

use ntnsim_engine::RandomStreams;
use ntnsim_models::channel::{Fading, FreeSpace, LargeScale};
use ntnsim_models::geometry::{Aerial, Ground};
use ntnsim_models::ids::{SubchannelId, UavId, UserId};
use ntnsim_models::noma::{
    GridError, LinkRate, NomaGrid, NomaParams, NomaSolver, SicOrder, Transmission,
};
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
    /// The numpy reference on the same links, when asked for (`--reference numpy`).
    #[serde(default)]
    pub reference: Option<NumpyReference>,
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

/// One link of the benchmark's grid as it was pushed, with its gains to every UAV (zero to
/// its own, as [`NomaGrid::push`] stores them): the numpy reference's input.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct GridLink {
    /// The serving UAV's index.
    pub uav: usize,
    /// The subchannel's index.
    pub subchannel: usize,
    /// The user's index.
    pub user: usize,
    /// Transmit power, W.
    pub power_w: f64,
    /// Estimated normalized gain to the serving UAV.
    pub gain_est: f64,
    /// The gain the rate is planned on.
    pub gain_plan: f64,
    /// True normalized gain to the serving UAV.
    pub gain_true: f64,
    /// Estimated gain to every UAV.
    pub cross_est: Vec<f64>,
    /// True gain to every UAV.
    pub cross_true: Vec<f64>,
}

/// The benchmark's grid as data: what [`grid_of`] pushes and the numpy reference lays out.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct GridLinks {
    /// UAVs.
    pub uavs: usize,
    /// Subchannels per UAV.
    pub subchannels: usize,
    /// Users per cell at most.
    pub cap: usize,
    /// `B_n`, Hz.
    pub subchannel_bandwidth_hz: f64,
    /// Whether other UAVs' users interfere.
    pub inter_cell_interference: bool,
    /// The links in the order they are pushed.
    pub links: Vec<GridLink>,
}

impl GridLinks {
    /// The solver's parameters for these links (the paper's ascending-gain SIC order).
    pub fn params(&self) -> NomaParams {
        NomaParams {
            subchannel_bandwidth_hz: self.subchannel_bandwidth_hz,
            order: SicOrder::AscendingGain,
            inter_cell_interference: self.inter_cell_interference,
        }
    }
}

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
    grid_of(&paper_like_links(users, uavs, subchannels, seed)?)
}

/// The grid of `links`, pushed in their order; a link whose ids or gains do not fit the grid
/// is refused.
pub fn grid_of(links: &GridLinks) -> Result<NomaGrid, NomaBenchError> {
    let mut grid = NomaGrid::new(links.uavs, links.subchannels, links.cap)?;
    for (i, link) in links.links.iter().enumerate() {
        let (Some(user), Some(uav), Some(subchannel)) = (
            UserId::from_index(link.user),
            UavId::from_index(link.uav),
            SubchannelId::from_index(link.subchannel),
        ) else {
            return Err(NomaBenchError::Argument(format!(
                "link {i}: an index beyond its id's range"
            )));
        };
        if link.cross_est.len() != links.uavs || link.cross_true.len() != links.uavs {
            return Err(NomaBenchError::Argument(format!(
                "link {i}: gains to {} UAVs, not {}",
                link.cross_est.len().min(link.cross_true.len()),
                links.uavs
            )));
        }
        let tx = Transmission {
            user,
            power_w: link.power_w,
            gain_est: link.gain_est,
            gain_plan: link.gain_plan,
            gain_true: link.gain_true,
        };
        grid.push(uav, subchannel, tx, |v| {
            (link.cross_est[v.index()], link.cross_true[v.index()])
        })?;
    }
    Ok(grid)
}

/// Refuses a size of zero or one too large for the ids.
fn check_size(users: usize, uavs: usize, subchannels: usize) -> Result<(), NomaBenchError> {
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
    Ok(())
}

/// The links of [`paper_like_grid`], as data.
pub fn paper_like_links(
    users: usize,
    uavs: usize,
    subchannels: usize,
    seed: u64,
) -> Result<GridLinks, NomaBenchError> {
    check_size(users, uavs, subchannels)?;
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
    let sigma2 = noise_power_w(Dbm(-174.0), 10e6 / subchannels as f64);
    let mut channel = |ground: &Ground, uav: &Aerial| {
        free_space.mean_gain(ground, uav) * Fading::Rayleigh.sample(&mut fading) / sigma2
    };
    let capacity = subchannels * USERS_PER_CELL;
    let mut links_of_uav = vec![0usize; uavs];
    let mut links = Vec::new();
    for (m, ground) in positions.iter().enumerate() {
        let u = m % uavs;
        for _ in 0..SUBCHANNELS_PER_USER {
            let link = links_of_uav[u];
            if link >= capacity {
                break;
            }
            links_of_uav[u] += 1;
            let own = channel(ground, &uav_positions[u]);
            // The other UAVs' gains in the order the grid asks for them.
            let cross: Vec<f64> = (0..uavs)
                .map(|v| {
                    if v == u {
                        0.0
                    } else {
                        channel(ground, &uav_positions[v])
                    }
                })
                .collect();
            links.push(GridLink {
                uav: u,
                subchannel: link % subchannels,
                user: m,
                power_w: 0.1,
                gain_est: own,
                gain_plan: own,
                gain_true: own,
                cross_est: cross.clone(),
                cross_true: cross,
            });
        }
    }
    Ok(GridLinks {
        uavs,
        subchannels,
        cap: USERS_PER_CELL,
        subchannel_bandwidth_hz: 10e6 / subchannels as f64,
        inter_cell_interference: true,
        links,
    })
}

/// The Python the numpy reference runs under when `NTNSIM_NUMPY_PYTHON` is unset.
pub const DEFAULT_PYTHON: &str = "python3";

/// The numpy reference to time beside the solver: under which Python, and how many calls a
/// run (a numpy call costs about a hundred of ntnsim's).
#[derive(Debug, Clone, Copy)]
pub struct NumpyJob<'a> {
    /// The Python with numpy.
    pub python: &'a str,
    /// Calls per timed run.
    pub calls: u64,
}

/// What the numpy script prints (`bench/reference/numpy_noma.py`).
#[derive(Debug, Clone, Deserialize)]
struct NumpyOutput {
    numpy: String,
    seconds_per_call: f64,
    rate_bps: Vec<f64>,
    sinr_plan: Vec<f64>,
    sinr_true: Vec<f64>,
    outage: Vec<bool>,
}

/// What the numpy reference measured, and how far its results are from ntnsim's.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct NumpyNoma {
    /// `numpy.__version__`.
    pub numpy: String,
    /// Calls per timed run.
    pub calls: u64,
    /// Calls per second of its median run.
    pub calls_per_sec: f64,
    /// ntnsim's calls per second over the reference's.
    pub speedup: f64,
    /// The largest relative difference between its rates or SINRs and ntnsim's, over every
    /// link: rounding (the sums run in another order), or the two computed different things.
    pub max_relative_difference: f64,
    /// Links whose outage flag differs from ntnsim's.
    pub outages_differ: usize,
}

/// The numpy reference's outcome: measured, or skipped with the reason.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum NumpyReference {
    /// The script ran.
    Measured(NumpyNoma),
    /// It could not run here; why.
    Skipped(String),
}

/// Times `calls` solver calls, `runs` times, on [`paper_like_grid`]; then, if asked, the numpy
/// reference on the same links.
pub fn run(
    users: usize,
    uavs: usize,
    subchannels: usize,
    (calls, runs): (u64, usize),
    numpy: Option<NumpyJob<'_>>,
) -> Result<NomaReport, NomaBenchError> {
    if calls == 0 || runs == 0 {
        return Err(NomaBenchError::Argument(
            "--calls and --runs must be at least 1".into(),
        ));
    }
    let links = paper_like_links(users, uavs, subchannels, 1)?;
    let grid = grid_of(&links)?;
    let params = links.params();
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
    let calls_per_sec = calls as f64 / seconds;
    let reference = numpy.map(|job| {
        let ours = solver.solve(&grid, &params);
        match measure_numpy(&links, (ours, calls_per_sec), job, runs) {
            Ok(r) => NumpyReference::Measured(r),
            Err(why) => NumpyReference::Skipped(why),
        }
    });
    Ok(NomaReport {
        users,
        uavs,
        subchannels,
        links: grid.len(),
        calls,
        runs,
        seconds,
        calls_per_sec,
        ns_per_call: seconds * 1e9 / calls as f64,
        reference,
        machine: MachineInfo::current(),
    })
}

/// Runs the numpy script on `links` and compares its results and speed with ours (the rates
/// and calls per second ntnsim measured).
fn measure_numpy(
    links: &GridLinks,
    (ours, our_calls_per_sec): (&[LinkRate], f64),
    job: NumpyJob<'_>,
    runs: usize,
) -> Result<NumpyNoma, String> {
    let input = serde_json::to_vec(links).map_err(|e| format!("the grid as JSON: {e}"))?;
    let args = [
        "--calls".to_owned(),
        job.calls.to_string(),
        "--runs".to_owned(),
        runs.to_string(),
    ];
    let out: NumpyOutput = crate::python::run_json(&crate::python::ScriptRun {
        name: "numpy",
        python: job.python,
        module: "numpy",
        install_hint: "pip install numpy, or set NTNSIM_NUMPY_PYTHON",
        text: include_str!("../reference/numpy_noma.py"),
        args: &args,
        stdin: &input,
    })?;
    let n = ours.len();
    if [
        out.rate_bps.len(),
        out.sinr_plan.len(),
        out.sinr_true.len(),
        out.outage.len(),
    ]
    .iter()
    .any(|&len| len != n)
    {
        return Err(format!(
            "the numpy script returned {} links' rates for {n} links",
            out.rate_bps.len()
        ));
    }
    let relative = |a: f64, b: f64| (a - b).abs() / a.abs().max(b.abs()).max(f64::MIN_POSITIVE);
    let mut max_relative_difference = 0.0f64;
    for (k, r) in ours.iter().enumerate() {
        for (a, b) in [
            (r.rate_bps, out.rate_bps[k]),
            (r.sinr_plan, out.sinr_plan[k]),
            (r.sinr_true, out.sinr_true[k]),
        ] {
            max_relative_difference = max_relative_difference.max(relative(a, b));
        }
    }
    let outages_differ = ours
        .iter()
        .zip(&out.outage)
        .filter(|(r, o)| r.outage != **o)
        .count();
    let calls_per_sec = 1.0 / out.seconds_per_call;
    Ok(NumpyNoma {
        numpy: out.numpy,
        calls: job.calls,
        calls_per_sec,
        speedup: our_calls_per_sec / calls_per_sec,
        max_relative_difference,
        outages_differ,
    })
}
