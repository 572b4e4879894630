//! Where each UAV flies (MODEL.md "The slot's allocation problem", flight; C1, C2): the
//! velocity whose path serves the next slots' uploads best.
//!
//! A UAV's move takes effect at the slot's end (step 8), so it is judged by the slots that
//! follow: each user with bits still to send after this slot's planned uplink, of worth
//! `v_m` per bit and `b'_m` bits left, is served by the UAV of largest mean gain (the
//! association's rule on `E[G]`), and UAV positions `q` cost
//!
//! ```text
//! S(q) = Σ_m v_m · b'_m / (Δ B_n log2(1 + q_ε E[G_m(q)] p_max))
//! ```
//!
//! — the worth-weighted slots the waiting users need to send what they have at those
//! positions (the AoI their uploads still cost), `W = −S`, over the users the UAV could win
//! from the others (the rest add the same at every candidate). A candidate move is held for
//! [`LOOKAHEAD_SLOTS`] slots and judged by the sum of `W` at each slot's end point: a UAV
//! that must cross kilometres to reach its users needs more than one slot's view. The
//! candidates are holding still, [`HEADINGS`] headings at full and half speed, and the
//! centroid rule's move (toward the worth-weighted centroid of its users, and down), each end
//! point clipped into the users' bounding box (C2) and the altitude bounds; then the best of
//! them a step up and a step down. The other UAVs are held where they are; the separation
//! (C1) is the world's to keep. (A rate-based `W`, the bits the `N` best users send, lost
//! 2 % to MaxAge in the calibrated setup, where the centroid rule is level with it: it leaves
//! far users behind.)

use nalgebra::Vector3;
use ntnsim_models::geometry::{Aerial, BoundingBox, Ground};
use ntnsim_models::units::shannon_rate_bps;
use ntnsim_models::world::World;

/// Headings tried at each speed.
pub(crate) const HEADINGS: usize = 12;
/// Slots a candidate move is held for when it is judged (**Decision** 5: selected on 60
/// seeds from 2^42 among 1, 3, 5 and 10 in the paper's, the calibrated and the radio-limited
/// scenarios).
pub(crate) const LOOKAHEAD_SLOTS: usize = 5;
/// The least rate a user is judged at, bits per slot: a user out of reach counts as needing
/// `b'/1` slots, not infinitely many.
const MIN_BITS_PER_SLOT: f64 = 1.0;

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
    /// The waiting users the UAV could take from the others at the closest point its paths
    /// reach: the only ones whose terms differ between candidates.
    contested: Vec<usize>,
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
        self.find_contested(world, &start, waiting, step_m);
        let area = BoundingBox::of(world.users().iter().map(|m| &m.mobility.position));
        let area = area.as_ref();
        let hold = Vector3::zeros();
        let mut best = (self.path_worth(world, waiting, area, &start, &hold), hold);
        let mut moves: Vec<Vector3<f64>> = Vec::with_capacity(2 * HEADINGS + 1);
        for speed in [1.0, 0.5] {
            for h in 0..HEADINGS {
                let angle = std::f64::consts::TAU * h as f64 / HEADINGS as f64;
                moves.push(Vector3::new(angle.cos(), angle.sin(), 0.0) * (speed * step_m));
            }
        }
        moves.extend(self.toward_centroid(world, u, waiting, step_m));
        for mv in moves {
            self.consider(world, waiting, area, &start, mv, &mut best);
        }
        let flat = best.1;
        for dz in [-1.0, 1.0] {
            let mv = flat * 0.8 + Vector3::new(0.0, 0.0, 0.6 * dz * step_m);
            self.consider(world, waiting, area, &start, mv, &mut best);
        }
        let v = best.1 / step_m;
        let scale = v.norm().max(1.0);
        [
            (v.x / scale) as f32,
            (v.y / scale) as f32,
            (v.z / scale) as f32,
        ]
    }

    /// Fills `contested`: the users whose mean gain at the point of the UAV's reach closest to
    /// them ([`LOOKAHEAD_SLOTS`] slots' flight toward them, as low as it can get) beats what
    /// the other UAVs offer. The rest keep their other UAV at every candidate, so their terms
    /// of `S` are the same constant and are left out — exactly, where the mean gain falls with
    /// the distance.
    fn find_contested(&mut self, world: &World, start: &Aerial, waiting: &[Waiting], step_m: f64) {
        let reach_m = LOOKAHEAD_SLOTS as f64 * step_m;
        let low_m = world
            .config()
            .uavs
            .kinematics
            .altitude_min_m
            .max(start.z - reach_m);
        self.contested.clear();
        for (i, (w, &other)) in waiting.iter().zip(&self.others_best).enumerate() {
            let (dx, dy) = (w.at.x - start.x, w.at.y - start.y);
            let d = (dx * dx + dy * dy).sqrt();
            let f = if d > reach_m { reach_m / d } else { 1.0 };
            let closest = Aerial::new(start.x + f * dx, start.y + f * dy, low_m);
            if world.mean_normalized_gain(&w.at, &closest) > other {
                self.contested.push(i);
            }
        }
    }

    /// The centroid rule's move as one candidate: toward the worth-weighted centroid of the
    /// users UAV `u` serves best now (at most one slot's flight), and down.
    fn toward_centroid(
        &self,
        world: &World,
        u: usize,
        waiting: &[Waiting],
        step_m: f64,
    ) -> Option<Vector3<f64>> {
        let me = world.uavs()[u].position;
        let (mut wx, mut wy, mut sum) = (0.0, 0.0, 0.0);
        for (w, &other) in waiting.iter().zip(&self.others_best) {
            if world.mean_normalized_gain(&w.at, &me) > other {
                wx += w.worth_per_bit * w.at.x;
                wy += w.worth_per_bit * w.at.y;
                sum += w.worth_per_bit;
            }
        }
        if sum <= 0.0 {
            return None;
        }
        let flat = Vector3::new(wx / sum - me.x, wy / sum - me.y, 0.0);
        let reach = flat.norm().min(step_m);
        let flat = if flat.norm() > 0.0 {
            flat * (reach / flat.norm())
        } else {
            flat
        };
        let down = (world.config().uavs.kinematics.altitude_min_m - me.z).clamp(-step_m, 0.0);
        Some(flat + Vector3::new(0.0, 0.0, down))
    }

    /// The worth of holding the move `mv` (a slot's displacement) for [`LOOKAHEAD_SLOTS`]
    /// slots from `start`: the sum of `W` at each slot's end point.
    fn path_worth(
        &mut self,
        world: &World,
        waiting: &[Waiting],
        area: Option<&BoundingBox>,
        start: &Aerial,
        mv: &Vector3<f64>,
    ) -> f64 {
        (1..=LOOKAHEAD_SLOTS)
            .map(|h| {
                let end = clip(world, area, start + mv * h as f64);
                self.worth(world, waiting, &end)
            })
            .sum()
    }

    /// Keeps the move `mv` in `best` if its path is worth more.
    fn consider(
        &mut self,
        world: &World,
        waiting: &[Waiting],
        area: Option<&BoundingBox>,
        start: &Aerial,
        mv: Vector3<f64>,
        best: &mut (f64, Vector3<f64>),
    ) {
        let value = self.path_worth(world, waiting, area, start, &mv);
        if value > best.0 {
            *best = (value, mv);
        }
    }

    /// `W(q)` for UAV at `at` (see the module doc).
    fn worth(&self, world: &World, waiting: &[Waiting], at: &Aerial) -> f64 {
        let cfg = world.config();
        let (b_n, q) = (world.subchannel_bandwidth_hz(), world.robust_factor());
        let p_max = cfg.users.max_power_w;
        let mut slots = 0.0;
        for &i in &self.contested {
            let (w, other) = (&waiting[i], self.others_best[i]);
            let gain = world.mean_normalized_gain(&w.at, at).max(other);
            let bits_per_slot = shannon_rate_bps(b_n, q * gain * p_max) * cfg.slot_s;
            slots += w.worth_per_bit * w.bits_left / bits_per_slot.max(MIN_BITS_PER_SLOT);
        }
        -slots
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
