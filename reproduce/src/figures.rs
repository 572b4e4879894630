//! What `ntnsim reproduce` runs: every figure of the paper's section V, in each setup, as
//! paired sweeps (`seeds: PerReplication`) over the figure's parameter, the user counts
//! 10/20/30/40 and the policies compared.
//!
//! Three setups. **calibrated**: the reproduction setup, the reading of what the paper leaves
//! open that reproduces the most of its section V (`ntnsim reproduce --calibrate`;
//! `scenarios/paper_calibrated.ron`). **model**: MODEL.md's decision (a 2 km × 2 km area) and
//! **literal**: the paper's setup text as written (200 km × 200 km), both kept as sensitivity
//! rows. Each figure's x values are the paper's where it states them; where it does not, the
//! figure says so ([`Figure::range_note`]).

use serde_json::{Value, json};

use ntnsim_experiment::scenario::{
    Axis, PolicySpec, Scenario, ScenarioError, SeedScheme, SweepSpec,
};

/// The paper's scenario, the base of every experiment.
pub const PAPER_SCENARIO: &str = include_str!("../../scenarios/paper.ron");

/// The user counts of every figure (the paper's curves).
pub const USER_COUNTS: [u32; 4] = [10, 20, 30, 40];

/// The master seed of the report's runs (replication `r` on `derive_seed(3, r)`): apart from
/// the calibration's (2) and from the trainings' episodes (the paper scenario's seed, 1), so
/// the setup is chosen and the policies are trained on other seeds than they are reported on.
pub const REPORT_MASTER: u64 = 3;

/// Which setup an experiment runs in.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Setup {
    /// The reproduction setup the calibration chose (`scenarios/paper_calibrated.ron`).
    Calibrated,
    /// MODEL.md's paper scenario, 2 km × 2 km.
    Model,
    /// The paper's setup text, 200 km × 200 km.
    Literal,
}

/// Every setup, the reproduction's first.
pub const SETUPS: [Setup; 3] = [Setup::Calibrated, Setup::Model, Setup::Literal];

/// The reproduction setup, as `ntnsim reproduce --calibrate` wrote it.
pub const CALIBRATED_SCENARIO: &str = include_str!("../../scenarios/paper_calibrated.ron");

impl Setup {
    /// The short name used in folder names and tables.
    pub fn name(self) -> &'static str {
        match self {
            Setup::Calibrated => "calibrated",
            Setup::Model => "model",
            Setup::Literal => "literal",
        }
    }

    /// The setup's world: the paper scenario read the setup's way.
    pub fn scenario(self) -> Result<Scenario, ScenarioError> {
        let paper = Scenario::parse(PAPER_SCENARIO, "scenarios/paper.ron")?;
        match self {
            Setup::Calibrated => {
                let mut s = Scenario::parse(CALIBRATED_SCENARIO, "scenarios/paper_calibrated.ron")?;
                s.policy = paper.policy;
                Ok(s)
            }
            Setup::Model => Ok(paper),
            Setup::Literal => literal()
                .into_iter()
                .try_fold(paper, |s, (path, value)| s.with_override(path, value)),
        }
    }
}

/// One figure of section V.
pub struct Figure {
    /// Its id (folder and file names).
    pub id: &'static str,
    /// The paper's label and its caption, word for word (`Fig. LABEL: CAPTION`).
    pub paper: &'static str,
    /// The parameter on the x axis.
    pub axis: &'static str,
    /// The x axis' label.
    pub axis_label: &'static str,
    /// The x values in the paper's setups.
    pub values: &'static [f64],
    /// Parameters the paper fixes for this figure.
    pub fixed: fn() -> Vec<(&'static str, Value)>,
    /// Whether the figure compares the Elastic scheme with Baseline 2 (`world.mode`).
    pub modes: bool,
    /// Whether the figure compares with Baseline 1 (full power).
    pub baseline1: bool,
    /// Where the paper states no range for x: what ntnsim chose (the report marks it).
    pub range_note: Option<&'static str>,
}

fn nothing() -> Vec<(&'static str, Value)> {
    vec![]
}

/// Every figure, in the paper's order.
pub fn figures() -> Vec<Figure> {
    let mut all = computing_and_power();
    all.extend(tasks_radio_and_csi());
    all
}

/// Figs. fig:CPU and fig:power.
fn computing_and_power() -> Vec<Figure> {
    vec![
        Figure {
            id: "uav_cpu",
            paper: "Fig. fig:uav: Impact of UAV-BSs' computation capability (C_HAP^max = 5·10⁹ cycles)",
            axis: "world.uavs.cpu.cycles_per_slot",
            axis_label: "UAV CPU C_u^max (cycles per slot)",
            values: &[0.5e9, 1e9, 1.5e9, 2e9, 3e9],
            fixed: || vec![("world.hap.cpu.cycles_per_slot", json!(5e9))],
            modes: false,
            baseline1: false,
            range_note: None,
        },
        Figure {
            id: "hap_cpu",
            paper: "Fig. fig:HAP: Impact of HAP's computation capability (C_u^max = 10⁹ cycles)",
            axis: "world.hap.cpu.cycles_per_slot",
            axis_label: "HAP CPU C_HAP^max (cycles per slot)",
            values: &[2e9, 3.5e9, 5e9, 7.5e9, 10e9],
            fixed: || vec![("world.uavs.cpu.cycles_per_slot", json!(1e9))],
            modes: false,
            baseline1: false,
            range_note: None,
        },
        Figure {
            id: "user_power",
            paper: "Fig. fig:userp: Impact of users' transmission power",
            axis: "world.users.max_power_w",
            axis_label: "user power p_max (W)",
            values: &[0.1, 0.125, 0.15, 0.175, 0.2],
            fixed: nothing,
            modes: false,
            baseline1: true,
            range_note: None,
        },
        Figure {
            id: "uav_power",
            paper: "Fig. fig:uavp: Impact of UAV-BSs' transmission power",
            axis: "world.hap.backhaul.max_power_w",
            axis_label: "UAV backhaul power p_u^max (W)",
            values: &[0.1, 0.2, 0.3, 0.4, 0.5],
            fixed: nothing,
            modes: false,
            baseline1: true,
            range_note: Some(
                "the paper states no powers for this figure (\"by allocating larger transmission power\"): 0.1 → 0.5 W is ntnsim's choice",
            ),
        },
    ]
}

/// Figs. tasksize, subchannelimpact and uncertaintyimpact.
fn tasks_radio_and_csi() -> Vec<Figure> {
    vec![
        Figure {
            id: "task_size",
            paper: "Fig. tasksize: Comparing our two methods to Baseline 2 for different task sizes",
            axis: "world.tasks.size_bits",
            axis_label: "task size α (bits)",
            values: &[1e5, 2e5, 4e5, 6e5, 8e5, 1e6],
            fixed: nothing,
            modes: true,
            baseline1: false,
            range_note: None,
        },
        Figure {
            id: "subchannels",
            paper: "Fig. subchannelimpact: Impact of number of subchannels on AoI-based NTN performance",
            axis: "world.radio.subchannels",
            axis_label: "subchannels N",
            values: &[2.0, 4.0, 8.0, 12.0, 16.0],
            fixed: nothing,
            modes: false,
            baseline1: false,
            range_note: Some(
                "the paper states no range of N for this figure: 2 → 16 is ntnsim's choice",
            ),
        },
        Figure {
            id: "csi",
            paper: "Fig. uncertaintyimpact: Impact of uncertainty on network performance",
            axis: "world.csi.sigma_e",
            axis_label: "CSI uncertainty σ_e",
            values: &[0.0, 0.05, 0.1, 0.15, 0.2],
            fixed: nothing,
            modes: false,
            baseline1: false,
            range_note: None,
        },
    ]
}

/// The paper's literal setup: its 200 km × 200 km area, the HAP above the centre.
fn literal() -> Vec<(&'static str, Value)> {
    vec![
        ("world.area.width_m", json!(200_000.0)),
        ("world.area.height_m", json!(200_000.0)),
        (
            "world.hap.position_m",
            json!([100_000.0, 100_000.0, 20000.0]),
        ),
    ]
}

impl Figure {
    /// The scenario `setup` runs this figure in: the setup's world with the paper's fixed
    /// values of the figure.
    pub fn base(&self, setup: Setup) -> Result<Scenario, ScenarioError> {
        (self.fixed)()
            .into_iter()
            .try_fold(setup.scenario()?, |s, (path, value)| {
                s.with_override(path, value)
            })
    }

    /// The paper's caption alone: the chart's title.
    pub fn caption(&self) -> &'static str {
        self.paper.split_once(": ").map_or(self.paper, |(_, c)| c)
    }

    /// The x value as the scenario wants it (subchannels and task sizes are integers).
    pub fn x_json(&self, x: f64) -> Value {
        if self.axis.ends_with("subchannels") || self.axis.ends_with("size_bits") {
            json!(x.round() as u64)
        } else {
            json!(x)
        }
    }
}

/// How much of the full experiment to run.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Scale {
    /// Replications (paired seeds) per point.
    pub replications: u32,
    /// Slots per episode (the paper scenario's 200 unless quick).
    pub horizon_slots: Option<u64>,
    /// Only the first and last x value of each figure, and 10 and 40 users.
    pub reduced: bool,
}

/// The x values of `figure` at `scale` (every setup's the same).
pub fn xs(figure: &Figure, scale: Scale) -> Vec<f64> {
    let values = figure.values;
    if scale.reduced {
        vec![values[0], values[values.len() - 1]]
    } else {
        values.to_vec()
    }
}

/// The sweep of `figure` in `setup` over `policies`, at the figure's x values, for `users`
/// user counts, named `name`.
pub fn sweep_scenario(
    figure: &Figure,
    setup: Setup,
    users: &[u32],
    policies: &[PolicySpec],
    scale: Scale,
    name: &str,
) -> Result<Scenario, ScenarioError> {
    let mut s = figure.base(setup)?;
    if let Some(h) = scale.horizon_slots {
        s.world.horizon_slots = h;
    }
    s.name = name.to_owned();
    s.seed = REPORT_MASTER;
    s.description = format!(
        "ntnsim reproduce: {} ({} setup)",
        figure.paper,
        setup.name()
    );
    s.record.per_slot = false;
    s.record.plots = false;
    let xs = xs(figure, scale);
    let policies = policies
        .iter()
        .map(serde_json::to_value)
        .collect::<Result<Vec<Value>, _>>()
        .map_err(|e| ScenarioError::Override(e.to_string()))?;
    let mut axes = vec![
        Axis {
            path: figure.axis.to_owned(),
            values: xs.iter().map(|&x| figure.x_json(x)).collect(),
        },
        Axis {
            path: "world.users.count".to_owned(),
            values: users.iter().map(|&u| json!(u)).collect(),
        },
        Axis {
            path: "policy".to_owned(),
            values: policies,
        },
    ];
    if figure.modes {
        axes.push(Axis {
            path: "world.mode".to_owned(),
            values: vec![json!("Elastic"), json!("Fixed")],
        });
    }
    s.sweep = Some(SweepSpec {
        axes,
        replications: scale.replications,
        seeds: SeedScheme::PerReplication,
    });
    s.validate(name)?;
    Ok(s)
}
