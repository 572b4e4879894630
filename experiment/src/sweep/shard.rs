//! A shard of a sweep (`--shard i/n`): the runs whose index is `i mod n`, for spreading one
//! sweep over the machines of a cluster (a Slurm job array, a Kubernetes indexed job).

/// Which part of a sweep to run: runs whose index is `index (mod count)`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    /// This shard, `0..count`.
    pub index: usize,
    /// The number of shards.
    pub count: usize,
}

impl Shard {
    /// Whether run `index` of the sweep is this shard's.
    pub fn holds(self, index: usize) -> bool {
        index % self.count == self.index
    }
}

impl std::str::FromStr for Shard {
    type Err = String;
    fn from_str(s: &str) -> Result<Shard, String> {
        let (i, n) = s
            .split_once('/')
            .ok_or_else(|| format!("--shard must look like i/n (e.g. 0/4), got {s:?}"))?;
        let index: usize = i
            .trim()
            .parse()
            .map_err(|_| format!("--shard: {i:?} is not a number"))?;
        let count: usize = n
            .trim()
            .parse()
            .map_err(|_| format!("--shard: {n:?} is not a number"))?;
        if count == 0 || index >= count {
            return Err(format!("--shard i/n needs 0 ≤ i < n, got {index}/{count}"));
        }
        Ok(Shard { index, count })
    }
}
