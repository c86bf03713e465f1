//! The JSON contract of a benchmark run (`experiment benchmark --json`'s `runs`, and
//! `experiment replay`'s with `at_speed_mps` beside): later checks read these keys.

/// Every run's keys.
pub const BENCH_RUN_FIELDS: [&str; 8] = [
    "terrain",
    "seed",
    "time_s",
    "oracle_time_s",
    "oracle_speed_mps",
    "exceed_fraction",
    "oracle_exceed_fraction",
    "reached",
];
