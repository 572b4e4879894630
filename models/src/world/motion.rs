//! Motion (MODEL.md step 8, C1/C2): the users move by their mobility model, then the UAVs by
//! their planned velocities, clipped to the speed limit, the altitude bounds and the box
//! around the users.

use nalgebra::Vector3;

use super::setup::Setup;
use super::{UavState, UserState};
use crate::counters::ConstraintCounters;
use crate::geometry::{Aerial, BoundingBox};

/// The motion stage, and its scratch.
#[derive(Debug, Clone, Default)]
pub(super) struct Motion {
    /// The UAVs' positions while they move.
    positions: Vec<Aerial>,
}

impl Motion {
    /// Step 8: users by their mobility, UAVs by `velocity` (per UAV, m/s) under C1/C2.
    pub(super) fn run(
        &mut self,
        setup: &Setup,
        users: &mut [UserState],
        uavs: &mut [UavState],
        velocity: &[Vector3<f64>],
        counters: &mut ConstraintCounters,
    ) {
        let dt = setup.cfg.slot_s;
        let area = setup.cfg.area;
        for user in users.iter_mut() {
            setup
                .mobility
                .step(&mut user.mobility, &area, dt, &mut user.rng_mobility);
        }
        let bbox = BoundingBox::of(users.iter().map(|u| &u.mobility.position));
        self.positions.clear();
        self.positions.extend(uavs.iter().map(|u| u.position));
        setup
            .cfg
            .uavs
            .kinematics
            .step(&mut self.positions, velocity, dt, bbox.as_ref(), counters);
        for (u, p) in uavs.iter_mut().zip(&self.positions) {
            u.position = *p;
        }
    }
}
