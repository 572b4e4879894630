//! What the paper says of its own methods and the baselines, and of the trajectory, as data:
//! the claims the report checks beside section V's sweeps ([`super::list`]).

use serde_json::json;

use ntnsim_experiment::scenario::PolicySpec;

use super::check::{Point, Test};
use super::list::{CLAIM_USERS, change, claim, size, sweep_claims};
use super::{Claim, Source};

/// The paper's methods, where the report has them: the full-action learners (every output
/// one of the paper's decisions, over the resource optimiser; `docs/full-action.md`).
#[derive(Debug, Clone, Default)]
pub struct Methods {
    /// MADDPG, training seed 1's last actor (the figures').
    pub maddpg: Option<PolicySpec>,
    /// P2P-VFRL, the same way.
    pub vfrl: Option<PolicySpec>,
    /// MADDPG's last actor of every training seed found (its rows', made by each run).
    pub maddpg_runs: Vec<PolicySpec>,
    /// P2P-VFRL's, the same way.
    pub vfrl_runs: Vec<PolicySpec>,
}

/// The trajectory figure's test, played by `policy` (none: the claims policy): flying at the
/// paper's 50 m/s against UAVs held at their start, 20 users.
fn trajectory_test(policy: Option<&PolicySpec>) -> Test {
    let mut still = Point::at(20, &[("world.uavs.kinematics.v_max_m_per_s", json!(0.0))]);
    let mut flying = Point::at(20, &[]);
    if let Some(p) = policy {
        (still, flying) = (still.by(p), flying.by(p));
    }
    change(still, flying, true)
}

/// The trajectory figure's claim, flown as `by` says.
fn trajectory(id: &str, by: &str, test: Test) -> Claim {
    claim(
        id,
        format!(
            "the UAV-BSs move to cover the users: flying (50 m/s) below UAVs held at their start (20 users, Fig. trajectory), {by}"
        ),
        "moving helps",
        Source::Results,
        test,
    )
}

/// The trajectory figure: flown by the optimiser's own decision (and by MaxAge's centroid
/// rule, a fixed plan).
fn coverage_claims() -> Vec<Claim> {
    vec![
        trajectory(
            "trajectory",
            "the optimiser flying by its own decision",
            trajectory_test(Some(&OPTIMISER)),
        ),
        trajectory(
            "trajectory_centroid",
            "MaxAge flying the centroid rule (a fixed plan, no decision)",
            trajectory_test(None),
        ),
    ]
}

/// The resource optimiser: the classical policy that allocates power and flies.
const OPTIMISER: PolicySpec = PolicySpec::built_in("optimiser");

/// A policy against its Baseline 1 at the claims' user count.
fn against_full_power_test(p: &PolicySpec) -> Test {
    let base = Point::at(CLAIM_USERS, &[]);
    Test::AgainstFullPower {
        full: base.by(&full(p)),
        policy: base.by(p),
    }
}

/// What a policy that allocates power does against its Baseline 1 (`runs`: as the row says).
fn against_full_power(id: &str, name: &str, runs: &str, test: Test) -> Claim {
    claim(
        &format!("b1_{id}"),
        format!(
            "{name} allocates power better than its Baseline 1 (full power), users' power 0.2 W{runs}"
        ),
        "lower AoI",
        Source::Results,
        test,
    )
}

fn full(p: &PolicySpec) -> PolicySpec {
    PolicySpec::FullPowerOf(Box::new(p.clone()))
}

/// A method's training runs, as its rows play them: every run found when there are two or
/// more ([`Test::OverRuns`]), else the figures' actor alone.
struct Runs<'a> {
    figures: &'a PolicySpec,
    all: &'a [PolicySpec],
}

impl Runs<'_> {
    /// `test` made by each run, or by the figures' actor.
    fn test(&self, test: impl Fn(&PolicySpec) -> Test) -> Test {
        if self.all.len() >= 2 {
            Test::OverRuns(self.all.iter().map(test).collect())
        } else {
            test(self.figures)
        }
    }

    /// What a row's text adds: which runs it pools.
    fn says(&self) -> String {
        if self.all.len() >= 2 {
            format!(", every training run ({})", self.all.len())
        } else {
            String::new()
        }
    }
}

/// What the paper says of one of its methods: against Baseline 1, Baseline 2, the CSI and
/// the trajectory.
fn one_method_claims(name: &str, runs: &Runs) -> Vec<Claim> {
    let base = Point::at(CLAIM_USERS, &[]);
    let csi = Point::at(CLAIM_USERS, &[("world.csi.sigma_e", json!(0.2))]);
    let id = name.to_lowercase().replace('-', "");
    let says = runs.says();
    vec![
        against_full_power(&id, name, &says, runs.test(against_full_power_test)),
        claim(
            &format!("b2_{id}"),
            format!("{name} beats Baseline 2 (Fixed), 10⁶-bit tasks{says}"),
            "lower AoI",
            Source::Caption,
            runs.test(|p| {
                change(
                    size(1_000_000, true).by(p),
                    size(1_000_000, false).by(p),
                    true,
                )
            }),
        ),
        claim(
            &format!("csi_{id}"),
            format!("{name}: AoI grows with the CSI uncertainty 0 → 20 %{says}"),
            "grows",
            Source::Results,
            runs.test(|p| change(base.by(p), csi.by(p), false)),
        ),
        trajectory(
            &format!("trajectory_{id}"),
            &format!("{name} flying by its own decision{says}"),
            runs.test(|p| trajectory_test(Some(p))),
        ),
    ]
}

/// The two methods compared (every training run of each), and Baseline 1's trend with the
/// users and in the abstract.
fn comparison_claims(m: &Methods) -> Vec<Claim> {
    let base = Point::at(CLAIM_USERS, &[]);
    let mut all = Vec::new();
    if !m.maddpg_runs.is_empty() && !m.vfrl_runs.is_empty() {
        let at = |runs: &[PolicySpec]| runs.iter().map(|p| base.by(p)).collect();
        all.push(claim(
            "maddpg_vfrl",
            "MADDPG ahead of P2P-VFRL: P2P-VFRL's AoI above MADDPG's (perfect CSI, every training run)".into(),
            "+16 % (a −16 % gap)",
            Source::Table,
            Test::GroupChange {
                from: at(&m.maddpg_runs),
                to: at(&m.vfrl_runs),
                falls: false,
                paper: Some(16.0),
            },
        ));
    }
    let maddpg = m.maddpg.as_ref().map(|figures| Runs {
        figures,
        all: &m.maddpg_runs,
    });
    let says = maddpg.as_ref().map(Runs::says).unwrap_or_default();
    let b1_users = match &maddpg {
        Some(runs) => runs.test(|p| Test::FullPowerLossGrows {
            small: (Point::at(10, &[]).by(&full(p)), Point::at(10, &[]).by(p)),
            large: (base.by(&full(p)), base.by(p)),
        }),
        None => Test::Untestable("no MADDPG policy was given (`--learned`)"),
    };
    all.push(claim(
        "b1_users",
        format!("…and MADDPG's gain over Baseline 1 grows with the users (interference){says}"),
        "grows",
        Source::Results,
        b1_users,
    ));
    let marginal = |p: &PolicySpec| Test::Marginal {
        full: base.by(&full(p)),
        policy: base.by(p),
        within_percent: 2.0,
    };
    all.push(claim(
        "b1_marginal",
        format!(
            "power allocation has a marginal effect against full power (the abstract; §V says it wins): {} within ± 2 % of its Baseline 1{says}",
            if m.maddpg.is_some() { "MADDPG" } else { "the optimiser" }
        ),
        "marginal",
        Source::Abstract,
        maddpg.as_ref().map_or_else(|| marginal(&OPTIMISER), |runs| runs.test(marginal)),
    ));
    all
}

/// Table `tab:performancereward`'s CSI rows: the convergence trainings measure them
/// ([`crate::convergence::claim_outcomes`]), in the reproduction setup; untestable elsewhere.
fn table_rows() -> Vec<Claim> {
    let paper_size = "no training of the paper's methods was made in this setup: the table's rows are measured by the convergence trainings (`--trainings`), made in the reproduction setup";
    [
        (
            "t_m10",
            "MADDPG with 10 % CSI error against MADDPG with perfect CSI",
            "−5 %",
        ),
        (
            "t_m20",
            "MADDPG with 20 % CSI error against MADDPG with perfect CSI",
            "−25 %",
        ),
        (
            "t_v10",
            "P2P-VFRL with 10 % CSI error against MADDPG with perfect CSI",
            "−35 %",
        ),
        (
            "t_v20",
            "P2P-VFRL with 20 % CSI error against MADDPG with perfect CSI",
            "−38 %",
        ),
        (
            "t_trend",
            "the learned AoI worsens with the CSI error (the table's trend)",
            "worsens",
        ),
    ]
    .into_iter()
    .map(|(id, text, paper)| {
        claim(
            id,
            text.into(),
            paper,
            Source::Table,
            Test::Untestable(paper_size),
        )
    })
    .collect()
}

/// What the paper says of its own methods and the baselines.
fn method_claims(m: &Methods) -> Vec<Claim> {
    let mut all = coverage_claims();
    all.push(against_full_power(
        "optimiser",
        "the resource optimiser",
        "",
        against_full_power_test(&OPTIMISER),
    ));
    let methods = [
        ("MADDPG", &m.maddpg, &m.maddpg_runs),
        ("P2P-VFRL", &m.vfrl, &m.vfrl_runs),
    ];
    for (name, figures, all_runs) in methods {
        if let Some(figures) = figures {
            let runs = Runs {
                figures,
                all: all_runs,
            };
            all.extend(one_method_claims(name, &runs));
        }
    }
    all.extend(comparison_claims(m));
    all.extend(table_rows());
    all
}

/// Every claim the report checks.
pub fn report_claims(methods: &Methods) -> Vec<Claim> {
    let mut all = sweep_claims();
    all.extend(method_claims(methods));
    all
}
