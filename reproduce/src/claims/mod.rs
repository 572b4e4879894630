//! The claims: every statement of the paper's section V, abstract and conclusion that a run
//! can test, each checked the same way in every setup and by the calibration. The rules,
//! written once here and applied by code:
//!
//! - **sign** ([`Verdict::of`]): a paired change **agrees** when it has the paper's sign beyond
//!   two standard errors, is **flat** within two, **opposite** beyond two the other way;
//!   **untestable** where no run here can test it (the reason is given).
//! - **magnitude** ([`magnitude_agrees`]): where the paper states a number, it **agrees** when
//!   the paper's number lies inside our 95 % interval (our change ± 1.96 s.e.).
//! - "roughly halves" is the ratio of the mean AoIs within 0.5 ± 0.1, its standard error by
//!   the delta method on the paired seeds (the paper gives no tolerance: ours); Baseline 2
//!   "fails" when under 1 % of its tasks complete ([`Verdict::of_share_failed`]); power
//!   allocation is "marginal" when the 95 % interval of its change from full power lies
//!   within ± 2 % (ours).
//! - "the HAP's CPU matters more" ([`check::Test::LargerFall`]) needs the HAP doubling to
//!   lower the AoI at all, then by more than the UAVs' doubling, paired.
//! - a row over several training runs ([`check::Test::GroupChange`]) takes its standard error
//!   from the spread of the runs' means, so the training seeds' spread is in it; a row a
//!   method makes with each of its training runs ([`check::Test::OverRuns`]) pools the runs'
//!   paired changes, the seeds' and the runs' spreads both in its standard error.
//!
//! The rows are grouped into findings ([`findings`]), which the headline counts.

pub mod check;
pub mod findings;
pub mod list;
pub mod methods;
pub mod outcome;
pub mod over_runs;
pub mod play;

use check::Test;

/// The policy the claims are measured with where the paper's own methods are not named: the
/// best classical scheduler of `ntnsim compare` (MaxAge).
pub const CLAIMS_POLICY: &str = "max_age";

/// How a measured trend compares with the paper's.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Verdict {
    /// The paper's sign, beyond two standard errors.
    Agrees,
    /// Within two standard errors of no change.
    Flat,
    /// The other sign, beyond two standard errors.
    Opposite,
    /// No run here can test it.
    Untestable,
}

impl Verdict {
    /// The word in the table.
    pub fn word(self) -> &'static str {
        match self {
            Verdict::Agrees => "agrees",
            Verdict::Flat => "flat",
            Verdict::Opposite => "opposite",
            Verdict::Untestable => "untestable",
        }
    }

    /// The verdict of a change `d ± se` the paper says is negative (`falls`) or positive.
    pub fn of(d: f64, se: f64, falls: bool) -> Verdict {
        let signed = if falls { -d } else { d };
        if signed.abs() <= 2.0 * se || !signed.is_finite() {
            Verdict::Flat
        } else if signed > 0.0 {
            Verdict::Agrees
        } else {
            Verdict::Opposite
        }
    }

    /// Baseline 2 "fails" at a task size when under 1 % of its tasks complete there (the
    /// paper: none is sent); `done` is the percentage that completed.
    pub fn of_share_failed(done: f64) -> Verdict {
        if done < 1.0 {
            Verdict::Agrees
        } else {
            Verdict::Opposite
        }
    }
}

/// The magnitude rule: the paper's number `paper` lies inside our 95 % interval `d ± 1.96 se`
/// (a normal interval: every cell has ≥ 30 paired seeds in the full run).
pub fn magnitude_agrees(paper: f64, d: f64, se: f64) -> bool {
    (paper - d).abs() <= 1.96 * se
}

/// Where a claim comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Source {
    /// Section V's text.
    Results,
    /// A figure's caption.
    Caption,
    /// The abstract.
    Abstract,
    /// The conclusion.
    Conclusion,
    /// Table `tab:performancereward`.
    Table,
}

impl Source {
    /// As the table names it.
    pub fn name(self) -> &'static str {
        match self {
            Source::Results => "§V",
            Source::Caption => "caption",
            Source::Abstract => "abstract",
            Source::Conclusion => "conclusion",
            Source::Table => "table",
        }
    }
}

/// One claim.
#[derive(Debug, Clone)]
pub struct Claim {
    /// A short id (the calibration's column, `scores.csv`).
    pub id: String,
    /// The paper's statement, as the report says it.
    pub text: String,
    /// The paper's number or word, as the table prints it.
    pub paper: String,
    /// Where the paper says it.
    pub source: Source,
    /// The test.
    pub test: Test,
}
