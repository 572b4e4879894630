//! The reproduction's global index space over its sweeps (`reproduce::spread::sweep_shards`):
//! by hand, and every run in exactly one shard with the shares at most one run apart.

use ntnsim_experiment::sweep::Shard;
use ntnsim_reproduce::spread::sweep_shards;

#[test]
fn rotation_by_hand() {
    // Sweeps of 3, 5 and 2 runs hold global indices 0–2, 3–7 and 8–9. Shard 1 of 4 takes the
    // global 1, 5 and 9: sweep 0's run 1 (its shard 1), sweep 1's run 5 − 3 = 2 (its shard
    // (1 − 3) mod 4 = 2), sweep 2's run 9 − 8 = 1 (its shard (1 − 8) mod 4 = 1).
    let got = sweep_shards(&[3, 5, 2], Shard { index: 1, count: 4 });
    let indices: Vec<usize> = got.iter().map(|s| s.index).collect();
    assert_eq!(indices, vec![1, 2, 1]);
    assert!(got.iter().all(|s| s.count == 4));
}

#[test]
fn every_run_is_in_exactly_one_shard_and_the_shares_are_even() {
    let sizes = [7, 1, 12, 5, 0, 9];
    let total: usize = sizes.iter().sum();
    for n in 1..=9 {
        let mut held = vec![0usize; total];
        let mut shares = Vec::new();
        for i in 0..n {
            let shards = sweep_shards(&sizes, Shard { index: i, count: n });
            let mut offset = 0;
            let mut share = 0;
            for (size, shard) in sizes.iter().zip(&shards) {
                for k in 0..*size {
                    if shard.holds(k) {
                        held[offset + k] += 1;
                        share += 1;
                    }
                }
                offset += size;
            }
            shares.push(share);
        }
        assert!(held.iter().all(|&h| h == 1), "n = {n}: {held:?}");
        let (lo, hi) = (shares.iter().min(), shares.iter().max());
        assert!(
            hi.zip(lo).is_some_and(|(h, l)| h - l <= 1),
            "n = {n}: shares {shares:?}"
        );
    }
}
