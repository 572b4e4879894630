//! The slot's end (MODEL.md steps 7–8 and 1, `(aooi)`): completed tasks update the users' AoI
//! and the shared reward; after the motion stage the tasks of the next slot are drawn, and
//! a new task appears at its user.

use ntnsim_engine::{Scheduler, SimTime};
use rand::RngExt;

use super::draws::task_word;
use super::setup::Setup;
use super::{UserState, WorldError, WorldEvent, WorldStats};
use crate::ids::{TaskId, UserId};
use crate::tasks::Task;

/// Step 7: completed tasks leave their users, every user's AoI advances; returns the reward,
/// the slot's mean AoI negated.
pub(super) fn settle_ages(
    users: &mut [UserState],
    stats: &mut WorldStats,
    slot: u64,
    now: SimTime,
) -> f64 {
    let mut sum_age = 0u64;
    for user in users.iter_mut() {
        let mut newest = None;
        if let Some(task) = user.task.as_mut() {
            task.settle();
            // In event timing the HAP may have finished the task earlier in the slot.
            task.mark_if_complete(now);
            if let Some(at) = task.completed_at() {
                newest = Some(task.generated_slot());
                user.continuous_age.complete(at, task.generated_at());
                user.completed_tasks += 1;
                stats.tasks_completed += 1;
                stats.completed_bits += task.size_bits();
                user.finished_task = user.task.take();
            }
        }
        user.slot_age.end_slot(slot, newest);
        user.continuous_age.advance(now);
        sum_age += user.slot_age.get();
    }
    let mean_age = sum_age as f64 / users.len() as f64;
    stats.sum_mean_slot_aoi += mean_age;
    stats.slots += 1;
    -mean_age
}

/// Whether each user without a pending task gets a new one at the next slot's start (drawn
/// at its coordinates: the user's task substream, block `slot`): a `TaskArrival` at `now`.
pub(super) fn draw_arrivals(
    setup: &Setup,
    users: &mut [UserState],
    slot: u64,
    now: SimTime,
    sched: &mut Scheduler<'_, WorldEvent>,
) -> Result<(), WorldError> {
    let tasks = setup.cfg.tasks;
    for (m, user) in users.iter_mut().enumerate() {
        if user.task.is_none() && user.generated_tasks < tasks.tasks_per_user {
            user.rng_tasks.set_word_pos(task_word(slot));
            if user.rng_tasks.random::<f64>() < tasks.generation_probability {
                let user = UserId::at(m);
                sched.at(now, WorldEvent::TaskArrival { user })?;
            }
        }
    }
    Ok(())
}

/// Step 1: a new task appears at `user` (id `id`) at `now`.
/// At a slot boundary `TaskArrival` comes before the `SlotStart` of the slot it opens (see
/// `EVENT_TABLE`), so its generation slot `F` is `slot`, the one just ended.
pub(super) fn new_task(
    setup: &Setup,
    user: &mut UserState,
    id: UserId,
    stats: &mut WorldStats,
    slot: u64,
    now: SimTime,
) {
    if user.task.is_some() {
        return;
    }
    let size_bits = setup.cfg.tasks.size_bits;
    let uavs = setup.cfg.uavs.count;
    let id = TaskId {
        user: id,
        index: user.generated_tasks,
    };
    user.task = Some(match user.finished_task.take() {
        Some(mut task) => {
            task.renew(id, size_bits, now, slot);
            task
        }
        None => Task::new(id, size_bits, now, slot, uavs),
    });
    user.generated_tasks += 1;
    stats.tasks_generated += 1;
    stats.generated_bits += size_bits;
}
