//! Where each UAV flies (MODEL.md "The slot's allocation problem", flight; C1, C2): the
//! velocity whose end point serves the next slot's uploads best.
//!
//! A UAV's move takes effect at the slot's end (step 8), so it is judged by the next slot:
//! each user with bits still to send after this slot's planned uplink, of worth `v_m` per
//! bit and `b'_m` bits left, is served by the UAV of largest mean gain (the association's
//! rule on `E[G]`), and a UAV at point `q` is worth
//!
//! ```text
//! W(q) = Σ_{the N best of its users} v_m · min(Δ B_n log2(1 + q_ε E[G_m(q)] p_max), b'_m)
//! ```
//!
//! — at most `N` users (its subchannels) counted, the largest terms, since a UAV serves no
//! more at full rate. The candidates are holding still and [`HEADINGS`] headings at full and
//! half speed, each end point clipped into the users' bounding box (C2) and the altitude
//! bounds; then the best of those is tried a step up and a step down. The other UAVs are
//! held where they are; the separation (C1) is the world's to keep.

use ntnsim_models::geometry::{Aerial, BoundingBox, Ground};
use ntnsim_models::units::shannon_rate_bps;
use ntnsim_models::world::World;

/// Headings tried at each speed.
pub(crate) const HEADINGS: usize = 12;

/// One user the flight plans for: where it is, what a bit of it is worth, what it will have
/// left to send.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Waiting {
    /// Its position.
    pub(crate) at: Ground,
    /// `v_m`.
    pub(crate) worth_per_bit: f64,
    /// `b'_m`: bits left to send after this slot.
    pub(crate) bits_left: f64,
}

/// The flight planner's scratch.
#[derive(Debug, Clone, Default)]
pub(crate) struct Flight {
    /// Per waiting user, the best mean gain any other UAV offers.
    others_best: Vec<f64>,
    terms: Vec<f64>,
}

impl Flight {
    /// The velocity action (x, y, z in `[-1, 1]` of the top speed) of UAV `u` for the users
    /// `waiting`.
    pub(crate) fn plan(&mut self, world: &World, u: usize, waiting: &[Waiting]) -> [f32; 3] {
        if waiting.is_empty() {
            return [0.0; 3];
        }
        let uavs = world.uavs();
        self.others_best.clear();
        self.others_best.extend(waiting.iter().map(|w| {
            (0..uavs.len())
                .filter(|&o| o != u)
                .map(|o| world.mean_normalized_gain(&w.at, &uavs[o].position))
                .fold(0.0, f64::max)
        }));
        let cfg = world.config();
        let step_m = cfg.uavs.kinematics.v_max_m_per_s * cfg.slot_s;
        if step_m <= 0.0 {
            return [0.0; 3];
        }
        let start = uavs[u].position;
        let area = BoundingBox::of(world.users().iter().map(|m| &m.mobility.position));
        let mut best = (self.worth(world, waiting, &start), start);
        for speed in [1.0, 0.5] {
            for h in 0..HEADINGS {
                let angle = std::f64::consts::TAU * h as f64 / HEADINGS as f64;
                let (dx, dy) = (angle.cos() * speed * step_m, angle.sin() * speed * step_m);
                let end = Aerial::new(start.x + dx, start.y + dy, start.z);
                self.consider(world, waiting, area.as_ref(), end, &mut best);
            }
        }
        let flat = best.1 - start;
        for dz in [-1.0, 1.0] {
            let mut end = start + flat * 0.8;
            end.z += 0.6 * dz * step_m;
            self.consider(world, waiting, area.as_ref(), end, &mut best);
        }
        let v = (best.1 - start) / step_m;
        let scale = v.norm().max(1.0);
        [
            (v.x / scale) as f32,
            (v.y / scale) as f32,
            (v.z / scale) as f32,
        ]
    }

    /// Keeps `end` (clipped) in `best` if it is worth more.
    fn consider(
        &mut self,
        world: &World,
        waiting: &[Waiting],
        area: Option<&BoundingBox>,
        end: Aerial,
        best: &mut (f64, Aerial),
    ) {
        let end = clip(world, area, end);
        let value = self.worth(world, waiting, &end);
        if value > best.0 {
            *best = (value, end);
        }
    }

    /// `W(q)` for UAV at `at` (see the module doc).
    fn worth(&mut self, world: &World, waiting: &[Waiting], at: &Aerial) -> f64 {
        let cfg = world.config();
        let (b_n, q) = (world.subchannel_bandwidth_hz(), world.robust_factor());
        let p_max = cfg.users.max_power_w;
        self.terms.clear();
        for (w, &other) in waiting.iter().zip(&self.others_best) {
            let gain = world.mean_normalized_gain(&w.at, at);
            if gain <= other {
                continue;
            }
            let bits = shannon_rate_bps(b_n, q * gain * p_max) * cfg.slot_s;
            self.terms.push(w.worth_per_bit * bits.min(w.bits_left));
        }
        let n = cfg.radio.subchannels.min(self.terms.len());
        if n < self.terms.len() {
            self.terms.select_nth_unstable_by(n, |a, b| b.total_cmp(a));
        }
        self.terms[..n].iter().sum()
    }
}

/// `end` inside the users' bounding box (C2) and the altitude bounds.
fn clip(world: &World, area: Option<&BoundingBox>, mut end: Aerial) -> Aerial {
    let k = &world.config().uavs.kinematics;
    if let Some(b) = area {
        end.x = end.x.clamp(b.min.x, b.max.x);
        end.y = end.y.clamp(b.min.y, b.max.y);
    }
    end.z = end.z.clamp(k.altitude_min_m, k.altitude_max_m);
    end
}
