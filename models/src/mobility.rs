//! Ground users' mobility (MODEL.md, "Mobility").
//!
//! A [`UserMobility`] moves one user by one slot, drawing from that user's own substream, so
//! a user's path never depends on how many other users there are. Built in: [`Static`],
//! [`RandomWalk`] (the paper scenario's **Decision**: 1 m/s, a uniform heading each slot,
//! reflected at the border), [`RandomWaypoint`] and [`GaussMarkov`]. [`MobilityConfig`] is
//! the serializable choice among them.

use std::f64::consts::TAU;
use std::fmt::Debug;

use nalgebra::Vector2;
use ntnsim_engine::StreamRng;
use rand::RngExt;
use rand_distr::{Distribution, StandardNormal};
use serde::{Deserialize, Serialize};

use crate::geometry::{Area, Ground};
use crate::validate::{Checker, Issue};

/// The state a mobility model keeps for one user.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct MobilityState {
    /// Where the user is, metres.
    pub position: Ground,
    /// Its current velocity, m/s.
    pub velocity: Vector2<f64>,
    /// Random waypoint: where it is heading.
    pub waypoint: Option<Ground>,
    /// Random waypoint: seconds of pause left.
    pub pause_left_s: f64,
}

impl MobilityState {
    /// A user standing still at `position`.
    pub fn at(position: Ground) -> Self {
        MobilityState {
            position,
            velocity: Vector2::zeros(),
            waypoint: None,
            pause_left_s: 0.0,
        }
    }
}

/// Moves a user by `dt_s` seconds within `area`. Implement it to plug in a model of your own.
pub trait UserMobility: Debug + Send + Sync {
    /// Advances `state` by `dt_s` seconds, drawing from `rng` (the user's own substream).
    fn step(&self, state: &mut MobilityState, area: &Area, dt_s: f64, rng: &mut StreamRng);
}

/// Users that never move.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct Static;

impl UserMobility for Static {
    fn step(&self, state: &mut MobilityState, _: &Area, _: f64, _: &mut StreamRng) {
        state.velocity = Vector2::zeros();
    }
}

/// The fastest a user may move, m/s (the UAVs' bound too).
pub(crate) const MAX_SPEED: f64 = 1e4;

/// A new uniform heading each step at a constant speed, reflected at the border.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RandomWalk {
    /// Walking speed, m/s (MODEL.md's `v_user`: 1 m/s).
    pub speed_m_per_s: f64,
}

impl Default for RandomWalk {
    fn default() -> Self {
        RandomWalk { speed_m_per_s: 1.0 }
    }
}

impl UserMobility for RandomWalk {
    fn step(&self, state: &mut MobilityState, area: &Area, dt_s: f64, rng: &mut StreamRng) {
        let heading = rng.random::<f64>() * TAU;
        state.velocity = Vector2::new(heading.cos(), heading.sin()) * self.speed_m_per_s;
        state.position += state.velocity * dt_s;
        area.reflect(&mut state.position, &mut state.velocity);
    }
}

/// Walk to a uniformly drawn waypoint at a uniformly drawn speed, pause, repeat.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RandomWaypoint {
    /// Lowest speed, m/s (keep it above zero: Yoon et al. 2003 on the speed decay).
    pub speed_min_m_per_s: f64,
    /// Highest speed, m/s.
    pub speed_max_m_per_s: f64,
    /// Pause at each waypoint, s.
    pub pause_s: f64,
}

impl UserMobility for RandomWaypoint {
    fn step(&self, state: &mut MobilityState, area: &Area, dt_s: f64, rng: &mut StreamRng) {
        let mut left = dt_s;
        // A step can end one leg and start the next; bounded, since each pass either ends the
        // step or consumes a pause or a leg.
        for _ in 0..16 {
            if left <= 0.0 {
                break;
            }
            if state.pause_left_s > 0.0 {
                let pause = state.pause_left_s.min(left);
                state.pause_left_s -= pause;
                left -= pause;
                state.velocity = Vector2::zeros();
                continue;
            }
            let target = match state.waypoint {
                Some(w) => w,
                None => {
                    let w = Ground::new(
                        rng.random::<f64>() * area.width_m,
                        rng.random::<f64>() * area.height_m,
                    );
                    let speed = self.speed_min_m_per_s
                        + rng.random::<f64>() * (self.speed_max_m_per_s - self.speed_min_m_per_s);
                    let to = w - state.position;
                    let norm = to.norm();
                    state.velocity = if norm > 0.0 {
                        to / norm * speed
                    } else {
                        Vector2::zeros()
                    };
                    state.waypoint = Some(w);
                    w
                }
            };
            let to = target - state.position;
            let speed = state.velocity.norm();
            if speed <= 0.0 || to.norm() <= speed * left {
                let t = if speed > 0.0 { to.norm() / speed } else { 0.0 };
                state.position = target;
                state.waypoint = None;
                state.pause_left_s = self.pause_s;
                left -= t;
                if speed <= 0.0 {
                    break;
                }
            } else {
                state.position += state.velocity * left;
                left = 0.0;
            }
        }
    }
}

/// Gauss–Markov mobility (Liang & Haas 1999): speed and heading are AR(1) processes with
/// memory `alpha` around a mean speed and the user's mean heading; reflected at the border.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GaussMarkov {
    /// Memory in `[0, 1]`: 0 is a memoryless walk, 1 a straight line.
    pub alpha: f64,
    /// Long-run mean speed, m/s.
    pub mean_speed_m_per_s: f64,
    /// Standard deviation of the speed, m/s.
    pub speed_std_m_per_s: f64,
    /// Standard deviation of the heading, radians.
    pub heading_std_rad: f64,
}

impl UserMobility for GaussMarkov {
    fn step(&self, state: &mut MobilityState, area: &Area, dt_s: f64, rng: &mut StreamRng) {
        let speed = state.velocity.norm();
        let heading = if speed > 0.0 {
            state.velocity.y.atan2(state.velocity.x)
        } else {
            0.0
        };
        let a = self.alpha;
        let innovation = (1.0 - a * a).max(0.0).sqrt();
        let w1: f64 = StandardNormal.sample(rng);
        let w2: f64 = StandardNormal.sample(rng);
        // The mean heading is the current one: the walk has no preferred direction.
        let new_speed = (a * speed
            + (1.0 - a) * self.mean_speed_m_per_s
            + innovation * self.speed_std_m_per_s * w1)
            .max(0.0);
        let new_heading = heading + innovation * self.heading_std_rad * w2;
        state.velocity = Vector2::new(new_heading.cos(), new_heading.sin()) * new_speed;
        state.position += state.velocity * dt_s;
        area.reflect(&mut state.position, &mut state.velocity);
    }
}

/// The choice of user mobility in a scenario.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum MobilityConfig {
    /// Users stand still.
    Static,
    /// See [`RandomWalk`].
    RandomWalk(RandomWalk),
    /// See [`RandomWaypoint`].
    RandomWaypoint(RandomWaypoint),
    /// See [`GaussMarkov`].
    GaussMarkov(GaussMarkov),
}

impl Default for MobilityConfig {
    /// MODEL.md's paper scenario: a random walk at 1 m/s.
    fn default() -> Self {
        MobilityConfig::RandomWalk(RandomWalk::default())
    }
}

impl MobilityConfig {
    /// The model this configuration names.
    pub fn build(&self) -> Box<dyn UserMobility> {
        match *self {
            MobilityConfig::Static => Box::new(Static),
            MobilityConfig::RandomWalk(m) => Box::new(m),
            MobilityConfig::RandomWaypoint(m) => Box::new(m),
            MobilityConfig::GaussMarkov(m) => Box::new(m),
        }
    }

    /// Every value out of its range, each with its path (relative to this part). Speeds
    /// are bounded as the UAVs' are (10⁴ m/s: past it a step leaves any area and the
    /// reflection at the border overflows), a heading's noise at 10³ rad, a pause at a year.
    pub fn validate(&self) -> Vec<Issue> {
        let mut c = Checker::default();
        match *self {
            MobilityConfig::Static => {}
            MobilityConfig::RandomWalk(m) => {
                c.within("speed_m_per_s", m.speed_m_per_s, 0.0, MAX_SPEED)
            }
            MobilityConfig::RandomWaypoint(m) => {
                c.within("speed_min_m_per_s", m.speed_min_m_per_s, 0.0, MAX_SPEED);
                c.within("speed_max_m_per_s", m.speed_max_m_per_s, 0.0, MAX_SPEED);
                c.within("pause_s", m.pause_s, 0.0, 3.2e7);
                if m.speed_max_m_per_s < m.speed_min_m_per_s {
                    c.push(
                        "speed_max_m_per_s",
                        "must be at least speed_min_m_per_s".into(),
                    );
                }
            }
            MobilityConfig::GaussMarkov(m) => {
                c.within("mean_speed_m_per_s", m.mean_speed_m_per_s, 0.0, MAX_SPEED);
                c.within("speed_std_m_per_s", m.speed_std_m_per_s, 0.0, MAX_SPEED);
                c.within("heading_std_rad", m.heading_std_rad, 0.0, 1e3);
                c.within("alpha", m.alpha, 0.0, 1.0);
            }
        }
        c.issues
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use ntnsim_engine::RandomStreams;

    fn area() -> Area {
        Area {
            width_m: 100.0,
            height_m: 50.0,
        }
    }

    #[test]
    fn random_walk_moves_exactly_its_speed_away_from_walls() {
        let mut rng = RandomStreams::new(3).substream("mobility", 0);
        let mut s = MobilityState::at(Ground::new(50.0, 25.0));
        let before = s.position;
        RandomWalk { speed_m_per_s: 1.0 }.step(&mut s, &area(), 1.0, &mut rng);
        assert!(((s.position - before).norm() - 1.0).abs() < 1e-12);
    }

    #[test]
    fn every_model_stays_inside_the_area() {
        let models = [
            MobilityConfig::Static,
            MobilityConfig::RandomWalk(RandomWalk {
                speed_m_per_s: 37.0,
            }),
            MobilityConfig::RandomWaypoint(RandomWaypoint {
                speed_min_m_per_s: 1.0,
                speed_max_m_per_s: 80.0,
                pause_s: 2.0,
            }),
            MobilityConfig::GaussMarkov(GaussMarkov {
                alpha: 0.7,
                mean_speed_m_per_s: 20.0,
                speed_std_m_per_s: 10.0,
                heading_std_rad: 1.0,
            }),
        ];
        for (i, m) in models.iter().enumerate() {
            assert!(m.validate().is_empty());
            let model = m.build();
            let mut rng = RandomStreams::new(9).substream("mobility", i as u64);
            let mut s = MobilityState::at(Ground::new(1.0, 49.0));
            for _ in 0..2_000 {
                model.step(&mut s, &area(), 1.0, &mut rng);
                assert!(
                    area().contains(&s.position),
                    "{m:?} left the area at {:?}",
                    s.position
                );
            }
        }
    }

    #[test]
    fn random_waypoint_reaches_its_waypoints() {
        let m = RandomWaypoint {
            speed_min_m_per_s: 5.0,
            speed_max_m_per_s: 5.0,
            pause_s: 0.0,
        };
        let mut rng = RandomStreams::new(1).stream("mobility");
        let mut s = MobilityState::at(Ground::new(0.0, 0.0));
        let mut arrivals = 0;
        for _ in 0..1_000 {
            let had = s.waypoint;
            m.step(&mut s, &area(), 1.0, &mut rng);
            if had.is_some() && s.waypoint != had {
                arrivals += 1;
            }
        }
        // Legs average about 40 m at 5 m/s: roughly one arrival every 8 s.
        assert!(arrivals > 50, "only {arrivals} waypoints reached");
    }

    #[test]
    fn bad_parameters_are_named() {
        let bad = MobilityConfig::GaussMarkov(GaussMarkov {
            alpha: 1.5,
            mean_speed_m_per_s: -1.0,
            speed_std_m_per_s: 0.0,
            heading_std_rad: 0.0,
        });
        let fields: Vec<_> = bad.validate().into_iter().map(|i| i.path).collect();
        assert_eq!(fields, ["mean_speed_m_per_s", "alpha"]);
    }
}
