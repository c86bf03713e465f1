//! `analyze` on a real BorealTC excerpt against values computed independently with numpy
//! (see `fixtures/borealtc/README.md`).
// A test file: clippy.toml lets tests unwrap and index, and this marks its helpers as tests
// too (clippy counts only `#[test]` functions and `cfg(test)` items: rust-clippy#13981).
#![cfg(test)]

use lqri_testing::assert_close;
use std::path::PathBuf;

use lqri_core::ratio::{RatioConfig, WindowFunction};
use lqri_logs::{analyze, read_csv_file};
use serde_json::Value;

fn fixture(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/borealtc").join(name)
}

fn check(expected: &str, signals: &[&str], weights: &[f64], config: RatioConfig) {
    let cols = read_csv_file(&fixture("sandy_loam_imu_06_excerpt.csv"), "time", signals).unwrap();
    let got = analyze(&cols, weights, &config, None).unwrap();
    let want: Value = serde_json::from_str(&std::fs::read_to_string(fixture(expected)).unwrap()).unwrap();
    assert_close!(got.fs_hz, want["fs_hz"].as_f64().unwrap(), 1e-9);
    assert_eq!(got.window_samples as u64, want["window_samples"].as_u64().unwrap());
    let windows = want["windows"].as_array().unwrap();
    assert_eq!(got.windows.len(), windows.len());
    assert_eq!(got.windows.len(), 12);
    for (g, w) in got.windows.iter().zip(windows) {
        assert_close!(g.t_start_s, w["t_start_s"].as_f64().unwrap(), 1e-12);
        let r = w["r"].as_f64().unwrap();
        assert_close!(g.r, r, 1e-9, "{expected} at {}: {} vs {r}", g.t_start_s, g.r);
    }
    assert_eq!(got.rejected_samples, want["rejected_samples"].as_u64().unwrap());
}

#[test]
fn raw_az_matches_numpy() {
    check("expected_az.json", &["az"], &[1.0], RatioConfig::default());
}

#[test]
fn mean_removed_hann_matches_numpy() {
    let c = RatioConfig { remove_mean: true, window: WindowFunction::Hann, ..RatioConfig::default() };
    check("expected_az_mean_removed_hann.json", &["az"], &[1.0], c);
}

#[test]
fn weighted_three_axes_match_numpy() {
    let c = RatioConfig { f_threshold_hz: 10.0, ..RatioConfig::default() };
    check("expected_axyz_weighted_fth10.json", &["ax", "ay", "az"], &[0.2, 0.3, 0.5], c);
}

#[test]
fn raw_ratio_is_spec_order_of_magnitude() {
    // SPEC §11: sandy loam at 0.55 m/s has a median raw r of about 0.0114.
    let cols = read_csv_file(&fixture("sandy_loam_imu_06_excerpt.csv"), "time", &["az"]).unwrap();
    let (median, _, _) = analyze(&cols, &[1.0], &RatioConfig::default(), None).unwrap().summary().unwrap();
    assert!((0.005..0.02).contains(&median), "median r {median}");
}
