//! How much memory a run may plan for: what the machine has (`MemTotal` of `/proc/meminfo`),
//! or 8 GiB where that cannot be read. Inputs whose up-front allocations would exceed it are
//! refused with the estimate, instead of aborting on a failed allocation.

/// The limit, bytes.
pub fn limit_bytes() -> u128 {
    std::fs::read_to_string("/proc/meminfo")
        .ok()
        .and_then(|text| {
            let line = text.lines().find(|l| l.starts_with("MemTotal:"))?;
            let kib: u128 = line.split_whitespace().nth(1)?.parse().ok()?;
            Some(kib * 1024)
        })
        .unwrap_or(8 << 30)
}
