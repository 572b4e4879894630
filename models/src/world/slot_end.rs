//! The slot's end (MODEL.md steps 7–8, `(aooi)`): completed tasks update the users' AoI and
//! the shared reward, UAVs move under C1/C2 and the altitude bounds, users move; then the
//! tasks of the next slot are drawn and it starts.

use ntnsim_engine::{Scheduler, SimTime};
use rand::RngExt;

use super::draws::task_word;
use super::{World, WorldError, WorldEvent};
use crate::geometry::BoundingBox;
use crate::ids::{TaskId, UserId};
use crate::tasks::Task;

impl World {
    /// Steps 7–8: completions, AoI, reward, motion; then the next slot's tasks and start.
    pub(super) fn end_slot(
        &mut self,
        slot: u64,
        sched: &mut Scheduler<'_, WorldEvent>,
    ) -> Result<(), WorldError> {
        let now = sched.now();
        self.settle_ages(slot, now);
        self.move_entities();
        self.done = self.all_tasks_completed() || slot >= self.cfg.horizon_slots;
        if self.done {
            return Ok(());
        }
        self.draw_arrivals(slot, now, sched)?;
        sched.at(now, WorldEvent::SlotStart { slot: slot + 1 })?;
        Ok(())
    }

    /// Step 7: completed tasks leave their users, every user's AoI advances, the reward is
    /// the slot's mean AoI, negated.
    fn settle_ages(&mut self, slot: u64, now: SimTime) {
        let mut sum_age = 0u64;
        for user in &mut self.users {
            let mut newest = None;
            if let Some(task) = user.task.as_mut() {
                task.settle();
                // In event timing the HAP may have finished the task earlier in the slot.
                task.mark_if_complete(now);
                if let Some(at) = task.completed_at() {
                    newest = Some(task.generated_slot());
                    user.continuous_age.complete(at, task.generated_at());
                    user.completed_tasks += 1;
                    self.stats.tasks_completed += 1;
                    self.stats.completed_bits += task.size_bits();
                    user.finished_task = user.task.take();
                }
            }
            user.slot_age.end_slot(slot, newest);
            user.continuous_age.advance(now);
            sum_age += user.slot_age.get();
        }
        let mean_age = sum_age as f64 / self.users.len() as f64;
        self.reward = -mean_age;
        self.stats.sum_mean_slot_aoi += mean_age;
        self.stats.slots += 1;
    }

    /// Whether each user without a pending task gets a new one at the next slot's start
    /// (drawn at its coordinates: the user's task substream, block `slot`).
    fn draw_arrivals(
        &mut self,
        slot: u64,
        now: SimTime,
        sched: &mut Scheduler<'_, WorldEvent>,
    ) -> Result<(), WorldError> {
        let tasks = self.cfg.tasks;
        for (m, user) in self.users.iter_mut().enumerate() {
            if user.task.is_none() && user.generated_tasks < tasks.tasks_per_user {
                user.rng_tasks.set_word_pos(task_word(slot));
                if user.rng_tasks.random::<f64>() < tasks.generation_probability {
                    sched.at(
                        now,
                        WorldEvent::TaskArrival {
                            user: UserId::at(m),
                        },
                    )?;
                }
            }
        }
        Ok(())
    }

    /// Step 8: UAVs by their velocities under C1/C2 and the limits; users by their mobility.
    fn move_entities(&mut self) {
        let dt = self.cfg.slot_s;
        let area = self.cfg.area;
        for user in &mut self.users {
            self.mobility
                .step(&mut user.mobility, &area, dt, &mut user.rng_mobility);
        }
        let bbox = BoundingBox::of(self.users.iter().map(|u| &u.mobility.position));
        let mut positions = std::mem::take(&mut self.scratch.positions);
        positions.clear();
        positions.extend(self.uavs.iter().map(|u| u.position));
        self.cfg.uavs.kinematics.step(
            &mut positions,
            &self.plan.uav_velocity,
            dt,
            bbox.as_ref(),
            &mut self.counters,
        );
        for (u, p) in self.uavs.iter_mut().zip(&positions) {
            u.position = *p;
        }
        self.scratch.positions = positions;
    }

    /// Step 1: a new task appears at `user`. At a slot boundary `TaskArrival` comes before the
    /// `SlotStart` of the slot it opens (see `EVENT_TABLE`), so its generation slot `F` is
    /// the one just ended.
    pub(super) fn new_task_at_start(&mut self, user: UserId, now: SimTime) {
        let generated_slot = self.slot;
        let u = &mut self.users[user.index()];
        if u.task.is_some() {
            return;
        }
        let size = self.cfg.tasks.size_bits;
        let id = TaskId {
            user,
            index: u.generated_tasks,
        };
        u.task = Some(match u.finished_task.take() {
            Some(mut task) => {
                task.renew(id, size, now, generated_slot);
                task
            }
            None => Task::new(id, size, now, generated_slot, self.uavs.len()),
        });
        u.generated_tasks += 1;
        self.stats.tasks_generated += 1;
        self.stats.generated_bits += size;
    }
}
