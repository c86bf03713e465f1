//! The JSON contract of a benchmark run (`experiment benchmark --json`'s `runs`, and
//! `experiment replay`'s with `at_speed_mps` beside): later checks read these keys.

/// Every run's keys.
pub const BENCH_RUN_FIELDS: [&str; 10] = [
    "terrain",
    "seed",
    "time_s",
    "oracle_time_s",
    "oracle_speed_mps",
    "exceed_fraction",
    "oracle_exceed_fraction",
    "reached",
    "median_over_set_point",
    "oracle_median_over_set_point",
];
