//! Benchmarks reachable from the command line (`ntnsim bench …`).
//!
//! Wall-clock time is measured here and only here: it is reported, never fed back into a
//! result.

pub mod hold;
pub mod noma;
pub mod scale;
pub mod slots;
pub mod train;

use serde::Serialize;

/// The median of `values` (the mean of the middle two for an even count); `None` if empty.
pub fn median(values: &[f64]) -> Option<f64> {
    if values.is_empty() {
        return None;
    }
    let mut sorted = values.to_vec();
    sorted.sort_by(f64::total_cmp);
    let mid = sorted.len() / 2;
    Some(if sorted.len().is_multiple_of(2) {
        (sorted[mid - 1] + sorted[mid]) / 2.0
    } else {
        sorted[mid]
    })
}

/// The process's peak resident set so far (Linux `/proc/self/status` `VmHWM`), bytes; `None`
/// where that file is not there.
pub fn peak_rss_bytes() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kib: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib * 1024)
}

/// Where a benchmark ran, written beside its figures.
#[derive(Debug, Clone, Serialize)]
pub struct MachineInfo {
    /// Logical CPUs available to the process.
    pub cpus: usize,
    /// Target architecture.
    pub arch: &'static str,
    /// Operating system.
    pub os: &'static str,
}

impl MachineInfo {
    /// Reads the current machine.
    pub fn current() -> Self {
        MachineInfo {
            cpus: std::thread::available_parallelism().map_or(1, |n| n.get()),
            arch: std::env::consts::ARCH,
            os: std::env::consts::OS,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::median;

    #[test]
    fn median_of_odd_and_even_counts() {
        assert_eq!(median(&[]), None);
        assert_eq!(median(&[3.0, 1.0, 2.0]), Some(2.0));
        assert_eq!(median(&[4.0, 1.0, 3.0, 2.0]), Some(2.5));
    }
}
