//! The ratio meter against a slow DFT oracle, closed forms and its invariants.
// A test file: clippy.toml lets tests unwrap and index, and this marks its helpers as tests
// too (clippy counts only `#[test]` functions and `cfg(test)` items: rust-clippy#13981).
#![cfg(test)]

use lqri_core::ratio::{RatioConfig, RatioMeter, RatioScaling, WindowEnd, WindowFunction};
use lqri_testing::assert_close;
use proptest::prelude::*;
use std::f64::consts::TAU;

/// `|Σ_n x[n] e^{−2πijn/N}|²` for `j = 0…⌊N/2⌋`, written out.
fn slow_power(x: &[f64]) -> Vec<f64> {
    let n = x.len();
    (0..=n / 2)
        .map(|j| {
            let (mut re, mut im) = (0.0, 0.0);
            for (k, &v) in x.iter().enumerate() {
                let phase = -TAU * (j * k) as f64 / n as f64;
                re += v * phase.cos();
                im += v * phase.sin();
            }
            re * re + im * im
        })
        .collect()
}

/// Eq. 5 from the slow spectrum: plain loops, no shared code with the meter.
fn slow_ratio(signals: &[Vec<f64>], weights: &[f64], c: &RatioConfig) -> f64 {
    let n = signals[0].len();
    let mut alpha = vec![0.0; n / 2 + 1];
    for (x, &beta) in signals.iter().zip(weights) {
        let mean = if c.remove_mean { x.iter().sum::<f64>() / n as f64 } else { 0.0 };
        let tapered: Vec<f64> = x
            .iter()
            .enumerate()
            .map(|(i, v)| {
                let w = match c.window {
                    WindowFunction::Rectangular => 1.0,
                    WindowFunction::Hann => 0.5 - 0.5 * (TAU * i as f64 / n as f64).cos(),
                };
                (v - mean) * w
            })
            .collect();
        for (a, p) in alpha.iter_mut().zip(slow_power(&tapered)) {
            *a += beta * p;
        }
    }
    let total: f64 = alpha.iter().sum();
    let high: f64 = alpha
        .iter()
        .enumerate()
        .filter(|(j, _)| *j as f64 * c.fs_hz / n as f64 >= c.f_threshold_hz)
        .map(|(_, a)| a)
        .sum();
    let frac = if total > 0.0 { high / total } else { 0.0 };
    match c.scaling {
        RatioScaling::Fraction => frac,
        RatioScaling::LiteralEq5 => frac * c.fs_hz / (2.0 * (n as f64 - 1.0)),
    }
}

fn run_window(meter: &mut RatioMeter, signals: &[Vec<f64>]) -> Option<WindowEnd> {
    let mut end = None;
    let mut sample = vec![0.0; signals.len()];
    for i in 0..signals[0].len() {
        for (s, x) in sample.iter_mut().zip(signals) {
            *s = x[i];
        }
        end = meter.push(&sample);
    }
    end
}

fn ratio_of(end: Option<WindowEnd>) -> f64 {
    match end {
        Some(WindowEnd::Ratio(r)) => r,
        other => panic!("expected a ratio, got {other:?}"),
    }
}

fn tone(n: usize, fs: f64, f: f64, amp: f64, phase: f64, dc: f64) -> Vec<f64> {
    (0..n).map(|i| dc + amp * (TAU * f * i as f64 / fs + phase).sin()).collect()
}

#[test]
fn threshold_bin_is_inclusive() {
    // 60 Hz, 1 s: bins are whole hertz; the 5 Hz bin counts as high.
    let m = RatioMeter::new(&RatioConfig::default(), &[1.0]).unwrap();
    assert_eq!(m.window_samples(), 60);
    assert_eq!(m.threshold_bin(), 5);
    let c = RatioConfig { fs_hz: 100.00000000000213, ..RatioConfig::default() };
    assert_eq!(RatioMeter::new(&c, &[1.0]).unwrap().threshold_bin(), 5);
}

#[test]
fn constant_signal_has_no_high_frequency_content() {
    let mut m = RatioMeter::new(&RatioConfig::default(), &[1.0]).unwrap();
    // Gravity is all DC: only FFT rounding leaks above f_th.
    assert!(ratio_of(run_window(&mut m, &[vec![9.81; 60]])) < 1e-20);
    let mut m = RatioMeter::new(&RatioConfig { remove_mean: true, ..Default::default() }, &[1.0]).unwrap();
    assert!(ratio_of(run_window(&mut m, &[vec![9.81; 60]])) < 1e-20);
}

#[test]
fn rejected_sample_discards_its_window_only() {
    let mut m = RatioMeter::new(&RatioConfig::default(), &[1.0]).unwrap();
    let mut x = tone(60, 60.0, 10.0, 1.0, 0.0, 9.81);
    x[17] = f64::NAN;
    assert_eq!(run_window(&mut m, &[x]), Some(WindowEnd::Discarded));
    let r = ratio_of(run_window(&mut m, &[tone(60, 60.0, 10.0, 1.0, 0.0, 9.81)]));
    assert!(r > 0.0);
    let c = m.counts();
    assert_eq!((c.rejected_samples, c.discarded_windows, c.completed_windows), (1, 1, 1));
    // A sample of the wrong width is rejected too.
    assert_eq!(m.push(&[1.0, 2.0]), None);
    assert_eq!(m.counts().rejected_samples, 2);
}

#[test]
fn literal_eq5_scales_the_fraction() {
    let x = tone(60, 60.0, 12.0, 0.5, 0.3, 9.81);
    let frac = ratio_of(run_window(
        &mut RatioMeter::new(&RatioConfig::default(), &[1.0]).unwrap(),
        std::slice::from_ref(&x),
    ));
    let c = RatioConfig { scaling: RatioScaling::LiteralEq5, ..Default::default() };
    let lit = ratio_of(run_window(&mut RatioMeter::new(&c, &[1.0]).unwrap(), &[x]));
    assert_close!(lit, frac * 60.0 / 118.0, 1e-15);
}

#[test]
fn config_is_validated() {
    let bad = |c: RatioConfig| RatioMeter::new(&c, &[1.0]).unwrap_err().field;
    assert_eq!(bad(RatioConfig { f_threshold_hz: 30.0, ..Default::default() }), "f_threshold_hz");
    assert_eq!(bad(RatioConfig { window_s: 0.51, ..Default::default() }), "window_s");
    assert_eq!(bad(RatioConfig { fs_hz: f64::NAN, ..Default::default() }), "fs_hz");
    assert!(RatioMeter::new(&RatioConfig::default(), &[0.5, 0.6]).is_err());
    assert!(RatioMeter::new(&RatioConfig::default(), &[1.5, -0.5]).is_err());
    assert!(RatioMeter::new(&RatioConfig::default(), &[]).is_err());
}

fn config_strategy() -> impl Strategy<Value = RatioConfig> {
    (
        prop_oneof![Just(60.0), Just(100.0), Just(200.0)],
        prop_oneof![Just(0.5), Just(1.0), Just(2.0)],
        1.0..20.0f64,
        any::<bool>(),
        any::<bool>(),
    )
        .prop_map(|(fs_hz, window_s, f_threshold_hz, remove_mean, hann)| RatioConfig {
            fs_hz,
            window_s,
            f_threshold_hz,
            remove_mean,
            window: if hann { WindowFunction::Hann } else { WindowFunction::Rectangular },
            scaling: RatioScaling::Fraction,
            measure: lqri_core::Measure::Ratio,
            ..RatioConfig::default()
        })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, rng_seed: proptest::test_runner::RngSeed::Fixed(7), ..ProptestConfig::default() })]

    /// The FFT meter equals the slow DFT oracle, for any options and signals; r ∈ [0, 1].
    #[test]
    fn matches_slow_dft_and_is_a_fraction(c in config_strategy(), seed in any::<u64>(), two in any::<bool>()) {
        let n = c.window_samples();
        let mut state = seed | 1;
        let mut next = move || { state ^= state << 13; state ^= state >> 7; state ^= state << 17; (state >> 11) as f64 / (1u64 << 53) as f64 * 4.0 - 2.0 + 9.81 };
        let signals: Vec<Vec<f64>> = (0..if two { 2 } else { 1 }).map(|_| (0..n).map(|_| next()).collect()).collect();
        let weights = if two { vec![0.3, 0.7] } else { vec![1.0] };
        let mut m = RatioMeter::new(&c, &weights).unwrap();
        let r = ratio_of(run_window(&mut m, &signals));
        let want = slow_ratio(&signals, &weights, &c);
        prop_assert!((r - want).abs() < 1e-9, "{} vs {}", r, want);
        prop_assert!((0.0..=1.0).contains(&r));
    }

    /// r ∈ [0, 1] even for wild inputs.
    #[test]
    fn ratio_is_bounded(xs in proptest::collection::vec(-1e12..1e12f64, 60)) {
        let mut m = RatioMeter::new(&RatioConfig::default(), &[1.0]).unwrap();
        let r = ratio_of(run_window(&mut m, &[xs]));
        prop_assert!((0.0..=1.0).contains(&r));
    }

    /// A bin-centred tone with the DC removed: all power above f_th (r = 1) or below (r = 0).
    #[test]
    fn pure_tone_is_all_high_or_all_low(bin in 1usize..30, amp in 0.01..10.0f64, phase in 0.0..TAU, dc in -20.0..20.0f64) {
        let c = RatioConfig { remove_mean: true, ..Default::default() };
        let mut m = RatioMeter::new(&c, &[1.0]).unwrap();
        let r = ratio_of(run_window(&mut m, &[tone(60, 60.0, bin as f64, amp, phase, dc)]));
        let want = if bin >= 5 { 1.0 } else { 0.0 };
        prop_assert!((r - want).abs() < 1e-9, "bin {} r {}", bin, r);
    }

    /// Off-bin tones through a Hann window, well clear of f_th, still fall on their side.
    #[test]
    fn off_bin_tone_with_hann(f in prop_oneof![0.5..2.0f64, 9.0..29.0f64], phase in 0.0..TAU) {
        let c = RatioConfig { remove_mean: true, window: WindowFunction::Hann, ..Default::default() };
        let mut m = RatioMeter::new(&c, &[1.0]).unwrap();
        let r = ratio_of(run_window(&mut m, &[tone(60, 60.0, f, 1.0, phase, 9.81)]));
        if f > 5.0 { prop_assert!(r > 0.99, "f {} r {}", f, r) } else { prop_assert!(r < 0.01, "f {} r {}", f, r) }
    }

    /// The β-weighted combination equals the weighted sum of the single spectra.
    #[test]
    fn weighted_spectra_add(beta in 0.01..0.99f64, seed in any::<u32>()) {
        let a: Vec<f64> = (0..60).map(|i| (i as f64 * 0.37 + seed as f64).sin() * 3.0).collect();
        let b: Vec<f64> = (0..60).map(|i| (i as f64 * 2.1 + seed as f64 * 0.5).cos() + 9.81).collect();
        let c = RatioConfig::default();
        let single = |x: &Vec<f64>| { let mut m = RatioMeter::new(&c, &[1.0]).unwrap(); run_window(&mut m, std::slice::from_ref(x)); m.power_spectrum().to_vec() };
        let (pa, pb) = (single(&a), single(&b));
        let mut m = RatioMeter::new(&c, &[beta, 1.0 - beta]).unwrap();
        let r = ratio_of(run_window(&mut m, &[a, b]));
        let combined: Vec<f64> = pa.iter().zip(&pb).map(|(x, y)| beta * x + (1.0 - beta) * y).collect();
        for (got, want) in m.power_spectrum().iter().zip(&combined) {
            prop_assert!((got - want).abs() <= 1e-9 * (1.0 + want.abs()));
        }
        let want_r = combined[5..].iter().sum::<f64>() / combined.iter().sum::<f64>();
        prop_assert!((r - want_r).abs() < 1e-12);
    }
}

#[test]
fn samples_whose_power_overflows_give_no_ratio() {
    // ±1e307 is finite, but its power is not: the window used to come out as r = 0.
    let mut meter = RatioMeter::new(&RatioConfig::default(), &[1.0]).unwrap();
    let ends: Vec<WindowEnd> =
        (0..60).filter_map(|k| meter.push(&[if k % 2 == 0 { 1e307 } else { -1e307 }])).collect();
    assert_eq!(ends, vec![WindowEnd::Discarded]);
    assert_eq!(meter.counts().discarded_windows, 1);
}
