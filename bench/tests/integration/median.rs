//! The statistic every benchmark reports.

use ntnsim_bench::median;

#[test]
fn median_of_odd_and_even_counts() {
    assert_eq!(median(&[]), None);
    // Sorted 1, 2, 3: the middle one.
    assert_eq!(median(&[3.0, 1.0, 2.0]), Some(2.0));
    // Sorted 1, 2, 3, 4: the mean of 2 and 3.
    assert_eq!(median(&[4.0, 1.0, 3.0, 2.0]), Some(2.5));
}
