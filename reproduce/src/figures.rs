//! What `ntnsim reproduce` runs: every figure of the paper's section V, in each setup that
//! can reproduce it, as paired sweeps (`seeds: PerReplication`) over the figure's parameter,
//! the user counts 10/20/30/40 and the policies compared.
//!
//! Three setups. **literal**: the paper's setup text as written (a 200 km × 200 km area, the
//! HAP above its centre). **model**: MODEL.md's decision (a 2 km × 2 km area: at 200 km a user
//! tens of km from a UAV gets kbit/s, and a 10 Mbit task never finishes). **ours**: the
//! regimes ntnsim's own figure files chose so that the figure's resource is the bottleneck
//! (`scenarios/fig_*.ron`), kept as extra rows and labelled as ours. Each setup's x values are
//! the paper's where it states them.

use serde_json::{Value, json};

use ntnsim_experiment::scenario::{
    Axis, PolicySpec, Scenario, ScenarioError, SeedScheme, SweepSpec,
};

/// The paper's scenario, the base of every experiment.
pub const PAPER_SCENARIO: &str = include_str!("../../scenarios/paper.ron");

/// The user counts of every figure (the paper's curves).
pub const USER_COUNTS: [u32; 4] = [10, 20, 30, 40];

/// The user count the shipped learned policy (an MLP over the paper's flat layout) was
/// trained for.
pub const LEARNED_USERS: u32 = 40;

/// Which setup an experiment runs in.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Setup {
    /// The paper's setup text, 200 km × 200 km.
    Literal,
    /// MODEL.md's paper scenario, 2 km × 2 km.
    Model,
    /// ntnsim's regime for the figure (`scenarios/fig_*.ron`).
    Ours,
}

impl Setup {
    /// The short name used in folder names and tables.
    pub fn name(self) -> &'static str {
        match self {
            Setup::Literal => "literal",
            Setup::Model => "model",
            Setup::Ours => "ours",
        }
    }
}

/// A regime of ntnsim's own for one figure: the world of its `scenarios/fig_*.ron`.
pub struct Regime {
    /// What it is, for the report.
    pub label: &'static str,
    /// The scenario file's path, for messages.
    pub path: &'static str,
    /// The scenario file (its world is the regime's; its seed and sweep are not used).
    pub text: &'static str,
    /// Its x values: those of the file's first sweep axis (`tests/reproduce.rs` checks).
    pub values: &'static [f64],
}

/// One figure of section V.
pub struct Figure {
    /// Its id (folder and file names).
    pub id: &'static str,
    /// The paper's label and caption.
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
    /// ntnsim's regime for it, if any.
    pub ours: Option<Regime>,
}

fn nothing() -> Vec<(&'static str, Value)> {
    vec![]
}

const RADIO: &str = "radio-limited: 6 km × 6 km, UAV CPU 5·10⁹, HAP CPU 2·10¹⁰ cycles/slot";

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
            paper: "Fig. fig:uav: impact of the UAV-BSs' computation capability (C_HAP = 5·10⁹ cycles)",
            axis: "world.uavs.cpu.cycles_per_slot",
            axis_label: "UAV CPU C_u^max (cycles per slot)",
            values: &[0.5e9, 1e9, 1.5e9, 2e9, 3e9],
            fixed: || vec![("world.hap.cpu.cycles_per_slot", json!(5e9))],
            modes: false,
            baseline1: false,
            ours: None,
        },
        Figure {
            id: "hap_cpu",
            paper: "Fig. fig:HAP: impact of the HAP's computation capability (C_u = 10⁹ cycles)",
            axis: "world.hap.cpu.cycles_per_slot",
            axis_label: "HAP CPU C_HAP^max (cycles per slot)",
            values: &[2e9, 3.5e9, 5e9, 7.5e9, 10e9],
            fixed: || vec![("world.uavs.cpu.cycles_per_slot", json!(1e9))],
            modes: false,
            baseline1: false,
            ours: None,
        },
        Figure {
            id: "user_power",
            paper: "Fig. fig:userp: impact of the users' transmission power, against Baseline 1",
            axis: "world.users.max_power_w",
            axis_label: "user power p_max (W)",
            values: &[0.1, 0.125, 0.15, 0.175, 0.2],
            fixed: nothing,
            modes: false,
            baseline1: true,
            ours: Some(Regime {
                label: RADIO,
                path: "scenarios/fig_user_power.ron",
                text: include_str!("../../scenarios/fig_user_power.ron"),
                values: &[0.05, 0.1, 0.2, 0.4, 0.8],
            }),
        },
        Figure {
            id: "uav_power",
            paper: "Fig. fig:uavp: impact of the UAV-BSs' transmission power, against Baseline 1",
            axis: "world.hap.backhaul.max_power_w",
            axis_label: "UAV backhaul power p_u^max (W)",
            values: &[0.1, 0.2, 0.3, 0.4, 0.5],
            fixed: nothing,
            modes: false,
            baseline1: true,
            ours: Some(Regime {
                label: "backhaul-limited: UAV CPU 2·10⁸, HAP CPU 2·10¹⁰ cycles/slot",
                path: "scenarios/fig_uav_power.ron",
                text: include_str!("../../scenarios/fig_uav_power.ron"),
                values: &[0.0005, 0.001, 0.002, 0.005, 0.01, 0.05, 0.5],
            }),
        },
    ]
}

/// Figs. tasksize, subchannelimpact and uncertaintyimpact.
fn tasks_radio_and_csi() -> Vec<Figure> {
    vec![
        Figure {
            id: "task_size",
            paper: "Fig. tasksize: the Elastic scheme against Baseline 2 (Fixed) for different task sizes",
            axis: "world.tasks.size_bits",
            axis_label: "task size α (bits)",
            values: &[1e5, 2e5, 4e5, 6e5, 8e5, 1e6],
            fixed: nothing,
            modes: true,
            baseline1: false,
            ours: Some(Regime {
                label: "MODEL.md's setup, tasks of 2–20 Mbit (the paper's setup states 10 Mbit)",
                path: "scenarios/fig_task_size.ron",
                text: include_str!("../../scenarios/fig_task_size.ron"),
                values: &[2e6, 5e6, 10e6, 15e6, 20e6],
            }),
        },
        Figure {
            id: "subchannels",
            paper: "Fig. subchannelimpact: impact of the number of subchannels N (B_n = B/N)",
            axis: "world.radio.subchannels",
            axis_label: "subchannels N",
            values: &[2.0, 4.0, 8.0, 12.0, 16.0],
            fixed: nothing,
            modes: false,
            baseline1: false,
            ours: Some(Regime {
                label: RADIO,
                path: "scenarios/fig_subchannels.ron",
                text: include_str!("../../scenarios/fig_subchannels.ron"),
                values: &[2.0, 4.0, 8.0, 12.0, 16.0],
            }),
        },
        Figure {
            id: "csi",
            paper: "Fig. uncertaintyimpact: impact of the CSI uncertainty bound (0 to 20 %)",
            axis: "world.csi.sigma_e",
            axis_label: "CSI uncertainty σ_e",
            values: &[0.0, 0.05, 0.1, 0.15, 0.2],
            fixed: nothing,
            modes: false,
            baseline1: false,
            ours: Some(Regime {
                label: RADIO,
                path: "scenarios/fig_csi.ron",
                text: include_str!("../../scenarios/fig_csi.ron"),
                values: &[0.0, 0.05, 0.1, 0.15, 0.2],
            }),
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
    /// The setups this figure runs in.
    pub fn setups(&self) -> Vec<Setup> {
        let mut s = vec![Setup::Literal, Setup::Model];
        if self.ours.is_some() {
            s.push(Setup::Ours);
        }
        s
    }

    /// The x values in `setup`.
    pub fn values_in(&self, setup: Setup) -> &'static [f64] {
        match (setup, &self.ours) {
            (Setup::Ours, Some(r)) => r.values,
            _ => self.values,
        }
    }

    /// The scenario `setup` runs this figure in: the paper's with the paper's fixed values
    /// (and, for `literal`, its 200 km area), or the regime's own file, on the paper's seed.
    pub fn base(&self, setup: Setup) -> Result<Scenario, ScenarioError> {
        let paper = Scenario::parse(PAPER_SCENARIO, "scenarios/paper.ron")?;
        let overrides = match (setup, &self.ours) {
            (Setup::Ours, Some(r)) => {
                let mut s = Scenario::parse(r.text, r.path)?;
                s.seed = paper.seed;
                s.sweep = None;
                return Ok(s);
            }
            (Setup::Literal, _) => [literal(), (self.fixed)()].concat(),
            _ => (self.fixed)(),
        };
        overrides
            .into_iter()
            .try_fold(paper, |s, (path, value)| s.with_override(path, value))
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

/// The x values of `figure` in `setup` at `scale`.
pub fn xs(figure: &Figure, setup: Setup, scale: Scale) -> Vec<f64> {
    let values = figure.values_in(setup);
    if scale.reduced {
        vec![values[0], values[values.len() - 1]]
    } else {
        values.to_vec()
    }
}

/// The sweep of `figure` in `setup` over `policies`, at the x values `xs` (all of the setup's
/// if none), for `users` user counts, named `name`.
pub fn sweep_scenario(
    figure: &Figure,
    setup: Setup,
    xs: Option<&[f64]>,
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
    s.description = format!(
        "ntnsim reproduce: {} ({} setup)",
        figure.paper,
        setup.name()
    );
    s.record.per_slot = false;
    s.record.plots = false;
    let xs = xs.map_or_else(|| self::xs(figure, setup, scale), <[f64]>::to_vec);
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
