//! UAV kinematics and the trajectory constraints (MODEL.md, "Mobility"; the paper's C1, C2).
//!
//! A UAV's action is a velocity `(vx, vy, vh)`. One step, in this order, each clip counted:
//! 1. the speed is clipped to `v_max` (the direction kept);
//! 2. the altitude is clipped to `[h_min, h_max]`;
//! 3. C2: `x`, `y` are clipped to the bounding box of the users' positions;
//! 4. C1: UAVs move in id order; a move whose straight path would come closer than `d_min`
//!    to another UAV (at its new position if it has moved, else its old one) is shortened to
//!    the first point at distance `d_min`. A UAV that starts too close may still move, as long
//!    as it does not get closer.
//!
//! Shortening a move keeps the altitude bounds (the segment lies between two points within
//! them). When the users' box has moved away from a UAV, the UAV heads for it at `v_max` and
//! may need several slots to get in: the speed limit is physics, C2 is not; and a shortened
//! move can end outside the box: C1 (safety) wins over C2.

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

use crate::counters::{Constraint, ConstraintCounters};
use crate::geometry::{Aerial, BoundingBox};

/// Limits on UAV motion.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct UavKinematics {
    /// Largest speed, m/s (the paper: 50).
    pub v_max_m_per_s: f64,
    /// Lowest altitude, m (**Decision**: 100).
    pub altitude_min_m: f64,
    /// Highest altitude, m (**Decision**: 500).
    pub altitude_max_m: f64,
    /// Smallest distance between two UAVs, m (**Decision**: 10).
    pub separation_min_m: f64,
}

impl Default for UavKinematics {
    fn default() -> Self {
        UavKinematics {
            v_max_m_per_s: 50.0,
            altitude_min_m: 100.0,
            altitude_max_m: 500.0,
            separation_min_m: 10.0,
        }
    }
}

/// Slack kept from `d_min` when a move is shortened, so rounding never lands just inside.
const SEPARATION_SLACK: f64 = 1e-9;

impl UavKinematics {
    /// Clips `velocity` to `v_max`; counts a clip.
    pub(crate) fn clip_velocity(
        &self,
        velocity: Vector3<f64>,
        counters: &mut ConstraintCounters,
    ) -> Vector3<f64> {
        let speed = velocity.norm();
        if speed > self.v_max_m_per_s {
            counters.record(Constraint::Speed);
            velocity * (self.v_max_m_per_s / speed)
        } else {
            velocity
        }
    }

    /// Moves every UAV by its velocity for `dt_s` seconds under the constraints above.
    /// `positions` and `velocities` are indexed by UAV id; `area` is the users' bounding box.
    pub fn step(
        &self,
        positions: &mut [Aerial],
        velocities: &[Vector3<f64>],
        dt_s: f64,
        area: Option<&BoundingBox>,
        counters: &mut ConstraintCounters,
    ) {
        debug_assert_eq!(positions.len(), velocities.len());
        for i in 0..positions.len() {
            let start = positions[i];
            let v = self.clip_velocity(velocities[i], counters);
            let mut end = start + v * dt_s;
            if end.z < self.altitude_min_m || end.z > self.altitude_max_m {
                counters.record(Constraint::Altitude);
                end.z = end.z.clamp(self.altitude_min_m, self.altitude_max_m);
            }
            if let Some(b) = area
                && !b.contains_xy(end.x, end.y)
            {
                counters.record(Constraint::Area);
                end.x = end.x.clamp(b.min.x, b.max.x);
                end.y = end.y.clamp(b.min.y, b.max.y);
                // From outside the box, the clipped point may be farther than one slot's
                // flight: head for it at top speed instead (speed is physics, C2 a wish).
                let reach = self.v_max_m_per_s * dt_s;
                let mv = end - start;
                if mv.norm() > reach {
                    end = start + mv * (reach / mv.norm());
                }
            }
            let mv = end - start;
            let mut fraction: f64 = 1.0;
            for (j, other) in positions.iter().enumerate() {
                if j != i {
                    fraction = fraction.min(self.allowed_fraction(&start, &mv, other));
                }
            }
            if fraction < 1.0 {
                counters.record(Constraint::Separation);
                end = start + mv * fraction;
            }
            positions[i] = end;
        }
    }

    /// The largest `λ ∈ [0, 1]` such that the path `start + [0, λ]·mv` stays at least
    /// `d_min` from `other` (the first entry into the forbidden ball). A start already inside
    /// the ball may move only if the distance does not shrink along the way.
    fn allowed_fraction(&self, start: &Aerial, mv: &Vector3<f64>, other: &Aerial) -> f64 {
        let d2 = self.separation_min_m * self.separation_min_m;
        let rel = start - other;
        // |rel + λ mv|² − d² = a λ² + b λ + c.
        let a = mv.norm_squared();
        let b = 2.0 * rel.dot(mv);
        let c = rel.norm_squared() - d2;
        if a == 0.0 {
            return 1.0;
        }
        if c < 0.0 {
            // Inside: the squared distance is convex in λ, so it never shrinks iff b ≥ 0.
            return if b >= 0.0 { 1.0 } else { 0.0 };
        }
        let disc = b * b - 4.0 * a * c;
        if b >= 0.0 || disc <= 0.0 {
            return 1.0; // moving away, or passing by without entering
        }
        let lambda = (-b - disc.sqrt()) / (2.0 * a);
        if lambda >= 1.0 {
            return 1.0;
        }
        (lambda * (1.0 - SEPARATION_SLACK) - SEPARATION_SLACK).clamp(0.0, 1.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::Ground;

    #[test]
    fn speed_and_altitude_are_clipped_and_counted() {
        let k = UavKinematics::default();
        let mut c = ConstraintCounters::default();
        let mut p = [Aerial::new(0.0, 0.0, 480.0)];
        // 30-40-120 m/s: speed 130 m/s is clipped to 50 (×5/13): (11.54, 15.38, 46.15);
        // the altitude 480 + 46.15 is clipped to 500.
        k.step(
            &mut p,
            &[Vector3::new(30.0, 40.0, 120.0)],
            1.0,
            None,
            &mut c,
        );
        assert!((p[0].x - 30.0 * 50.0 / 130.0).abs() < 1e-12);
        assert!((p[0].y - 40.0 * 50.0 / 130.0).abs() < 1e-12);
        assert_eq!(p[0].z, 500.0);
        assert_eq!(c.get(Constraint::Speed), 1);
        assert_eq!(c.get(Constraint::Altitude), 1);
    }

    #[test]
    fn the_users_box_bounds_x_and_y() {
        let k = UavKinematics::default();
        let mut c = ConstraintCounters::default();
        let b = BoundingBox {
            min: Ground::new(0.0, 0.0),
            max: Ground::new(20.0, 20.0),
        };
        let mut p = [Aerial::new(10.0, 10.0, 400.0)];
        k.step(
            &mut p,
            &[Vector3::new(40.0, -40.0, 0.0)],
            1.0,
            Some(&b),
            &mut c,
        );
        assert_eq!(p[0], Aerial::new(20.0, 0.0, 400.0));
        assert_eq!(c.get(Constraint::Area), 1);
    }

    #[test]
    fn a_head_on_move_stops_at_the_minimum_separation() {
        // UAV 0 at x = 0 flies 30 m toward UAV 1 at x = 25 (d_min 10): it must stop at x = 15.
        let k = UavKinematics::default();
        let mut c = ConstraintCounters::default();
        let mut p = [Aerial::new(0.0, 0.0, 400.0), Aerial::new(25.0, 0.0, 400.0)];
        k.step(
            &mut p,
            &[Vector3::new(30.0, 0.0, 0.0), Vector3::zeros()],
            1.0,
            None,
            &mut c,
        );
        assert!((p[0].x - 15.0).abs() < 1e-6, "stopped at {}", p[0].x);
        assert!((p[1] - p[0]).norm() >= 10.0);
        assert_eq!(c.get(Constraint::Separation), 1);
    }
}
