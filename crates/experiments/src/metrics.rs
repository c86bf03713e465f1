//! Numbers measured on a run: travel time, speeds, and the share of windows above the set point.

use lqri_sim::{RunResult, WindowRecord};

/// Windows ending before this time are the start-up, s.
pub const START_UP_S: f64 = 2.0;
/// Windows ending closer than this to the last waypoint are the approach, m.
pub const APPROACH_M: f64 = 1.5;
/// Windows ending before this time are left out of the exceedance share (issue's "first 5 s").
pub const EXCEED_AFTER_S: f64 = 5.0;
/// A window "exceeds" when its `r` is above this multiple of `r0` (1.2, the issue's; the
/// oracle's hump rule takes the same, so it is defined there).
pub const EXCEED_FACTOR: f64 = lqri_fit::curve::HUMP_FACTOR;

/// Summary of one run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunMetrics {
    /// The last waypoint was reached.
    pub reached: bool,
    /// Time to reach it, s.
    pub time_s: Option<f64>,
    /// Distance over time until then, m/s.
    pub mean_speed_mps: f64,
    /// Highest measured speed, m/s.
    pub max_speed_mps: f64,
    /// Share of windows after the first 5 s and before arrival with `r > 1.2·r0`.
    pub exceed_fraction: f64,
}

/// The summary of `run` for set point `r0`.
pub fn metrics(run: &RunResult, r0: f64) -> RunMetrics {
    RunMetrics {
        reached: run.reached_at_s.is_some(),
        time_s: run.reached_at_s,
        mean_speed_mps: mean_speed_mps(run),
        max_speed_mps: run.rows.iter().map(|row| row.speed_mps).fold(0.0, f64::max),
        exceed_fraction: exceed_fraction(run, r0),
    }
}

/// Distance over time until arrival (or the end of the run), m/s.
pub fn mean_speed_mps(run: &RunResult) -> f64 {
    let end = run.reached_at_s.unwrap_or(f64::INFINITY);
    let distance = run.rows.iter().take_while(|row| row.t_s <= end).last().map_or(0.0, |row| row.distance_m);
    let time = run.reached_at_s.or(run.rows.last().map(|row| row.t_s)).unwrap_or(0.0);
    if time > 0.0 { distance / time } else { 0.0 }
}

/// The windows a run is judged on: after the first 5 s and up to arrival.
fn judged_windows(run: &RunResult) -> impl Iterator<Item = &WindowRecord> {
    let end = run.reached_at_s.unwrap_or(f64::INFINITY);
    run.windows.iter().filter(move |w| w.t_s > EXCEED_AFTER_S && w.t_s <= end)
}

/// Share of windows after the first 5 s and up to arrival whose `r` exceeds `1.2·r0`.
pub fn exceed_fraction(run: &RunResult, r0: f64) -> f64 {
    let w: Vec<&WindowRecord> = judged_windows(run).collect();
    share(&w, |w| w.r > EXCEED_FACTOR * r0)
}

/// Median of `r/r0` over the windows [`exceed_fraction`] counts (`None` when there are none):
/// 1 where the run balances the set point's median, as the oracle should.
pub fn median_over_set_point(run: &RunResult, r0: f64) -> Option<f64> {
    let r: Vec<f64> = judged_windows(run).map(|w| w.r / r0).collect();
    (!r.is_empty()).then(|| median(r))
}

/// Windows while cruising: after the start-up and before the approach to the last waypoint.
pub fn cruise_windows(run: &RunResult, path_m: f64) -> Vec<&WindowRecord> {
    let end = run.reached_at_s.unwrap_or(f64::INFINITY);
    run.windows
        .iter()
        .filter(|w| w.t_s > START_UP_S && w.t_s <= end && w.distance_m < path_m - APPROACH_M)
        .collect()
}

/// Share of `items` for which `pred` holds (0 when empty).
pub fn share<T>(items: &[T], pred: impl Fn(&T) -> bool) -> f64 {
    if items.is_empty() { 0.0 } else { items.iter().filter(|i| pred(i)).count() as f64 / items.len() as f64 }
}

pub use lqri_core::stats::median;

/// The frequency, Hz, of the largest spectral peak of `x` sampled at `fs_hz`, mean removed,
/// between `f_min_hz` and `f_max_hz` (by a plain DFT: the series are short).
pub fn dominant_frequency_hz(x: &[f64], fs_hz: f64, f_min_hz: f64, f_max_hz: f64) -> Option<f64> {
    let n = x.len();
    if n < 8 {
        return None;
    }
    let mean = x.iter().sum::<f64>() / n as f64;
    let mut best = None;
    let mut best_power = 0.0;
    // Zero-pad to 4× for a finer grid of candidate frequencies.
    let grid = 4 * n;
    for j in 1..grid / 2 {
        let f = j as f64 * fs_hz / grid as f64;
        if f < f_min_hz || f > f_max_hz {
            continue;
        }
        let (mut re, mut im) = (0.0, 0.0);
        for (k, v) in x.iter().enumerate() {
            let phase = -std::f64::consts::TAU * f * k as f64 / fs_hz;
            re += (v - mean) * phase.cos();
            im += (v - mean) * phase.sin();
        }
        let p = re * re + im * im;
        if p > best_power {
            best_power = p;
            best = Some(f);
        }
    }
    best
}

/// How many times the speed falls from moving (above `moving_mps`) to nearly stopped (below
/// `stopped_mps`).
pub fn stop_count(speeds: &[f64], moving_mps: f64, stopped_mps: f64) -> usize {
    let mut moving = false;
    let mut stops = 0;
    for &v in speeds {
        if v > moving_mps {
            moving = true;
        } else if moving && v < stopped_mps {
            moving = false;
            stops += 1;
        }
    }
    stops
}
