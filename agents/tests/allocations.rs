//! A step of the world allocates nothing once warm (`Scratch`, `Planner` and the env's
//! buffers are reused from slot to slot): counted by a global allocator that tallies every
//! allocation made while the counting is on. "Warm" is when every buffer has reached the size
//! the episodes need: the episodes are played once to warm up, then played again counted,
//! on the sparse path runs take and on the dense path learners take, in both timings.

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};

use ntnsim_agents::baselines::GreedyPolicy;
use ntnsim_agents::episode::Player;
use ntnsim_env::Env;
use ntnsim_models::world::{Timing, WorldConfig};

struct Counting;

static COUNTING: AtomicBool = AtomicBool::new(false);
static ALLOCATIONS: AtomicU64 = AtomicU64::new(0);

// SAFETY: every call is handed to the system allocator unchanged; only a counter is added.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        if COUNTING.load(Ordering::Relaxed) {
            ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        }
        // SAFETY: the caller's contract, passed on.
        unsafe { System.alloc(layout) }
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: the caller's contract, passed on.
        unsafe { System.dealloc(ptr, layout) }
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        if COUNTING.load(Ordering::Relaxed) {
            ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        }
        // SAFETY: the caller's contract, passed on.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// Allocations made by the steps (not the resets) of `episodes` episodes of greedy, played a
/// second time.
fn allocations_while_stepping(timing: Timing, dense: bool, episodes: u64) -> u64 {
    let cfg = WorldConfig {
        timing,
        ..WorldConfig::default()
    };
    let mut env = Env::new(cfg).expect("the paper's world");
    let mut policy = GreedyPolicy::default();
    let mut player = if dense {
        Player::dense()
    } else {
        Player::new()
    };
    let mut counted = 0;
    for (k, seed) in (0..episodes).chain(0..episodes).enumerate() {
        player.begin(&mut env, &mut policy, seed).expect("reset");
        ALLOCATIONS.store(0, Ordering::Relaxed);
        COUNTING.store(k as u64 >= episodes, Ordering::Relaxed);
        while !env.is_done() {
            player.step(&mut env, &mut policy).expect("a valid step");
        }
        COUNTING.store(false, Ordering::Relaxed);
        counted += ALLOCATIONS.load(Ordering::Relaxed);
        player.end(&mut env);
    }
    counted
}

#[test]
fn a_warm_step_allocates_nothing() {
    for timing in [Timing::Slotted, Timing::Event] {
        for dense in [false, true] {
            let n = allocations_while_stepping(timing, dense, 3);
            assert_eq!(n, 0, "{timing:?} timing, dense {dense}: {n} allocations");
        }
    }
}
