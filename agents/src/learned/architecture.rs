//! The networks' architecture (a scenario's `learn.architecture`): the paper's flat MLP, one
//! weight per input position, or the shared networks of [`super::shared`], which run at any
//! network size. [`Net`] is either, behind the one interface the trainers, the checkpoints
//! and the policies use.

use candle_core::{Result, Tensor, Var};
use ntnsim_engine::StreamRng;
use ntnsim_env::NetworkSize;
use serde::{Deserialize, Serialize};

use super::nets::{Mlp, Rows};
use super::shared::{Role, SharedNet};

/// Which networks the actors and critics are.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize, Default)]
pub enum Architecture {
    /// The paper's: fully connected over the flat vectors, hidden sizes `actor_hidden` and
    /// `critic_hidden`. Bound to the network size it was trained at.
    #[default]
    Mlp,
    /// Per-entity encoders and heads with weights shared across users, UAVs and subchannels
    /// (beyond the paper): one policy for every network size.
    Shared(SharedConfig),
}

/// The shared networks' settings.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SharedConfig {
    /// Units of every hidden layer and entity embedding (1 to 1024).
    pub hidden: usize,
}

impl Default for SharedConfig {
    fn default() -> Self {
        SharedConfig { hidden: 32 }
    }
}

/// An actor or a critic.
#[derive(Debug, Clone)]
pub enum Net {
    /// The paper's MLP.
    Mlp(Mlp),
    /// A shared network.
    Shared(SharedNet),
}

/// What a network is built for: its input and output sizes, and for a shared one the
/// network size and role.
#[derive(Debug, Clone, Copy)]
pub struct NetShape<'a> {
    /// The architecture.
    pub architecture: &'a Architecture,
    /// An MLP's hidden sizes.
    pub hidden: &'a [usize],
    /// Input values.
    pub input: usize,
    /// Output values.
    pub output: usize,
    /// Whether the output goes through `tanh` (an actor).
    pub tanh_output: bool,
    /// A shared network's role and network size.
    pub shared: Option<(Role, NetworkSize)>,
}

impl Net {
    /// A fresh network of `shape`, weights drawn from `rng`.
    pub fn new(shape: NetShape<'_>, rng: &mut StreamRng) -> Result<Net> {
        match (shape.architecture, shape.shared) {
            (Architecture::Mlp, _) => {
                let mut sizes = vec![shape.input];
                sizes.extend_from_slice(shape.hidden);
                sizes.push(shape.output);
                Ok(Net::Mlp(Mlp::new(&sizes, shape.tanh_output, rng)?))
            }
            (Architecture::Shared(c), Some((role, size))) => {
                Ok(Net::Shared(SharedNet::new(role, size, c.hidden, rng)?))
            }
            (Architecture::Shared(_), None) => {
                candle_core::bail!("a shared network needs the network size")
            }
        }
    }

    /// What kind of network it is (`mlp`, or a shared network's role: `uav`, `hap`,
    /// `critic`): P2P-VFRL averages variables within a kind.
    pub fn kind(&self) -> &'static str {
        match self {
            Net::Mlp(_) => "mlp",
            Net::Shared(s) => match s.role() {
                Role::Uav(_) => "uav",
                Role::Hap => "hap",
                Role::Critic => "critic",
            },
        }
    }

    /// The network on a batch of inputs `[batch, in]`.
    pub fn forward(&self, x: &Tensor) -> Result<Tensor> {
        self.forward_rows(x, Rows::Batch)
    }

    /// The network on `worlds` independent worlds' inputs `[worlds, in]`, stacked in world
    /// order: each output row is, bit for bit, what [`Net::forward`] gives that world's row
    /// alone (batched evaluation, [`crate::lockstep`]).
    pub fn forward_worlds(&self, x: &Tensor, worlds: usize) -> Result<Tensor> {
        self.forward_rows(x, Rows::Worlds(worlds))
    }

    fn forward_rows(&self, x: &Tensor, rows: Rows) -> Result<Tensor> {
        match self {
            Net::Mlp(m) => m.forward_rows(x, rows),
            Net::Shared(s) => s.forward_rows(x, rows),
        }
    }

    /// The MLPs it is made of, each with its name under the network's prefix (`""` for the
    /// paper's single MLP, whose tensor names are kept as they always were).
    pub(crate) fn mlps(&self) -> Vec<(&str, &Mlp)> {
        match self {
            Net::Mlp(m) => vec![("", m)],
            Net::Shared(s) => s.parts().iter().map(|(n, m)| (*n, m)).collect(),
        }
    }

    /// Every variable, part by part, layer by layer, weight before bias.
    pub fn vars(&self) -> Vec<&Var> {
        self.mlps()
            .into_iter()
            .flat_map(|(_, m)| m.vars())
            .collect()
    }

    /// Every variable with its name under `prefix`, in [`Net::vars`] order.
    pub(crate) fn named_vars(&self, prefix: &str) -> Vec<(String, &Var)> {
        self.mlps()
            .into_iter()
            .flat_map(|(name, m)| {
                let p = if name.is_empty() {
                    prefix.to_owned()
                } else {
                    format!("{prefix}.{name}")
                };
                m.named_vars(&p)
            })
            .collect()
    }

    /// A deep copy (a target network).
    pub(crate) fn duplicate(&self) -> Result<Net> {
        Ok(match self {
            Net::Mlp(m) => Net::Mlp(m.duplicate()?),
            Net::Shared(s) => {
                let parts = s
                    .parts()
                    .iter()
                    .map(|(_, m)| m.duplicate())
                    .collect::<Result<Vec<_>>>()?;
                Net::Shared(s.with_parts(parts)?)
            }
        })
    }

    /// `self ← τ·source + (1 − τ)·self`, variable by variable.
    pub fn soft_update_from(&self, source: &Net, tau: f64) -> Result<()> {
        for ((_, t), (_, s)) in self.mlps().into_iter().zip(source.mlps()) {
            t.soft_update_from(s, tau)?;
        }
        Ok(())
    }

    /// Zeroes the output layer(s): a correcting actor starts at no correction.
    pub(crate) fn zero_output_layer(&self) -> Result<()> {
        match self {
            Net::Mlp(m) => m.zero_output_layer(),
            Net::Shared(s) => s.zero_heads(),
        }
    }

    /// Every value, in variable order.
    pub fn flat_values(&self) -> Result<Vec<f32>> {
        let mut out = Vec::new();
        for (_, m) in self.mlps() {
            out.extend(m.flat_values()?);
        }
        Ok(out)
    }

    /// Sets every variable from `values` (in [`Net::vars`] order), e.g. a search's candidate.
    pub(crate) fn set_flat_values(&self, values: &[f32]) -> Result<()> {
        let mut at = 0;
        for v in self.vars() {
            let t = v.as_tensor();
            let n = t.elem_count();
            let Some(chunk) = values.get(at..at + n) else {
                candle_core::bail!("{} values for a network of more", values.len());
            };
            v.set(&Tensor::from_slice(chunk, t.shape(), t.device())?)?;
            at += n;
        }
        if at != values.len() {
            candle_core::bail!("{} values for a network of {at}", values.len());
        }
        Ok(())
    }

    /// Variables in all.
    pub fn parameter_count(&self) -> usize {
        self.vars().iter().map(|v| v.as_tensor().elem_count()).sum()
    }
}
