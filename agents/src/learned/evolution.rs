//! The core both evolution-strategy searches share (the shared networks' `--algo search`,
//! `search`, and the generalist's, `generalist::es`): centred rank utilities and the
//! antithetic gradient estimate (Salimans et al. 2017), in one place each. Both step their
//! weights by [`super::adam`]'s one update.

/// Centred rank utilities: the lowest AoI gets ½, the highest −½ (ties by candidate order).
pub fn centred_ranks(aoi: &[f64]) -> Vec<f64> {
    let n = aoi.len();
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&a, &b| aoi[b].total_cmp(&aoi[a]).then(a.cmp(&b)));
    let mut u = vec![0.0; n];
    for (rank, &k) in order.iter().enumerate() {
        u[k] = if n > 1 {
            rank as f64 / (n - 1) as f64 - 0.5
        } else {
            0.0
        };
    }
    u
}

/// The gradient of the search's loss at `theta`, `−Σ_k (u⁺_k − u⁻_k) ε_k / (2Pσ) + λθ`, from
/// the `P` antithetic pairs' perturbations `noise` (candidates `2k` and `2k + 1` are
/// `θ ± σε_k`) and their utilities: in `f64`, summed in `k` order, whatever the weights'
/// precision.
pub(crate) fn antithetic_gradient<T: Copy + Into<f64>>(
    theta: &[T],
    noise: &[Vec<T>],
    utility: &[f64],
    sigma: f64,
    weight_decay: f64,
) -> Vec<f64> {
    let scale = 1.0 / (2.0 * noise.len() as f64 * sigma);
    let mut gradient: Vec<f64> = theta.iter().map(|&t| weight_decay * t.into()).collect();
    for (k, eps) in noise.iter().enumerate() {
        let w = (utility[2 * k] - utility[2 * k + 1]) * scale;
        for (g, &e) in gradient.iter_mut().zip(eps) {
            *g -= w * e.into();
        }
    }
    gradient
}
