//! The residual composition of a guided actor ([`super::config::GuideMode::Residual`]): the
//! actor's output `μ(o) ∈ [-1, 1]` moves each of the demonstrator's decoded values a fraction
//! `residual_scale · μ(o)` of the way toward 1 (`μ > 0`) or toward 0 (`μ < 0`). One rule, in
//! two forms that agree value for value: per step on `f32` slices (acting) and on batch
//! tensors (the critic's and actor's updates, with gradients).

use candle_core::{Result, Tensor};
use ntnsim_models::compute::{decode_share, encode_share};

/// A residual actor's played action (see [`GuideMode::Residual`](super::config::GuideMode::Residual)), into `raw`.
///
/// ```
/// use ntnsim_agents::learned::guide::compose_residual;
/// let mut raw = vec![0.5, -0.5, 1.0, -1.0];
/// compose_residual(&[0.0, 0.0, -1.0, 1.0], 0.5, &mut raw);
/// // Decoded 0.5 moved a quarter of the way up (0.625) and down (0.375); a withheld share
/// // given half (0.5); a full share halved (0.5).
/// assert_eq!(raw, vec![0.25, -0.25, 0.0, 0.0]);
/// ```
pub fn compose_residual(demo: &[f32], scale: f64, raw: &mut [f32]) {
    for (r, &d) in raw.iter_mut().zip(demo) {
        *r = residual_value(d, scale, *r);
    }
}

/// One value of [`compose_residual`]: the demonstrator's action value `demo` corrected by the
/// actor's output `raw`.
pub fn residual_value(demo: f32, scale: f64, raw: f32) -> f32 {
    // Decoded and encoded in f64 and rounded once to f32: the same values as the f32
    // arithmetic, since 2x − 1 and (x + 1)/2 of an f32 are exact in f64.
    let share = decode_share(f64::from(demo)) as f32;
    let toward = scale as f32 * raw;
    let moved = if toward >= 0.0 {
        share + toward * (1.0 - share)
    } else {
        share * (1.0 + toward)
    };
    encode_share(f64::from(moved))
}

/// [`compose_residual`] on a batch of tensors, differentiable in `raw`.
pub fn compose_residual_tensor(demo: &Tensor, scale: f64, raw: &Tensor) -> Result<Tensor> {
    let share = demo.affine(0.5, 0.5)?.clamp(0f32, 1f32)?;
    let toward = raw.affine(scale, 0.0)?;
    let up = toward.relu()?.mul(&share.affine(-1.0, 1.0)?)?;
    let down = toward.neg()?.relu()?.mul(&share)?;
    ((share + up)? - down)?
        .affine(2.0, -1.0)?
        .clamp(-1f32, 1f32)
}
