//! Positions and the simulation area.
//!
//! Ground users live on the plane `z = 0` ([`Ground`]); UAVs and the HAP are [`Aerial`]
//! points with their altitude as `z`. All coordinates are metres.

use nalgebra::{Point2, Point3, Vector2};
use serde::{Deserialize, Serialize};

/// A point on the ground, metres.
pub type Ground = Point2<f64>;
/// A point in the air: `x`, `y` and altitude `z`, metres.
pub type Aerial = Point3<f64>;

/// The 3-D distance between a ground point and an aerial one, metres.
///
/// ```
/// use ntnsim_models::geometry::{Aerial, Ground, distance_m};
/// // 300 m off, 400 m up: a 3-4-5 triangle.
/// assert_eq!(distance_m(&Ground::new(0.0, 0.0), &Aerial::new(300.0, 0.0, 400.0)), 500.0);
/// ```
#[inline]
pub fn distance_m(ground: &Ground, aerial: &Aerial) -> f64 {
    let dx = aerial.x - ground.x;
    let dy = aerial.y - ground.y;
    (dx * dx + dy * dy + aerial.z * aerial.z).sqrt()
}

/// The horizontal distance between a ground point and the foot of an aerial one, metres.
#[inline]
pub fn horizontal_distance_m(ground: &Ground, aerial: &Aerial) -> f64 {
    let dx = aerial.x - ground.x;
    let dy = aerial.y - ground.y;
    (dx * dx + dy * dy).sqrt()
}

/// The elevation angle of `aerial` seen from `ground`, degrees in `[0, 90]`.
#[inline]
pub fn elevation_deg(ground: &Ground, aerial: &Aerial) -> f64 {
    aerial
        .z
        .atan2(horizontal_distance_m(ground, aerial))
        .to_degrees()
}

/// The rectangle `[0, width] × [0, height]` in which users move.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Area {
    /// Extent along x, metres.
    pub width_m: f64,
    /// Extent along y, metres.
    pub height_m: f64,
}

impl Default for Area {
    /// **Decision** (MODEL.md "Mobility"): 2 km × 2 km for the paper scenario.
    fn default() -> Self {
        Area {
            width_m: 2000.0,
            height_m: 2000.0,
        }
    }
}

impl Area {
    /// Whether `p` lies inside (borders included).
    pub fn contains(&self, p: &Ground) -> bool {
        (0.0..=self.width_m).contains(&p.x) && (0.0..=self.height_m).contains(&p.y)
    }

    /// Reflects `p` back into the area as a billiard ball would, flipping the components of
    /// `velocity` whose wall it hit (an odd number of times).
    pub(crate) fn reflect(&self, p: &mut Ground, velocity: &mut Vector2<f64>) {
        let (x, flip_x) = reflect_1d(p.x, self.width_m);
        let (y, flip_y) = reflect_1d(p.y, self.height_m);
        p.x = x;
        p.y = y;
        if flip_x {
            velocity.x = -velocity.x;
        }
        if flip_y {
            velocity.y = -velocity.y;
        }
    }
}

/// Folds `x` into `[0, len]` by reflection (a triangle wave of period `2·len`); returns the
/// folded value and whether the direction of motion is reversed there.
fn reflect_1d(x: f64, len: f64) -> (f64, bool) {
    if len <= 0.0 {
        return (0.0, false);
    }
    let period = 2.0 * len;
    let m = x.rem_euclid(period);
    if m <= len {
        (m, false)
    } else {
        (period - m, true)
    }
}

/// The axis-aligned bounding box of a set of ground points (C2's box for the UAVs).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct BoundingBox {
    /// The corner of smallest coordinates.
    pub min: Ground,
    /// The corner of largest coordinates.
    pub max: Ground,
}

impl BoundingBox {
    /// The box of `points`; `None` if there are none.
    pub fn of<'a>(points: impl IntoIterator<Item = &'a Ground>) -> Option<Self> {
        let mut it = points.into_iter();
        let first = *it.next()?;
        let mut b = BoundingBox {
            min: first,
            max: first,
        };
        for p in it {
            b.min.x = b.min.x.min(p.x);
            b.min.y = b.min.y.min(p.y);
            b.max.x = b.max.x.max(p.x);
            b.max.y = b.max.y.max(p.y);
        }
        Some(b)
    }

    /// Whether `(x, y)` lies inside (borders included).
    pub fn contains_xy(&self, x: f64, y: f64) -> bool {
        (self.min.x..=self.max.x).contains(&x) && (self.min.y..=self.max.y).contains(&y)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reflection_folds_like_a_billiard() {
        // len 10: 12 → 8 (one bounce, reversed); -1 → 1 (reversed); 25 → 5 (two bounces).
        assert_eq!(reflect_1d(12.0, 10.0), (8.0, true));
        assert_eq!(reflect_1d(-1.0, 10.0), (1.0, true));
        assert_eq!(reflect_1d(25.0, 10.0), (5.0, false));
        assert_eq!(reflect_1d(3.0, 10.0), (3.0, false));
        let area = Area {
            width_m: 10.0,
            height_m: 10.0,
        };
        let mut p = Ground::new(11.0, 4.0);
        let mut v = Vector2::new(2.0, 1.0);
        area.reflect(&mut p, &mut v);
        assert_eq!((p, v), (Ground::new(9.0, 4.0), Vector2::new(-2.0, 1.0)));
    }

    #[test]
    fn elevation_of_a_point_overhead_is_ninety_degrees() {
        let g = Ground::new(5.0, 5.0);
        assert!((elevation_deg(&g, &Aerial::new(5.0, 5.0, 100.0)) - 90.0).abs() < 1e-12);
        assert!((elevation_deg(&g, &Aerial::new(105.0, 5.0, 100.0)) - 45.0).abs() < 1e-12);
    }
}
