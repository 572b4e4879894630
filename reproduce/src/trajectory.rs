//! The paper's Fig. `trajectory`: the UAV-BSs' tracks and four users' over one episode of the
//! reproduction setup with 20 users and 2 UAVs (the paper's example), played by the paper's
//! MADDPG where the report has it (else MaxAge) on the report's first seed.

use std::collections::BTreeMap;
use std::path::Path;

use ntnsim_engine::SeedPlan;
use ntnsim_experiment::output::OutputError;
use ntnsim_experiment::plot::save;
use ntnsim_experiment::run::{Entity, RunSink, SlotRow, run_streaming, trajectories_chart};
use ntnsim_experiment::scenario::PolicySpec;

use crate::ReproduceError;
use crate::figures::{REPORT_MASTER, Setup};

/// The paper's example: 20 users, of which 4 are drawn.
pub const USERS: u32 = 20;
/// The users drawn.
pub const DRAWN: u32 = 4;

/// Collects the tracks of the UAVs and of the first [`DRAWN`] users.
#[derive(Default)]
struct Tracks(BTreeMap<(bool, u32), Vec<(f64, f64)>>);

impl RunSink for Tracks {
    fn slot(&mut self, rows: &[SlotRow]) -> Result<(), OutputError> {
        for r in rows {
            let uav = r.entity == Entity::Uav;
            if uav || r.id < DRAWN {
                self.0.entry((uav, r.id)).or_default().push((r.x_m, r.y_m));
            }
        }
        Ok(())
    }
}

/// Plays the episode with `policy` and draws it to `stem.png` / `stem.svg`; returns the
/// policy's name and the seed.
pub fn draw(
    policy: PolicySpec,
    horizon_slots: Option<u64>,
    stem: &Path,
) -> Result<(String, u64), ReproduceError> {
    let mut s = Setup::Calibrated.scenario()?;
    s = s.with_override("world.users.count", USERS.into())?;
    if let Some(h) = horizon_slots {
        s.world.horizon_slots = h;
    }
    s.policy = policy;
    let seed = SeedPlan::new(REPORT_MASTER).replication(0);
    let mut tracks = Tracks::default();
    run_streaming(&s, seed, Some(&mut tracks))?;
    let mut chart = trajectories_chart(&tracks.0, &s.world.area);
    chart.title = format!(
        "Trajectory of UAV-BSs and users' movement ({} UAVs, {USERS} users, {DRAWN} drawn)",
        s.world.uavs.count
    );
    save(&chart, stem)?;
    Ok((crate::results::policy_label(&s.policy), seed))
}
