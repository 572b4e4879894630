//! Running parallel work on a given number of threads (`--threads`), or on rayon's global
//! pool (all cores) when none is given. Results never depend on it: the work gathers its
//! results in index order.

/// Runs `work` on a pool of `threads` threads, or on the global pool; an error says why the
/// pool could not be built.
pub fn install<R: Send>(
    threads: Option<usize>,
    work: impl FnOnce() -> R + Send,
) -> Result<R, String> {
    match threads {
        Some(n) => rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build()
            .map(|pool| pool.install(work))
            .map_err(|e| format!("--threads {n}: {e}")),
        None => Ok(work()),
    }
}

/// Sets `RAYON_NUM_THREADS` to the number of logical cores when it is unset. candle asks for
/// its thread count before every matrix product and, without the variable, re-reads
/// `/proc/cpuinfo` each time (`num_cpus::get_physical`): measured at half the wall time of a
/// search generation on the paper scenario (20.7 s → 10.0 s for 5 generations), and most of
/// its system time. Rayon's own default is the same count, so no pool changes size; results
/// never depend on it anyway.
///
/// # Safety
/// Changes the process environment: call it before any other thread starts (first thing in
/// `main`).
pub unsafe fn settle_thread_count() {
    if std::env::var_os("RAYON_NUM_THREADS").is_none() {
        let n = std::thread::available_parallelism().map_or(1, |n| n.get());
        // SAFETY: the caller guarantees no other thread runs yet.
        unsafe { std::env::set_var("RAYON_NUM_THREADS", n.to_string()) };
    }
}
