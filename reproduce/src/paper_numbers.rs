//! The paper's own numbers (section V of `noma-ntn-aoi.tex`), in one place: the claims table
//! and the calibration score both read them from here.

/// Fig. `fig:userp`: the AoI change when the users' power goes 0.1 → 0.2 W, percent, at 10,
/// 20, 30 and 40 users ("improves by 9.98 %, 9.92 %, 10.86 % and 12.48 %").
pub const USER_POWER_CHANGE: [f64; 4] = [-9.98, -9.92, -10.86, -12.48];
/// …and "10.81 % in overall": the mean of the four (−43.24 / 4 = −10.81).
pub const USER_POWER_OVERALL: f64 = -10.81;

/// Fig. `fig:uavp`: the AoI change "by allocating larger transmission power" to the UAVs,
/// percent (the paper does not say from which power to which: ntnsim takes its axis' ends,
/// 0.1 → 0.5 W).
pub const UAV_POWER_CHANGE: [f64; 4] = [-8.22, -8.32, -11.20, -14.82];
/// …and "10.64 % in overall": the mean of the four (−42.56 / 4 = −10.64).
pub const UAV_POWER_OVERALL: f64 = -10.64;

/// Fig. `subchannelimpact`: the AoI change "by increasing the number of subcarriers", percent
/// (the paper does not say over which range: ntnsim takes its axis' ends, N = 2 → 16).
pub const SUBCHANNELS_CHANGE: [f64; 4] = [-6.98, -7.01, -10.35, -11.98];
