//! A sweep's records are read back (to resume, to build `sweep.csv`, to merge shards) and
//! written again by `merge`, so every number must survive JSON both ways bit for bit: a
//! merged folder is byte for byte the unsharded one. serde_json's default float parser is
//! not correctly rounded (it can land one ulp off); the workspace enables its
//! `float_roundtrip` feature, and these tests hold it there.

use proptest::prelude::*;

fn round_trip(x: f64) -> f64 {
    let text = serde_json::to_string(&x).expect("a finite f64 serialises");
    serde_json::from_str(&text).expect("what serde_json wrote, it reads")
}

#[test]
fn the_values_the_cluster_test_found_survive() {
    // Found by scripts/slurm-test: summaries of fig_uav_power at horizon 1000 whose merged
    // records differed from the unsharded ones in the last digit before the fix
    // (184.87028552456835 came back as 184.87028552456837, 11.590499999999997 as
    // 11.590499999999995, 11.359499999999999 as 11.3595).
    for x in [
        184.870_285_524_568_35,
        11.590_499_999_999_997,
        11.433_999_999_999_997,
        11.359_499_999_999_999,
    ] {
        assert_eq!(round_trip(x).to_bits(), x.to_bits(), "{x:?}");
    }
}

#[test]
fn summary_records_survive_json_whole() {
    // A value inside a record, as merge reads it: through serde_json::Value.
    let x = 184.870_285_524_568_35_f64;
    let value: serde_json::Value =
        serde_json::from_str(&format!("{{\"mean_slot_aoi\": {x:?}}}")).expect("valid JSON");
    assert_eq!(
        value["mean_slot_aoi"].as_f64().map(f64::to_bits),
        Some(x.to_bits())
    );
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(20_000))]
    #[test]
    fn every_finite_f64_survives_json(bits in any::<u64>()) {
        let x = f64::from_bits(bits);
        prop_assume!(x.is_finite());
        prop_assert_eq!(round_trip(x).to_bits(), x.to_bits());
    }
}
