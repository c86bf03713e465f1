//! The scale-free law against its closed form: on ground where `r = c·v^s'` exactly, the
//! error in `ln V_max` is multiplied by `1 − g_n·s'/s` at the n-th window, `g_n = max(g,
//! 1/(n+1))` (docs/REGULATOR.md).
// A test file: clippy.toml lets tests unwrap and index, and this marks its helpers as tests
// too (clippy counts only `#[test]` functions and `cfg(test)` items: rust-clippy#13981).
#![cfg(test)]

use lqri_core::regulator::{
    FAST_DOWN_RATIO, RATIO_RANGE, RegulatorConfig, RegulatorLaw, SpeedRegulator, WindowSpeeds,
};
use lqri_testing::assert_close;
use proptest::prelude::*;

fn scale_free(gain: f64, slope: f64) -> RegulatorConfig {
    RegulatorConfig {
        law: RegulatorLaw::ScaleFree,
        gain,
        slope,
        v0_mps: 1.0,
        v_lim_mps: 5.0,
        v_min_mps: 0.05,
        windup_headroom_mps: f64::INFINITY,
        ..RegulatorConfig::default()
    }
}

/// `V_max` window after window on ground with `r = c·v^s'`, the robot at the limit.
fn trajectory(config: &RegulatorConfig, c: f64, true_slope: f64, windows: usize) -> Vec<f64> {
    let mut reg = SpeedRegulator::new(config, 1.0).unwrap();
    let mut v = vec![reg.v_max_mps()];
    for _ in 0..windows {
        let speed = reg.v_max_mps();
        v.push(reg.update(c * speed.powf(true_slope), Some(WindowSpeeds::steady(speed))));
    }
    v
}

/// A regulator past its start: windows at `r0` (which move nothing) until the start's gain
/// `1/(n+1)` is no more than the configured one, at `V0`, the robot there.
fn warmed(config: &RegulatorConfig) -> SpeedRegulator {
    let mut reg = SpeedRegulator::new(config, 1.0).unwrap();
    let v0 = reg.v_max_mps();
    let mut n = 0.0;
    while 1.0 / (1.0 + n) > config.gain {
        assert_eq!(reg.update(config.r0, Some(WindowSpeeds::steady(v0))), v0);
        n += 1.0;
    }
    reg
}

#[test]
fn from_a_start_the_limit_is_the_running_mean_of_the_windows_estimates() {
    // Ground of the assumed slope, 2, with r0 at 0.8 m/s and each window off by e: window n
    // puts the crossing at ln v* − e_n/s. The first windows (gains 1, 1/2, 1/3, 1/4) make
    // ln V_max their running mean, where the default gain alone would have come 1/4 of the
    // way at the first.
    let (r0, v_star, s) = (0.01, 0.8f64, 2.0);
    let config = RegulatorConfig { r0, v0_mps: 0.4, ..scale_free(0.25, s) };
    let mut reg = SpeedRegulator::new(&config, 1.0).unwrap();
    let e: [f64; 4] = [0.3, -0.1, 0.2, -0.25];
    for (n, e_n) in e.iter().enumerate() {
        let v = reg.v_max_mps();
        let r = r0 * (v / v_star).powf(s) * e_n.exp();
        let got = reg.update(r, Some(WindowSpeeds::steady(v)));
        let mean = e.get(..=n).unwrap().iter().sum::<f64>() / (n + 1) as f64;
        assert_close!(got.ln(), v_star.ln() - mean / s, 1e-12);
    }
    // Then the configured gain: the fifth window moves a quarter of the way, not a fifth.
    let v = reg.v_max_mps();
    let got = reg.update(r0 * (v / v_star).powf(s) * 0.4f64.exp(), Some(WindowSpeeds::steady(v)));
    let y = s * (v / v_star).ln() + 0.4;
    assert_close!(got.ln(), v.ln() - 0.25 / s * y, 1e-12);
}

proptest! {
    #[test]
    fn the_log_error_shrinks_by_one_minus_the_loop_gain(
        gain in 0.05..1.95f64,
        slope in 0.5..6.0f64,
        true_slope in 0.5..6.0f64,
        v_star in 0.3..3.0f64,
    ) {
        let loop_gain = gain * true_slope / slope;
        prop_assume!(loop_gain < 1.9);
        let r0 = 0.01;
        let c = r0 / v_star.powf(true_slope);
        let config = RegulatorConfig { r0, ..scale_free(gain, slope) };
        let v = trajectory(&config, c, true_slope, 6);
        let mut before: Option<f64> = None;
        for (n, pair) in v.windows(2).enumerate() {
            // The n-th window from the start moves at least 1/(n+1) of the way.
            let loop_gain = gain.max(1.0 / (1.0 + n as f64)) * true_slope / slope;
            let (e0, e1) = ((pair[0] / v_star).ln(), (pair[1] / v_star).ln());
            // Where the projection is not met.
            // Nor the ratio's range.
            // Nor the fast way down: it never fires on a window under twice r0 whose mean
            // with the window before is under twice r0 too, whatever the scatter.
            let y = e0 * true_slope;
            let inside = pair[1] > 0.05 * 1.000_001
                && pair[1] < 5.0 * 0.999_999
                && e0.abs() * true_slope < RATIO_RANGE.ln()
                && y < FAST_DOWN_RATIO.ln()
                && before.is_none_or(|b| 0.5 * (y + b) < FAST_DOWN_RATIO.ln());
            before = Some(y);
            if inside && e0.abs() > 1e-9 {
                assert_close!(e1, (1.0 - loop_gain) * e0, 1e-9);
            }
        }
    }
}

#[test]
fn a_loop_gain_below_two_converges_and_above_two_does_not() {
    let (r0, v_star, s) = (0.05, 0.8f64, 2.0);
    let c = r0 / v_star.powf(s);
    // The law assumes slope 2; the ground's is 2 too, so the loop gain is g.
    let converging = trajectory(&RegulatorConfig { r0, ..scale_free(1.9, s) }, c, s, 200);
    assert_close!(converging.last().copied().unwrap(), v_star, 1e-6);
    // Ground four times steeper than assumed: loop gain 1.2·4 = 4.8 > 2.
    let steep = 4.0 * s;
    let c = r0 / v_star.powf(steep);
    let diverging = trajectory(&RegulatorConfig { r0, ..scale_free(1.2, s) }, c, steep, 200);
    let tail = &diverging[150..];
    let (low, high) = tail.iter().fold((f64::INFINITY, 0.0f64), |(l, h), &v| (l.min(v), h.max(v)));
    assert!(high / low > 10.0, "a limit cycle between the bounds: {low}..{high}");
}

#[test]
fn with_the_fast_way_down_the_defaults_hold_up_to_the_linear_bound() {
    // docs/REGULATOR.md: a fast step beyond the ground's scatter, on ground so steep that the
    // law overshoots, raises the scatter it measures, and the fast way down stops firing
    // near v*: the slow branch alone settles it, for λ = s'/8 < 2, that is s' < 16.
    let (r0, v_star) = (0.05, 0.8f64);
    let defaults = RegulatorConfig::default();
    // From 0.9 m/s, 12.5 % above v*: beyond 2·r0 at once on such steep ground.
    let config = RegulatorConfig { r0, v0_mps: 0.9, ..scale_free(defaults.gain, defaults.slope) };
    assert_eq!((config.gain, config.slope), (0.25, 2.0));
    let run = |steep: f64| trajectory(&config, r0 / v_star.powf(steep), steep, 400);
    for steep in [9.5, 10.1, 15.0] {
        let settled = run(steep);
        assert_close!(settled.last().copied().unwrap(), v_star, 1e-6);
    }
    // Beyond the edge the slow branch alone overshoots more each window, into a cycle.
    let cycling = run(16.5);
    let tail = &cycling[300..];
    let (low, high) = tail.iter().fold((f64::INFINITY, 0.0f64), |(l, h), &v| (l.min(v), h.max(v)));
    assert!(high / low > 2.0, "no settling beyond the edge: {low}..{high}");
}

#[test]
fn the_law_does_not_care_about_the_scale_of_r_or_of_speed() {
    let (v_star, s) = (0.7f64, 2.5);
    let base = RegulatorConfig { r0: 0.1, ..scale_free(0.5, 2.0) };
    let reference = trajectory(&base, 0.1 / v_star.powf(s), s, 30);
    // r a thousand times smaller (another IMU), r0 with it.
    let small = RegulatorConfig { r0: 1e-4, ..base };
    for (a, b) in reference.iter().zip(trajectory(&small, 1e-4 / v_star.powf(s), s, 30)) {
        assert_close!(b, *a, 1e-12 * a);
    }
    // Every speed three times larger (another robot).
    let k = 3.0;
    let fast = RegulatorConfig {
        v0_mps: k * base.v0_mps,
        v_lim_mps: k * base.v_lim_mps,
        v_min_mps: k * base.v_min_mps,
        ..base
    };
    for (a, b) in reference.iter().zip(trajectory(&fast, 0.1 / (k * v_star).powf(s), s, 30)) {
        assert_close!(b, k * a, 1e-12 * k * a);
    }
}

#[test]
fn a_window_with_no_content_moves_the_limit_a_bounded_step() {
    let config = RegulatorConfig { v_lim_mps: 10.0, ..scale_free(0.5, 2.0) };
    let mut reg = warmed(&config);
    let step = (0.5 / 2.0 * RATIO_RANGE.ln()).exp();
    assert_close!(reg.update(0.0, Some(WindowSpeeds::steady(1.0))), step, 1e-12);
    // Rough beyond the range: down the whole way the slope says (gain 1, far above r0), by
    // a bounded factor, and never below the floor.
    let config = RegulatorConfig { r0: 1e-4, ..config };
    let mut reg = warmed(&config);
    let down = (-RATIO_RANGE.ln() / 2.0).exp();
    assert_close!(reg.update(1.0, Some(WindowSpeeds::steady(1.0))), down.max(0.05), 1e-12);
    for _ in 0..20 {
        reg.update(1.0, Some(WindowSpeeds::steady(1.0)));
    }
    assert_close!(reg.v_max_mps(), 0.05, 1e-15);
    assert!(reg.at_floor());
    let held = reg.v_max_mps();
    assert_eq!(reg.update(f64::NAN, Some(WindowSpeeds::steady(1.0))), held, "a NaN ratio holds the limit");
}

#[test]
fn an_unused_limit_comes_down_to_the_speed_used() {
    let config = RegulatorConfig { windup_headroom_mps: 0.1, ..scale_free(0.5, 2.0) };
    let mut reg = SpeedRegulator::new(&config, 1.0).unwrap();
    // Smooth ground while the robot crawls at 0.3 m/s: the limit comes down to 0.4.
    for _ in 0..5 {
        reg.update(1e-6, Some(WindowSpeeds::steady(0.3)));
    }
    assert_close!(reg.v_max_mps(), 0.4, 1e-12);
}

#[test]
fn validation_names_the_field_and_its_range() {
    let bad = |c: RegulatorConfig| c.validate("regulator").unwrap_err();
    let e = bad(RegulatorConfig { v_min_mps: 0.0, ..scale_free(0.5, 2.0) });
    assert_eq!(e.field, "regulator.v_min_mps");
    assert!(e.to_string().contains("scale-free"), "{e}");
    assert_eq!(bad(RegulatorConfig { gain: 2.0, ..scale_free(0.5, 2.0) }).field, "regulator.gain");
    assert_eq!(bad(RegulatorConfig { slope: 0.0, ..scale_free(0.5, 2.0) }).field, "regulator.slope");
    // The paper's law needs no floor.
    let paper = RegulatorConfig { v_min_mps: 0.0, ..RegulatorConfig::paper() };
    assert!(paper.validate("regulator").is_ok());
}

#[test]
fn far_above_the_set_point_the_limit_comes_down_at_once() {
    // Ground of slope 2 with r = 4·r0 at 1 m/s: r0 is at 0.5 m/s. The first window takes the
    // default gain (one window could be a lone bump); the second, still beyond 2·r0, takes
    // gain 1 and lands where the slope puts r0.
    let config = scale_free(0.25, 2.0);
    let ground = |v: f64| 4.0 * config.r0 * v * v;
    let mut reg = warmed(&config);
    let v1 = reg.update(ground(1.0), Some(WindowSpeeds::steady(1.0)));
    assert_close!(v1, 4f64.powf(-0.125), 1e-12);
    assert_close!(reg.update(ground(v1), Some(WindowSpeeds::steady(v1))), 0.5, 1e-12);
    // One window beyond 8·r0 is enough on its own: 9·r0 at 1 m/s, r0 at 1/3 m/s.
    let mut reg = warmed(&config);
    assert_close!(reg.update(9.0 * config.r0, Some(WindowSpeeds::steady(1.0))), 1.0 / 3.0, 1e-12);
    // A rough window, then a smooth one: their mean is beyond ln 2 (σ is 0 this early), but
    // the second is under 2·r0, so it takes the default gain: a slow step up, not a fast one.
    let mut reg = warmed(&config);
    let v1 = reg.update(7.0 * config.r0, Some(WindowSpeeds::steady(1.0)));
    let v2 = reg.update(0.7 * config.r0, Some(WindowSpeeds::steady(v1)));
    assert_close!(v2, v1 * (-(0.25 / 2.0) * 0.7f64.ln()).exp(), 1e-12);
    // Just under twice r0, twice: the default gain both times.
    let mut reg = warmed(&config);
    let r = 1.99 * config.r0;
    reg.update(r, Some(WindowSpeeds::steady(1.0)));
    assert_close!(
        reg.update(r, Some(WindowSpeeds::steady(1.0))),
        (-2.0 * (0.25 / 2.0) * 1.99f64.ln()).exp(),
        1e-12
    );
}

#[test]
fn a_start_or_stop_holds_the_limit_unless_the_window_shook_far_beyond_r0() {
    let config = scale_free(0.25, 2.0);
    let braking = WindowSpeeds { min_mps: 0.2, peak_mps: 1.0 };
    let mut reg = SpeedRegulator::new(&config, 1.0).unwrap();
    assert_eq!(reg.update(0.5 * config.r0, Some(braking)), 1.0, "held");
    assert_eq!(reg.update(1.5 * config.r0, Some(braking)), 1.0, "held");
    assert!(reg.update(4.0 * config.r0, Some(braking)) < 1.0, "far too rough: down");
}

/// `V_max` window after window on ground whose median is `r0·(v/v*)^s'` and whose windows
/// scatter about it by `ε_k = a·sin(2.4·k)` in `ln r` (symmetric, so the median is the level),
/// `×roughen` from window `from` on.
fn scattered(config: &RegulatorConfig, v_star: f64, s: f64, a: f64, from: usize, roughen: f64) -> Vec<f64> {
    let mut reg = SpeedRegulator::new(config, 1.0).unwrap();
    (0..400)
        .map(|k| {
            let v = reg.v_max_mps();
            let level = if k >= from { roughen } else { 1.0 };
            let r = config.r0 * level * (v / v_star).powf(s) * (a * (2.4 * k as f64).sin()).exp();
            reg.update(r, Some(WindowSpeeds::steady(v)))
        })
        .collect()
}

#[test]
fn on_scattered_ground_the_law_settles_on_the_median_not_below_it() {
    // ln r scattering by 0.57 (r.m.s.), real ground's typical spread: with a fast way down at
    // 2·r0 alone, one window in six took it and the limit sat about 10 % below v*.
    let (v_star, s) = (0.5f64, 2.0);
    let config = RegulatorConfig { r0: 0.003, v0_mps: 0.5, ..scale_free(0.25, 2.0) };
    let v = scattered(&config, v_star, s, 0.8, usize::MAX, 1.0);
    let tail = v.get(50..).unwrap();
    let geometric = (tail.iter().map(|x| x.ln()).sum::<f64>() / tail.len() as f64).exp();
    assert!((geometric / v_star - 1.0).abs() < 0.03, "geometric mean {geometric} m/s, v* {v_star}");
}

#[test]
fn ground_eight_times_rougher_still_brings_the_limit_down_at_once() {
    let (v_star, s) = (0.5f64, 2.0);
    let config = RegulatorConfig { r0: 0.003, v0_mps: 0.5, ..scale_free(0.25, 2.0) };
    let v = scattered(&config, v_star, s, 0.8, 100, 8.0);
    // The new level is v*/√8; the slow branch alone would take about 8 windows to get
    // within 25 % of it.
    let target = v_star / 8f64.sqrt();
    let k = (100..400).find(|&k| v[k] < 1.25 * target).unwrap() - 100;
    assert!(k <= 2, "{k} windows to come down from {} to {target}", v[99]);
}

#[test]
fn on_skewed_ground_the_law_rests_where_the_median_meets_r0() {
    // Seven windows in eight a little smooth (×0.9·e^{0, 0.02, 0.04}), one in eight a bump ×4
    // (lone, never two in a row). The median of r meets r0 at v*·e^-0.01; the mean of ln r,
    // 0.20 above the median's, meets it at v*·e^-0.10, 9 % below, where the law rested
    // without its median balance b.
    let (v_star, s) = (0.5f64, 2.0);
    let config = RegulatorConfig { r0: 0.003, v0_mps: 0.5, ..scale_free(0.25, 2.0) };
    let mut reg = SpeedRegulator::new(&config, 1.0).unwrap();
    let mut tail = Vec::new();
    for k in 0..600u32 {
        let v = reg.v_max_mps();
        let noise = if k % 8 == 0 { 4.0 } else { 0.9 * (0.02 * f64::from(k % 3)).exp() };
        let r = config.r0 / 0.9 * (v / v_star).powf(s) * noise;
        let limit = reg.update(r, Some(WindowSpeeds::steady(v)));
        if k >= 200 {
            tail.push(limit.ln());
        }
    }
    let geometric = (tail.iter().sum::<f64>() / tail.len() as f64).exp();
    let median_speed = v_star * (-0.01f64).exp();
    assert!(
        (geometric / median_speed - 1.0).abs() < 0.02,
        "geometric mean {geometric} m/s, the median's {median_speed}"
    );
}
