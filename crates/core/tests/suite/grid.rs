//! The time grid against a slow, obvious oracle of its rule, and the bars of a real IMU's
//! timing: stamps jittered by up to half a period change no window, a real 0.3 s gap drops one.
// A test file: clippy.toml lets tests unwrap and index, and this marks its helpers as tests
// too (clippy counts only `#[test]` functions and `cfg(test)` items: rust-clippy#13981).
#![cfg(test)]

use lqri_core::grid::{GridMeter, GridStep, longest_gap_s, max_missing};
use lqri_core::ratio::{RatioConfig, RatioMeter, WindowEnd};
use proptest::prelude::*;

fn config(fs_hz: f64) -> RatioConfig {
    RatioConfig { fs_hz, ..RatioConfig::default() }
}

/// A vibration with power either side of the 5 Hz threshold.
fn signal(t: f64) -> f64 {
    9.81 + (t * 11.0).sin() + 0.7 * (t * 90.0).sin()
}

/// Every window's end, in order, fed through the grid.
fn through_grid(fs_hz: f64, stamps: &[f64], values: &[f64]) -> (Vec<WindowEnd>, GridMeter) {
    let mut grid = GridMeter::new(&config(fs_hz), &[1.0]).unwrap();
    let mut ends = Vec::new();
    for (&t, &v) in stamps.iter().zip(values) {
        if let GridStep::Ended(end) = grid.push(t, &[v]) {
            ends.push(end);
        }
    }
    (ends, grid)
}

/// Every window's end with the samples fed straight to the meter, as a regular log is.
fn direct(fs_hz: f64, values: &[f64]) -> Vec<WindowEnd> {
    let mut meter = RatioMeter::new(&config(fs_hz), &[1.0]).unwrap();
    values.iter().filter_map(|v| meter.push(&[*v])).collect()
}

/// The rule written out segment by segment: every sample's slot first, then the slots'
/// values (interpolated by slot between kept samples where none came), then the windows, each
/// judged by its missing slots and its non-finite values, with a fresh meter per window.
fn oracle(fs_hz: f64, stamps: &[f64], values: &[f64]) -> Vec<WindowEnd> {
    let cfg = config(fs_hz);
    let n = cfg.window_samples() as u64;
    let (period, gap) = (1.0 / fs_hz, longest_gap_s(fs_hz, cfg.window_s));
    let mut ends = Vec::new();
    let mut start = 0;
    while start < stamps.len() {
        let mut end = start + 1;
        while end < stamps.len() && stamps[end] - stamps[end - 1] <= gap {
            end += 1;
        }
        // (slot, value) of the kept samples; the windows a surplus non-finite sample spoils.
        let mut kept: Vec<(u64, f64)> = vec![(0, values[start])];
        let mut spoiled_windows = std::collections::BTreeSet::new();
        for i in start + 1..end {
            let x = (stamps[i] - stamps[start]) / period;
            let next = kept.last().unwrap().0 + 1;
            if x <= next as f64 - 1.0 + 1e-6 {
                if !values[i].is_finite() {
                    spoiled_windows.insert(next / n);
                }
                continue;
            }
            let slot = if x < next as f64 + 1.0 - 1e-6 { next } else { (x.round() as u64).max(next + 1) };
            kept.push((slot, values[i]));
        }
        let last_slot = kept.last().unwrap().0;
        let mut slots = vec![(f64::NAN, false); last_slot as usize + 1];
        for pair in kept.windows(2) {
            let ((a, va), (b, vb)) = (pair[0], pair[1]);
            for s in a + 1..b {
                let f = (s - a) as f64 / (b - a) as f64;
                slots[s as usize] = (va + (vb - va) * f, true);
            }
        }
        for &(s, v) in &kept {
            slots[s as usize] = (v, false);
        }
        for w in 0..(last_slot + 1) / n {
            let window = &slots[(w * n) as usize..((w + 1) * n) as usize];
            let missing = window.iter().filter(|(_, m)| *m).count();
            let good = missing <= max_missing(n as usize)
                && window.iter().all(|(v, _)| v.is_finite())
                && !spoiled_windows.contains(&w);
            let mut meter = RatioMeter::new(&cfg, &[1.0]).unwrap();
            let ratio = window.iter().filter_map(|(v, _)| meter.push(&[*v])).last().unwrap();
            ends.push(if good { ratio } else { WindowEnd::Discarded });
        }
        start = end;
    }
    ends
}

/// splitmix64 as a uniform draw in [0, 1): the same on every machine.
fn uniforms(seed: u64) -> impl FnMut() -> f64 {
    let mut state = seed.wrapping_mul(0x9E37_79B9_7F4A_7C15);
    move || {
        state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        (z ^ (z >> 31)) as f64 / (u64::MAX as f64 + 1.0)
    }
}

#[test]
fn regular_samples_are_fed_as_they_are() {
    let stamps: Vec<f64> = (0..600).map(|k| 1.7e9 + k as f64 / 60.0).collect();
    let values: Vec<f64> = stamps.iter().map(|t| signal(t - 1.7e9)).collect();
    let (ends, grid) = through_grid(60.0, &stamps, &values);
    assert_eq!(ends, direct(60.0, &values), "bit for bit");
    assert_eq!((grid.counts().resampled_windows, grid.counts().breaks), (0, 0));
}

#[test]
fn stamps_jittered_by_up_to_half_a_period_change_no_window_at_60_and_100_hz() {
    for fs in [60.0, 100.0] {
        for seed in 0..5 {
            let mut uniform = uniforms(seed);
            // The sensor samples every period; its stamps are off by up to half a period.
            let values: Vec<f64> = (0..(60.0 * fs) as usize).map(|k| signal(k as f64 / fs)).collect();
            let stamps: Vec<f64> =
                (0..values.len()).map(|k| (k as f64 + 0.5 * (2.0 * uniform() - 1.0)) / fs).collect();
            let (ends, grid) = through_grid(fs, &stamps, &values);
            assert_eq!(ends.len(), 60, "{fs} Hz seed {seed}");
            assert_eq!(ends, direct(fs, &values), "{fs} Hz seed {seed}: the sensor's own windows");
            assert_eq!(
                grid.counts(),
                lqri_core::grid::GridCounts { points: 60 * fs as u64, ..Default::default() }
            );
        }
    }
}

#[test]
fn an_imu_stamped_at_a_faster_loops_ticks_gives_its_own_windows() {
    // A 60 Hz IMU read by a 100 Hz loop that stamps each sample with its tick: steps of one or
    // two ticks (the measurement that dropped 43 of 46 windows).
    let values: Vec<f64> = (0..3600).map(|k| signal(k as f64 / 60.0)).collect();
    let stamps: Vec<f64> = (0..3600).map(|k| ((k as f64 / 60.0) * 100.0).floor() / 100.0 + 0.01).collect();
    let (ends, _) = through_grid(60.0, &stamps, &values);
    assert_eq!(ends, direct(60.0, &values));
}

#[test]
fn a_real_gap_of_a_third_of_a_second_drops_its_window_and_says_so() {
    let stamps: Vec<f64> = (0..1000).map(|k| k as f64 / 100.0).filter(|t| !(4.5..4.8).contains(t)).collect();
    let values: Vec<f64> = stamps.iter().map(|&t| signal(t)).collect();
    let (ends, grid) = through_grid(100.0, &stamps, &values);
    let counts = grid.counts();
    assert_eq!((counts.breaks, counts.gap_windows), (1, 1));
    // Windows 0-3 before it; the grid starts again at 4.8 s: 4.8-5.8 … 8.8-9.8.
    assert_eq!(ends.len(), 4 + 5);
    assert!(ends.iter().all(|e| matches!(e, WindowEnd::Ratio(_))));
    assert_eq!(grid.meter_counts().discarded_windows, 1);
}

#[test]
fn missing_samples_are_bridged_up_to_a_tenth_of_a_window() {
    let run = |keep: &dyn Fn(usize) -> bool| {
        let stamps: Vec<f64> = (0..1000).filter(|&k| keep(k)).map(|k| k as f64 / 100.0).collect();
        let values: Vec<f64> = stamps.iter().map(|&t| signal(t)).collect();
        through_grid(100.0, &stamps, &values)
    };
    // Every fifth sample lost: 20 % missing, each step two periods (the last, 9.99 s, too:
    // the tenth window has no last slot).
    let (ends, grid) = run(&|k| k % 5 != 4);
    assert_eq!(ends.len(), 9);
    assert!(ends.iter().all(|e| *e == WindowEnd::Discarded));
    assert_eq!(grid.counts().short_windows, ends.len() as u64);
    // One in twenty lost (5 %): bridged, each window resampled.
    let (ends, grid) = run(&|k| k % 20 != 7);
    assert_eq!(ends.len(), 10);
    assert!(ends.iter().all(|e| matches!(e, WindowEnd::Ratio(_))), "{ends:?}");
    assert_eq!(grid.counts().resampled_windows, 10);
}

#[test]
fn an_imu_slower_than_configured_gives_no_window_and_a_faster_one_its_surplus() {
    let run = |rate: f64| {
        let stamps: Vec<f64> = (0..(10.0 * rate) as usize).map(|k| k as f64 / rate).collect();
        let values: Vec<f64> = stamps.iter().map(|&t| signal(t)).collect();
        through_grid(60.0, &stamps, &values)
    };
    let (slow, grid) = run(48.0);
    assert!(!slow.is_empty() && slow.iter().all(|e| *e == WindowEnd::Discarded));
    assert_eq!(grid.counts().short_windows, slow.len() as u64);
    let (fast, grid) = run(72.0);
    assert!(fast.len() >= 9 && fast.iter().all(|e| matches!(e, WindowEnd::Ratio(_))));
    // One sample in six has no slot.
    let surplus = grid.counts().surplus_samples;
    assert!((110..=125).contains(&surplus), "{surplus}");
}

#[test]
fn a_non_finite_sample_spoils_its_window_even_as_surplus() {
    // An extra sample between the slots of 0.50 and 0.51 s: surplus, and not finite.
    let mut stamps: Vec<f64> = (0..300).map(|k| k as f64 / 100.0).collect();
    stamps.push(0.503);
    stamps.sort_by(f64::total_cmp);
    let values: Vec<f64> = stamps.iter().map(|&t| if t == 0.503 { f64::NAN } else { signal(t) }).collect();
    let (ends, grid) = through_grid(100.0, &stamps, &values);
    assert_eq!(grid.counts().surplus_samples, 1);
    assert_eq!(ends.first(), Some(&WindowEnd::Discarded));
    assert!(matches!(ends.get(1), Some(WindowEnd::Ratio(_))));
}

/// Steps in periods: mostly jitter, some lost samples, bursts, gaps; some bad values.
fn hostile_steps() -> impl Strategy<Value = (f64, Vec<(f64, bool)>)> {
    let step = prop_oneof![
        6 => 0.5..1.5f64,
        1 => 1.5..4.0f64,
        1 => 0.001..0.5f64,
        1 => 4.0..40.0f64,
    ];
    let steps = proptest::collection::vec((step, proptest::bool::weighted(0.01)), 1..700);
    (prop_oneof![Just(60.0), Just(100.0), Just(50.0)], steps)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 300, rng_seed: proptest::test_runner::RngSeed::Fixed(21), ..ProptestConfig::default() })]

    /// The grid gives the oracle's windows, bit for bit, whatever the stamps.
    #[test]
    fn the_grid_follows_its_rule_as_written((fs, steps) in hostile_steps()) {
        let mut t = 3.0;
        let (mut stamps, mut values) = (Vec::new(), Vec::new());
        for (step, bad) in steps {
            t += step / fs;
            stamps.push(t);
            values.push(if bad { f64::NAN } else { signal(t) });
        }
        let (ends, grid) = through_grid(fs, &stamps, &values);
        prop_assert_eq!(&ends, &oracle(fs, &stamps, &values));
        // One sample fills at most the slots of the longest gap, plus two.
        let per_sample = (grid.longest_gap_s() * fs).ceil() as u64 + 2;
        prop_assert!(grid.counts().points <= per_sample * stamps.len() as u64);
    }
}
