//! P2P-VFRL (the paper's Algorithm 1): every `T_FL` updates, each actor is averaged with its
//! peers', `ω_i θ_i + Σ_{j≠i} ω'_j θ_j` with `ω_i = 1/K` and `ω' = (1 − ω_i)/(K − 1)` over the
//! `K` agents whose layer has the same shape (**Decision**, MODEL.md: UAV and HAP actors
//! differ in their outer layers, so only layers of identical shape are averaged, among the
//! agents that share that shape). The rest of the training is MADDPG's ([`super::maddpg`]).

use candle_core::Result;

use super::maddpg::Trainer;

impl Trainer {
    /// P2P-VFRL: every actor variable becomes the average over the agents whose variable of
    /// the same name (in a network of the same kind) has the same shape (weights `1/K` each
    /// for a group of `K`). The paper's MLPs group by layer; shared networks group the UAV
    /// actors' parts, which all have the same shapes, and leave the HAP's alone.
    pub fn average_actors(&self) -> Result<()> {
        let vars: Vec<Vec<(String, &candle_core::Var)>> = self
            .learners
            .iter()
            .map(|l| {
                let kind = l.actor.kind();
                l.actor
                    .named_vars("")
                    .into_iter()
                    .map(|(name, v)| (format!("{kind}{name}"), v))
                    .collect()
            })
            .collect();
        let mut done: Vec<Vec<bool>> = vars.iter().map(|v| vec![false; v.len()]).collect();
        for i in 0..vars.len() {
            for p in 0..vars[i].len() {
                if done[i][p] {
                    continue;
                }
                let (name, var) = &vars[i][p];
                let shape = var.as_tensor().dims().to_vec();
                // Every agent's variable of this name and shape, in agent order.
                let group: Vec<(usize, usize)> = (0..vars.len())
                    .filter_map(|j| {
                        vars[j]
                            .iter()
                            .position(|(n, v)| {
                                n == name && v.as_tensor().dims() == shape.as_slice()
                            })
                            .map(|q| (j, q))
                    })
                    .collect();
                for &(j, q) in &group {
                    done[j][q] = true;
                }
                if group.len() < 2 {
                    continue;
                }
                // Summed in agent order, so the average is the same bits on every run.
                let mut sum = vars[group[0].0][group[0].1].1.as_tensor().copy()?;
                for &(j, q) in &group[1..] {
                    sum = (sum + vars[j][q].1.as_tensor())?;
                }
                let mean = (sum / group.len() as f64)?;
                for &(j, q) in &group {
                    vars[j][q].1.set(&mean)?;
                }
            }
        }
        Ok(())
    }
}
