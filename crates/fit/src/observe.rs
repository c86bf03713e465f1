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
/// A window's `r` at or below this is no vibration at all: an IMU that never changes gives `r`
/// at the FFT's rounding (1e-32 to 1e-13), real ground 1e-4 and more. `lqri tune` had fitted
/// such windows, and written `r0 = 8e-14`.
pub const MIN_RATIO: f64 = 1e-12;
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
    /// The window's `a_w` (ISO 2631-1, Wk), m/s², from the same samples.
    pub aw_mps2: Option<f64>,
    /// Mean speed over the window, m/s, if the speed source covers it.
    pub speed_mps: Option<f64>,
    /// Why the window is not steady, straight driving; `None` when it is (speed within
    /// [`MAX_SPEED_SPREAD_MPS`], yaw rate within [`MAX_YAW_RATE_RADPS`], moving).
    pub left_out: Option<LeftOutReason>,
    /// Speed samples set aside as wrong in a steady window (see [`MAX_SET_ASIDE_SHARE`]).
    pub set_aside: usize,
}

impl WindowObs {
    /// Steady, straight and moving: a window a fit takes.
    pub fn steady(&self) -> bool {
        self.left_out.is_none()
    }
}

/// Why a window is left out of a fit, in the order it is judged.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum LeftOutReason {
    /// The speed source has no sample in the window (its stamps may not overlap the IMU's).
    NoSpeed,
    /// Turning faster than [`MAX_YAW_RATE_RADPS`] (turning in place included).
    Turning,
    /// Never faster than [`MIN_SPEED_MPS`].
    Standing,
    /// Starting, stopping, reversing, or a spread of speeds over [`MAX_SPEED_SPREAD_MPS`].
    SpeedChanging,
}

/// The most of a window's speed samples that may be set aside as wrong: a wheel log with one
/// sample in four at half the speed (an encoder's sampling) is steady driving, a ramp is not.
pub const MAX_SET_ASIDE_SHARE: f64 = 1.0 / 3.0;

/// A window's speed, judged robustly: speed samples farther than half of
/// [`MAX_SPEED_SPREAD_MPS`] from the median speed are set aside when each is a single one
/// between two good ones, they are at most [`MAX_SET_ASIDE_SHARE`] of the window's, and none
/// of its samples turns; the rest must be steady driving.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Judged {
    /// Why the window is not steady driving, if it is not.
    pub(crate) left_out: Option<LeftOutReason>,
    /// Mean speed of the samples kept, m/s (of all of them when the window is not steady).
    pub(crate) speed_mps: Option<f64>,
    /// Speed samples set aside.
    pub(crate) set_aside: usize,
}

/// The window `[t0, t1)` of `track` judged (see [`Judged`]).
pub(crate) fn judge(track: &SpeedTrack, t0: f64, t1: f64) -> Judged {
    let (around, turns_around, inner) = track.samples_around(t0, t1);
    let speeds = around.get(inner.clone()).unwrap_or_default();
    let turns = turns_around.get(inner.clone()).unwrap_or_default();
    let all = reason(speeds.iter().copied().zip(turns.iter().copied()));
    let mean = |v: &mut dyn Iterator<Item = f64>| {
        let (sum, n) = v.fold((0.0, 0usize), |(s, n), x| (s + x, n + 1));
        (n > 0).then(|| sum / n as f64)
    };
    let plain = Judged { left_out: all, speed_mps: mean(&mut speeds.iter().copied()), set_aside: 0 };
    let mut sorted = speeds.to_vec();
    sorted.sort_by(f64::total_cmp);
    if sorted.is_empty() || all.is_none() || all == Some(LeftOutReason::Turning) {
        // Only speeds are set aside: a turn in any sample is turning (scrubbing tyres shake
        // the IMU whatever the speed samples say).
        return plain;
    }
    let median = quantile_sorted(&sorted, 0.5);
    let near = |v: f64| (v - median).abs() <= MAX_SPEED_SPREAD_MPS / 2.0;
    let off: Vec<bool> = around.iter().map(|v| !near(*v)).collect();
    // A wrong sample is a single one between two good ones (the one before or after the
    // window included): two in a row is the robot changing speed (a ramp, a start, a stop).
    let isolated = inner.clone().all(|i| {
        !off.get(i).copied().unwrap_or(true)
            || (i > 0 && !off.get(i - 1).copied().unwrap_or(true) && !off.get(i + 1).copied().unwrap_or(true))
    });
    let set_aside = inner.clone().filter(|&i| off.get(i).copied().unwrap_or(true)).count();
    let kept = || speeds.iter().zip(turns).filter(|(v, _)| near(**v)).map(|(v, w)| (*v, *w));
    if !isolated || set_aside as f64 > MAX_SET_ASIDE_SHARE * speeds.len() as f64 || reason(kept()).is_some() {
        return plain;
    }
    Judged { left_out: None, speed_mps: mean(&mut kept().map(|(v, _)| v)), set_aside }
}

/// Why the samples `(speed, yaw rate)` of a window are not steady, straight driving, if they
/// are not.
fn reason(samples: impl Iterator<Item = (f64, f64)>) -> Option<LeftOutReason> {
    let mut range: Option<(f64, f64, f64)> = None;
    for (v, w) in samples {
        let (lo, hi, turn) = range.unwrap_or((v, v, 0.0));
        range = Some((lo.min(v), hi.max(v), turn.max(w.abs())));
    }
    let Some((lo, hi, turn)) = range else {
        return Some(LeftOutReason::NoSpeed);
    };
    // A NaN (an odometry's yaw rate, say) leaves the window out.
    if turn.is_nan() || turn > MAX_YAW_RATE_RADPS {
        Some(LeftOutReason::Turning)
    } else if lo.abs().max(hi.abs()) < MIN_SPEED_MPS {
        Some(LeftOutReason::Standing)
    } else if hi - lo > MAX_SPEED_SPREAD_MPS || lo.abs().min(hi.abs()) < MIN_SPEED_MPS || lo * hi <= 0.0 {
        Some(LeftOutReason::SpeedChanging)
    } else {
        None
    }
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
    observe_counted(az, track, fs_hz).map(|(windows, _)| windows)
}

/// What a log's time grid lost or mended before any window was judged.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Lost {
    /// Windows lost to a gap or to too many missing samples.
    pub gaps: usize,
    /// Windows discarded for a non-finite sample.
    pub non_finite: usize,
    /// Samples whose stamps were out of order (sorted) or repeated (dropped): a clock that
    /// jumps back leaves them, and mixes two stretches of the run.
    pub reordered: u64,
}

/// [`observe`], and what the log's time grid lost.
pub fn observe_counted(
    az: &CsvColumns,
    track: &SpeedTrack,
    fs_hz: Option<f64>,
) -> Result<(Vec<WindowObs>, Lost), LogError> {
    observe_summed(az, track, fs_hz, None)
}

/// [`observe_counted`]; with `factors`, `az` holds x, y and z, and each window's `a_w` is
/// ISO 2631-1's vector sum over them with those factors (its `r` that of the three, weighted
/// equally).
pub fn observe_summed(
    az: &CsvColumns,
    track: &SpeedTrack,
    fs_hz: Option<f64>,
    factors: Option<[f64; 3]>,
) -> Result<(Vec<WindowObs>, Lost), LogError> {
    let n = az.signals.len().max(1);
    if factors.is_none() && n > 1 {
        // Without the vector sum a_w is of one signal, the vertical: of several, the first
        // would be weighted by Wk, whichever axis it is.
        return Err(LogError::Config(lqri_core::ConfigError::new(
            "signals",
            n,
            "one, the vertical, without the vector sum",
        )));
    }
    let weights = vec![1.0 / n as f64; n];
    let default = RatioConfig::default();
    let high = match factors {
        Some(k) => lqri_logs::analyze_summed(az, &weights, &default, fs_hz, k)?,
        None => lqri_logs::analyze_weighted(az, &weights, &default, fs_hz, lqri_core::comfort::WK)?,
    };
    let timing = high.timing;
    let count = |n: u64| usize::try_from(n).unwrap_or(usize::MAX);
    let lost = Lost {
        gaps: count(timing.skipped_windows.saturating_add(timing.short_windows)),
        non_finite: count(high.discarded_windows),
        reordered: timing.out_of_order.saturating_add(timing.duplicates),
    };
    let window_s = high.window_samples as f64 / high.fs_hz;
    // The same windows with the threshold at the first bin: everything but the DC.
    let config = RatioConfig { f_threshold_hz: 1.0 / window_s, ..RatioConfig::default() };
    let all = analyze(az, &weights, &config, Some(high.fs_hz))?;
    let mut out = Vec::with_capacity(high.windows.len());
    let mut others = all.windows.iter().peekable();
    for w in &high.windows {
        while others.next_if(|o| o.t_start_s < w.t_start_s).is_some() {}
        let Some(o) = others.next_if(|o| o.t_start_s == w.t_start_s) else { continue };
        let Judged { left_out, speed_mps, set_aside } = judge(track, w.t_start_s, w.t_start_s + window_s);
        out.push(WindowObs {
            t_start_s: w.t_start_s,
            r: w.r,
            r_low: (o.r - w.r).max(0.0),
            aw_mps2: w.aw_mps2,
            speed_mps,
            left_out,
            set_aside,
        });
    }
    Ok((out, lost))
}

/// The steady windows grouped by |speed|: sorted by speed, a group spans at most
/// [`GROUP_WIDTH_MPS`] and needs [`MIN_GROUP_WINDOWS`] windows.
pub fn groups(windows: &[WindowObs]) -> Vec<SpeedGroup> {
    let mut steady: Vec<(f64, f64, f64)> = windows
        .iter()
        .filter(|w| w.steady())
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
        WindowObs {
            t_start_s: 0.0,
            r,
            r_low: r / 2.0,
            aw_mps2: None,
            speed_mps: Some(v),
            left_out: None,
            set_aside: 0,
        }
    }

    #[test]
    fn groups_split_by_speed_and_drop_small_ones() {
        let mut w: Vec<WindowObs> =
            (0..10).map(|i| obs(0.39 + 0.001 * i as f64, 0.002 + 0.0001 * i as f64)).collect();
        w.extend((0..6).map(|_| obs(-0.79, 0.008)));
        w.extend((0..4).map(|_| obs(0.6, 0.1)));
        w.push(WindowObs { left_out: Some(LeftOutReason::Turning), ..obs(0.39, 1.0) });
        let g = groups(&w);
        assert_eq!(g.len(), 2);
        assert_eq!((g[0].windows, g[1].windows), (10, 6));
        assert!((g[0].r_median - 0.00245).abs() < 1e-12);
        assert!((g[1].speed_mps - 0.79).abs() < 1e-12);
    }

    #[test]
    fn a_window_left_out_says_why() {
        // 10 Hz speed samples over 0-6 s: straight at 0.5, turning in place, standing,
        // speeding up, reversing through 0; nothing at 5-6 s.
        let mut t = Vec::new();
        let (mut v, mut w) = (Vec::new(), Vec::new());
        for k in 0..50 {
            let s = k as f64 / 10.0;
            let (speed, yaw) = match k / 10 {
                0 => (0.5, 0.0),
                1 => (0.0, 0.8),
                2 => (0.01, 0.0),
                3 => (0.3 + 0.02 * (k % 10) as f64, 0.0),
                _ => (0.05 * (k % 10) as f64 - 0.2, 0.0),
            };
            t.push(s);
            v.push(speed);
            w.push(yaw);
        }
        let track = SpeedTrack::new(&t, &v, &w);
        let why = |t0: f64| judge(&track, t0, t0 + 1.0).left_out;
        assert_eq!(why(0.0), None);
        assert_eq!(why(1.0), Some(LeftOutReason::Turning));
        assert_eq!(why(2.0), Some(LeftOutReason::Standing));
        assert_eq!(why(3.0), Some(LeftOutReason::SpeedChanging));
        assert_eq!(why(4.0), Some(LeftOutReason::SpeedChanging));
        assert_eq!(why(5.5), Some(LeftOutReason::NoSpeed));
        // A sample with a NaN yaw rate is the track's to reject: the window is judged on the
        // rest.
        let track = SpeedTrack::new(&[0.0, 0.5], &[0.5, 0.5], &[f64::NAN, 0.0]);
        assert_eq!((track.rejected, judge(&track, 0.0, 1.0).left_out), (1, None));
    }

    #[test]
    fn single_wrong_speed_samples_are_set_aside_and_counted() {
        // A wheel log at 6.5 Hz, straight at 0.55 m/s, one sample in four at half the speed:
        // every window was "speed changing" when judged by its extremes.
        let t: Vec<f64> = (0..65).map(|k| k as f64 / 6.5).collect();
        let v: Vec<f64> = (0..65).map(|k| if k % 4 == 3 { 0.275 } else { 0.55 }).collect();
        let track = SpeedTrack::new(&t, &v, &vec![0.0; 65]);
        for w in 0..9 {
            let j = judge(&track, w as f64, w as f64 + 1.0);
            assert_eq!(j.left_out, None, "window {w}: {j:?}");
            assert!((1..=2).contains(&j.set_aside), "window {w}: {j:?}");
            assert!((j.speed_mps.unwrap() - 0.55).abs() < 1e-12, "{j:?}");
        }
        // Half the samples off is no steady driving: a ramp, or a stop.
        let v: Vec<f64> = (0..65).map(|k| if k % 2 == 0 { 0.275 } else { 0.55 }).collect();
        let track = SpeedTrack::new(&t, &v, &vec![0.0; 65]);
        assert_eq!(judge(&track, 2.0, 3.0).left_out, Some(LeftOutReason::SpeedChanging));
        let ramp: Vec<f64> = (0..65).map(|k| 0.05 * k as f64).collect();
        let track = SpeedTrack::new(&t, &ramp, &vec![0.0; 65]);
        assert_eq!(
            judge(&track, 2.0, 3.0),
            Judged {
                left_out: Some(LeftOutReason::SpeedChanging),
                speed_mps: judge(&track, 2.0, 3.0).speed_mps,
                set_aside: 0
            }
        );
    }
}
