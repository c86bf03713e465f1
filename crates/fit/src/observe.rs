//! Windows of a log, and their grouping by speed: the measurement a fit matches, made by the
//! same code for a real log and for the simulator's IMU.

use lqri_core::ratio::RatioConfig;
use lqri_core::stats::quantile_sorted;
use lqri_logs::{CsvColumns, LogError, SpeedTrack, analyze};

/// Largest change of speed within a steady window, m/s.
pub const MAX_SPEED_SPREAD_MPS: f64 = 0.05;
/// Largest |yaw rate| within a straight window, rad/s (a Husky turning in place scrubs its
/// tyres, a vibration the simulator does not model).
pub const MAX_YAW_RATE_RADPS: f64 = 0.1;
/// Slowest speed that counts as driving, m/s.
pub const MIN_SPEED_MPS: f64 = 0.05;
/// Width of a speed group, m/s.
pub const GROUP_WIDTH_MPS: f64 = 0.05;
/// Fewest windows that make a group.
pub const MIN_GROUP_WINDOWS: usize = 5;

/// One window of a log.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WindowObs {
    /// Stamp of its first sample, s.
    pub t_start_s: f64,
    /// The paper's ratio: share of power at or above 5 Hz.
    pub r: f64,
    /// Share of power from the first bin (1 Hz for 1 s windows) up to 5 Hz.
    pub r_low: f64,
    /// Mean speed over the window, m/s, if the speed source covers it.
    pub speed_mps: Option<f64>,
    /// Steady (speed within [`MAX_SPEED_SPREAD_MPS`]), straight and moving.
    pub steady: bool,
}

/// Steady windows at about one speed.
#[derive(Debug, Clone, PartialEq)]
pub struct SpeedGroup {
    /// Median |speed| of its windows, m/s.
    pub speed_mps: f64,
    /// Number of windows.
    pub windows: usize,
    /// Median `r`.
    pub r_median: f64,
    /// 10th and 90th percentiles of `r`.
    pub r_p10: f64,
    /// 90th percentile of `r`.
    pub r_p90: f64,
    /// Median low-frequency share.
    pub r_low_median: f64,
}

/// Every window of `az` (one signal, raw, 1 s windows: `lqri analyze`'s defaults) with the
/// speed from `track`.
pub fn observe(az: &CsvColumns, track: &SpeedTrack, fs_hz: Option<f64>) -> Result<Vec<WindowObs>, LogError> {
    let high = analyze(az, &[1.0], &RatioConfig::default(), fs_hz)?;
    let window_s = high.window_samples as f64 / high.fs_hz;
    // The same windows with the threshold at the first bin: everything but the DC.
    let config = RatioConfig { f_threshold_hz: 1.0 / window_s, ..RatioConfig::default() };
    let all = analyze(az, &[1.0], &config, Some(high.fs_hz))?;
    let mut out = Vec::with_capacity(high.windows.len());
    let mut others = all.windows.iter().peekable();
    for w in &high.windows {
        while others.next_if(|o| o.t_start_s < w.t_start_s).is_some() {}
        let Some(o) = others.next_if(|o| o.t_start_s == w.t_start_s) else { continue };
        let speed_mps = track.mean_between(w.t_start_s, w.t_start_s + window_s);
        let steady =
            track.range_between(w.t_start_s, w.t_start_s + window_s).is_some_and(|(lo, hi, turn)| {
                hi - lo <= MAX_SPEED_SPREAD_MPS
                    && turn <= MAX_YAW_RATE_RADPS
                    && lo.abs().min(hi.abs()) >= MIN_SPEED_MPS
                    && lo * hi > 0.0
            });
        out.push(WindowObs {
            t_start_s: w.t_start_s,
            r: w.r,
            r_low: (o.r - w.r).max(0.0),
            speed_mps,
            steady,
        });
    }
    Ok(out)
}

/// The steady windows grouped by |speed|: sorted by speed, a group spans at most
/// [`GROUP_WIDTH_MPS`] and needs [`MIN_GROUP_WINDOWS`] windows.
pub fn groups(windows: &[WindowObs]) -> Vec<SpeedGroup> {
    let mut steady: Vec<(f64, f64, f64)> = windows
        .iter()
        .filter(|w| w.steady)
        .filter_map(|w| w.speed_mps.map(|v| (v.abs(), w.r, w.r_low)))
        .collect();
    steady.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut out = Vec::new();
    let mut rest = steady.as_slice();
    while let Some(&(first_mps, _, _)) = rest.first() {
        let len = rest.iter().position(|w| w.0 > first_mps + GROUP_WIDTH_MPS).unwrap_or(rest.len());
        let (group, later) = rest.split_at(len);
        if group.len() >= MIN_GROUP_WINDOWS {
            out.push(group_of(group));
        }
        rest = later;
    }
    out
}

/// Statistics of windows `(speed, r, r_low)`.
pub fn group_of(windows: &[(f64, f64, f64)]) -> SpeedGroup {
    let sorted = |f: fn(&(f64, f64, f64)) -> f64| {
        let mut v: Vec<f64> = windows.iter().map(f).collect();
        v.sort_by(f64::total_cmp);
        v
    };
    let (speed, r, low) = (sorted(|w| w.0), sorted(|w| w.1), sorted(|w| w.2));
    SpeedGroup {
        speed_mps: quantile_sorted(&speed, 0.5),
        windows: windows.len(),
        r_median: quantile_sorted(&r, 0.5),
        r_p10: quantile_sorted(&r, 0.1),
        r_p90: quantile_sorted(&r, 0.9),
        r_low_median: quantile_sorted(&low, 0.5),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn obs(v: f64, r: f64) -> WindowObs {
        WindowObs { t_start_s: 0.0, r, r_low: r / 2.0, speed_mps: Some(v), steady: true }
    }

    #[test]
    fn groups_split_by_speed_and_drop_small_ones() {
        let mut w: Vec<WindowObs> =
            (0..10).map(|i| obs(0.39 + 0.001 * i as f64, 0.002 + 0.0001 * i as f64)).collect();
        w.extend((0..6).map(|_| obs(-0.79, 0.008)));
        w.extend((0..4).map(|_| obs(0.6, 0.1)));
        w.push(WindowObs { steady: false, ..obs(0.39, 1.0) });
        let g = groups(&w);
        assert_eq!(g.len(), 2);
        assert_eq!((g[0].windows, g[1].windows), (10, 6));
        assert!((g[0].r_median - 0.00245).abs() < 1e-12);
        assert!((g[1].speed_mps - 0.79).abs() < 1e-12);
    }
}
