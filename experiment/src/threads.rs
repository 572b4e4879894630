//! Running parallel work on a given number of threads (`--threads`), or on rayon's global
//! pool (all cores) when none is given. Results never depend on it: the work gathers its
//! results in index order.

/// The most worker threads a front end accepts (`--threads`, Python's `threads=`).
pub const MAX_THREADS: usize = 1024;

/// Why `threads` is not a thread count a front end accepts (1 to [`MAX_THREADS`]), if it is
/// not: the one rule the command line and Python check with.
pub fn thread_count_issue(threads: usize) -> Option<String> {
    (!(1..=MAX_THREADS).contains(&threads))
        .then(|| format!("must be at least 1 and at most {MAX_THREADS}, got {threads}"))
}

/// A pool of worker threads could not be started (the operating system refused threads): a
/// failure, not bad input — the thread count itself is checked by the front ends.
#[derive(Debug, thiserror::Error)]
#[error("cannot start {threads} worker threads: {reason}")]
pub struct ThreadPoolError {
    /// The threads asked for.
    pub threads: usize,
    /// What rayon said.
    pub reason: String,
}

/// Runs `work` on a pool of `threads` threads, or on the global pool.
pub fn install<R: Send>(
    threads: Option<usize>,
    work: impl FnOnce() -> R + Send,
) -> Result<R, ThreadPoolError> {
    match threads {
        Some(n) => rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build()
            .map(|pool| pool.install(work))
            .map_err(|e| ThreadPoolError {
                threads: n,
                reason: e.to_string(),
            }),
        None => Ok(work()),
    }
}
