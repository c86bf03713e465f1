//! Irregular stamps: out of order, duplicated, jittered, with gaps. Windows are defined by
//! time, so what is not lost must come out as from a regular log, and what is lost is counted.
// A test file: clippy.toml lets tests unwrap and index, and this marks its helpers as tests
// too (clippy counts only `#[test]` functions and `cfg(test)` items: rust-clippy#13981).
#![cfg(test)]

use lqri_core::ratio::RatioConfig;
use lqri_logs::{Analysis, CsvColumns, analyze};
use lqri_testing::assert_close;
use proptest::prelude::*;

const FS: f64 = 100.0;

/// A 100 Hz log of gravity, a 12 Hz tone whose amplitude changes every second, and a slow
/// wave, sampled at `times`.
fn log_at(times: &[f64]) -> CsvColumns {
    let az = times
        .iter()
        .map(|&t| {
            let amp = 0.2 + 0.1 * (t.floor() % 5.0);
            9.81 + amp * (std::f64::consts::TAU * 12.0 * t).sin()
                + 0.5 * (std::f64::consts::TAU * 1.3 * t).cos()
        })
        .collect();
    CsvColumns {
        source: "log.csv".into(),
        time_s: times.to_vec(),
        signals: vec![az],
        signal_names: vec!["az".into()],
    }
}

fn regular(n: usize) -> Vec<f64> {
    (0..n).map(|i| i as f64 / FS).collect()
}

fn run(columns: &CsvColumns, fs: Option<f64>) -> Analysis {
    analyze(columns, &[1.0], &RatioConfig::default(), fs).unwrap()
}

#[test]
fn shuffled_rows_give_the_regular_result_and_are_counted() {
    let clean = log_at(&regular(1000));
    let mut shuffled = clean.clone();
    // Swap the neighbours at i = 0, 7, …, 994: 143 samples stamped before their predecessor.
    for i in (0..998).step_by(7) {
        shuffled.time_s.swap(i, i + 1);
        shuffled.signals[0].swap(i, i + 1);
    }
    let (a, b) = (run(&clean, None), run(&shuffled, None));
    assert_eq!(a.windows.len(), 10);
    assert_eq!(a.windows, b.windows);
    assert_eq!(b.timing.out_of_order, 143);
    assert_eq!(b.timing.duplicates, 0);
    assert_eq!(a.timing.out_of_order, 0);
}

#[test]
fn duplicated_rows_are_dropped_and_counted() {
    let clean = log_at(&regular(1000));
    let mut doubled = clean.clone();
    for i in (0..1000).rev().step_by(10) {
        doubled.time_s.insert(i, clean.time_s[i]);
        // The duplicate carries another value: the first one read is kept.
        doubled.signals[0].insert(i + 1, 1e3);
    }
    let b = run(&doubled, None);
    assert_eq!(b.timing.duplicates, 100);
    assert_eq!(run(&clean, None).windows.len(), b.windows.len());
    for (x, y) in run(&clean, None).windows.iter().zip(&b.windows) {
        assert_close!(x.r, y.r, 1e-12, "{x:?} vs {y:?}");
    }
}

#[test]
fn a_gap_is_reported_and_only_the_windows_it_touches_are_skipped() {
    let full = regular(1000);
    // Half a second missing in the middle of window 4.
    let gapped: Vec<f64> = full.iter().copied().filter(|t| !(4.2..4.7).contains(t)).collect();
    let (a, b) = (run(&log_at(&full), None), run(&log_at(&gapped), Some(FS)));
    assert_eq!(b.timing.gaps, 1);
    assert_close!(b.timing.longest_step_s, 0.51, 1e-9, "{}", b.timing.longest_step_s);
    assert_eq!(b.timing.skipped_windows, 1);
    // The windows keep their numbers on the grid: window 4 is missing, not renumbered away.
    let numbers: Vec<u64> = b.windows.iter().map(|w| w.index).collect();
    assert_eq!(numbers, [0, 1, 2, 3, 5, 6, 7, 8, 9]);
    // Before the gap, the full log's windows; after it, the grid starts at 4.7 s, as the log's
    // tail analysed alone has it.
    assert_eq!(b.windows[..4], a.windows[..4]);
    let tail: Vec<f64> = full.iter().copied().filter(|t| *t >= 4.7 - 1e-9).collect();
    let after = run(&log_at(&tail), Some(FS));
    assert_eq!(after.windows.len(), 5);
    for (x, y) in after.windows.iter().zip(&b.windows[4..]) {
        assert_eq!((x.t_start_s, x.r), (y.t_start_s, y.r));
    }
}

#[test]
fn a_missing_sample_is_interpolated_and_counted() {
    let mut times = regular(500);
    times.remove(250);
    let (a, b) = (run(&log_at(&regular(500)), None), run(&log_at(&times), Some(FS)));
    assert_eq!((b.timing.gaps, b.timing.skipped_windows, b.timing.resampled_windows), (0, 0, 1));
    assert_eq!(b.windows.len(), 5);
    // Only window 2 holds the interpolated slot.
    for (i, (x, y)) in a.windows.iter().zip(&b.windows).enumerate() {
        if i == 2 {
            assert_close!(x.r, y.r, 0.05, "{x:?} vs {y:?}");
        } else {
            assert_eq!(x, y);
        }
    }
}

#[test]
fn jittered_stamps_of_a_steady_sensor_give_its_own_windows() {
    // A sensor sampling every 10 ms, stamped up to ±45 % of a period off (on receipt, say).
    let times: Vec<f64> =
        (0..1000).map(|i| (i as f64 + 0.45 * ((i * 7919 % 101) as f64 / 50.0 - 1.0)) / FS).collect();
    let mut jittered = log_at(&regular(1000));
    jittered.time_s = times;
    let (a, b) = (run(&log_at(&regular(1000)), None), run(&jittered, Some(FS)));
    assert_eq!((b.timing.resampled_windows, b.timing.short_windows, b.timing.surplus_samples), (0, 0, 0));
    let r = |a: &Analysis| a.windows.iter().map(|w| w.r).collect::<Vec<_>>();
    assert_eq!(r(&a), r(&b));
}

#[test]
fn regular_stamps_with_rounding_noise_are_used_as_they_are() {
    let times: Vec<f64> = (0..1000).map(|i| i as f64 * 0.01 + 1e-13 * (i % 3) as f64).collect();
    let b = run(&log_at(&times), None);
    assert_eq!(b.timing.resampled_windows, 0);
    assert_eq!(b.windows.len(), 10);
}

#[test]
fn a_stamp_far_in_the_future_is_jumped_to_not_walked_to() {
    // Five 1 s windows, then one stamp 1e9 s ahead: the empty windows between are skipped in
    // one step and counted (walking them one by one would take a billion steps).
    let mut times = regular(500);
    times.push(1e9);
    let b = run(&log_at(&times), None);
    assert_eq!(b.windows.len(), 5);
    assert_eq!(b.timing.gaps, 1);
    // Windows 5 … 999 999 998 are empty (the measured window is a hair over 1 s); the grid
    // starts again at the far sample.
    assert_eq!(b.timing.skipped_windows, 999_999_994);
}

#[test]
fn a_stamp_no_grid_can_be_laid_at_is_rejected_as_a_non_finite_one_is() {
    // At 1e300 s (or −1e308, or −1e22) a double cannot resolve a sample period: such a stamp
    // used to stall the analysis (−1e308) or give a million windows of r = 0 (−1e22).
    let clean = run(&log_at(&regular(1000)), None);
    for far in [1e300, -1e308, -1e22, 1e15] {
        let mut columns = log_at(&regular(1000));
        columns.time_s[4] = far;
        let b = run(&columns, None);
        assert_eq!(b.rejected_samples, 1, "{far}");
        assert_eq!(b.timing.resampled_windows, 1, "{far}: the missing sample is bridged");
        assert_eq!(b.windows.len(), clean.windows.len(), "{far}");
        assert_eq!(b.windows[1..], clean.windows[1..], "{far}");
    }
}

#[test]
fn the_rate_is_measured_on_sorted_stamps() {
    // Every pair of rows swapped used to give 33.3 Hz; a fully reversed log was refused.
    let clean = log_at(&regular(1000));
    let mut swapped = clean.clone();
    for i in (0..1000).step_by(2) {
        swapped.time_s.swap(i, i + 1);
        swapped.signals[0].swap(i, i + 1);
    }
    let mut reversed = clean.clone();
    reversed.time_s.reverse();
    reversed.signals[0].reverse();
    let a = run(&clean, None);
    for b in [run(&swapped, None), run(&reversed, None)] {
        assert_close!(b.fs_hz, 100.0, 1e-9, "{}", b.fs_hz);
        assert_eq!(b.windows, a.windows);
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(300))]

    /// Whatever the stamps, no panic; every ratio is in [0, 1]; the counts add up.
    #[test]
    fn any_stamps(steps in prop::collection::vec(-0.02f64..0.05, 0..600), nan_every in 0usize..50) {
        let mut t = 0.0;
        let mut times = Vec::with_capacity(steps.len());
        for (i, s) in steps.iter().enumerate() {
            t += s;
            times.push(if nan_every > 0 && i % nan_every == 0 { f64::NAN } else { t });
        }
        let columns = log_at(&times);
        if let Ok(a) = analyze(&columns, &[1.0], &RatioConfig::default(), Some(FS)) {
            prop_assert!(a.windows.iter().all(|w| (0.0..=1.0).contains(&w.r)));
            let finite = times.iter().filter(|t| t.is_finite()).count() as u64;
            prop_assert!(a.timing.duplicates <= finite);
            prop_assert!(a.rejected_samples <= times.len() as u64);
            prop_assert!(a.windows.windows(2).all(|p| p[1].t_start_s > p[0].t_start_s));
        }
    }

    /// A wheel or odometry track in any order, with non-finite samples: the windows' mean and
    /// range are those of a slow filter over every sample, and what was dropped is counted.
    #[test]
    fn a_speed_track_in_any_order_answers_like_a_filter(
        samples in prop::collection::vec((0.0f64..10.0, -1.0f64..1.0, -2.0f64..2.0, 0u8..20), 0..300),
        t0 in 0.0f64..10.0,
        width in 0.0f64..3.0,
    ) {
        let bad = |k: u8| if k == 0 { f64::NAN } else { 0.0 };
        let time: Vec<f64> = samples.iter().map(|s| s.0 + bad(s.3)).collect();
        let speed: Vec<f64> = samples.iter().map(|s| s.1 + if s.3 == 1 { f64::INFINITY } else { 0.0 }).collect();
        let yaw: Vec<f64> = samples.iter().map(|s| s.2).collect();
        let track = lqri_logs::SpeedTrack::new(&time, &speed, &yaw);
        let kept: Vec<usize> = (0..samples.len()).filter(|&i| time[i].is_finite() && speed[i].is_finite()).collect();
        prop_assert_eq!(track.rejected as usize, samples.len() - kept.len());
        prop_assert_eq!(track.len(), kept.len());
        let inside: Vec<usize> = kept.iter().copied().filter(|&i| (t0..t0 + width).contains(&time[i])).collect();
        let mean = (!inside.is_empty()).then(|| inside.iter().map(|&i| speed[i]).sum::<f64>() / inside.len() as f64);
        match (track.mean_between(t0, t0 + width), mean) {
            (Some(a), Some(b)) => prop_assert!((a - b).abs() < 1e-12, "{} vs {}", a, b),
            (a, b) => prop_assert_eq!(a, b),
        }
        let range = track.range_between(t0, t0 + width);
        prop_assert_eq!(range.is_some(), !inside.is_empty());
        if let Some((lo, hi, turn)) = range {
            let lo_want = inside.iter().map(|&i| speed[i]).fold(f64::INFINITY, f64::min);
            let hi_want = inside.iter().map(|&i| speed[i]).fold(f64::NEG_INFINITY, f64::max);
            let turn_want = inside.iter().map(|&i| yaw[i].abs()).fold(0.0, f64::max);
            prop_assert_eq!((lo, hi, turn), (lo_want, hi_want, turn_want));
        }
    }
}

#[test]
fn a_stray_early_stamp_does_not_move_the_grid_of_the_data_after_it() {
    // 20 s at 100 Hz stamped from 1.7e9 s with ±20 µs of jitter, and one row stamped 0 in
    // front: the measured rate's parts-per-million error, times 1.7e9 s, used to misalign and
    // resample every window (median r 0.868 instead of 0.922 in a real case).
    let times: Vec<f64> =
        (0..2000).map(|i| 1.7e9 + i as f64 / FS + 2e-5 * ((i * 7919 % 13) as f64 / 6.0 - 1.0)).collect();
    let clean = run(&log_at(&times), None);
    let mut with_stray = vec![0.0];
    with_stray.extend(&times);
    let mut columns = log_at(&times);
    columns.time_s = with_stray;
    columns.signals[0].insert(0, 9.81);
    let b = run(&columns, None);
    assert_eq!(b.windows.len(), clean.windows.len());
    for (x, y) in clean.windows.iter().zip(&b.windows) {
        assert!((x.r - y.r).abs() < 1e-12 && x.t_start_s == y.t_start_s, "{x:?} vs {y:?}");
    }
    assert_eq!(b.timing.resampled_windows, clean.timing.resampled_windows);
}
