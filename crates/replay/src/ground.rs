//! Recorded ground: the straight, steady windows of real runs on one terrain, grouped by speed
//! and kept as the IMU's vertical acceleration in recorded order. Which windows are steady, and
//! at what speed, is decided by the code `lqri tune` uses ([`lqri_fit::observe`]).

use lqri_core::stats::{median, quantile_sorted};
use lqri_fit::RunLog;
use lqri_fit::observe::GROUP_WIDTH_MPS;
use serde::Serialize;

use crate::error::ReplayError;
use crate::windows::{Taken, as_played, take_windows};

/// Fewest windows that make a recorded speed. The median of `n` windows whose `ln r` scatters
/// by σ ≈ 0.5 (BorealTC's) is uncertain by about 1.25·σ/√n: ×1.32 at 5 windows, ×1.22 at 10;
/// a speed held for a few seconds is not a level to regulate on.
pub const MIN_SPEED_WINDOWS: usize = 10;

/// A window's `r` at or below this is no vibration at all: left out, as `lqri tune` leaves it out.
pub const MIN_RATIO: f64 = lqri_fit::observe::MIN_RATIO;

/// The windows of a ground at about one speed.
#[derive(Debug, Clone, PartialEq)]
pub struct RecordedSpeed {
    /// Median speed of its windows, m/s.
    pub speed_mps: f64,
    /// Each window's `r`, as the log's analysis measured it, in recorded order.
    pub ratios: Vec<f64>,
    /// Each window's `a_w` (ISO 2631-1, Wk), m/s², from the same analysis of the same
    /// samples, in recorded order; with the vector sum, its total over x, y and z.
    pub aw_mps2: Vec<f64>,
    /// Stretches of consecutive windows: vertical acceleration, m/s², gravity included.
    pub stretches: Vec<Vec<f64>>,
    /// With the vector sum: the same stretches' `(x, y)` accelerations, m/s² (else empty).
    pub horizontal: Vec<Vec<[f64; 2]>>,
    /// The logs its windows come from.
    pub logs: Vec<String>,
}

impl RecordedSpeed {
    /// Number of windows.
    pub fn windows(&self) -> usize {
        self.ratios.len()
    }

    /// Median `r` of its windows.
    pub fn r_median(&self) -> f64 {
        median(self.ratios.iter().copied())
    }

    /// Median of its windows' `measure`.
    pub fn median(&self, measure: lqri_core::Measure) -> f64 {
        median(self.values(measure).iter().copied())
    }

    /// Standard deviation of `ln r` over its windows: the scatter a plant must keep.
    pub fn ln_r_sd(&self) -> f64 {
        ln_sd(&self.ratios)
    }

    /// Its windows' values of `measure`: `r`, or `a_w` (m/s²).
    pub fn values(&self, measure: lqri_core::Measure) -> &[f64] {
        match measure {
            lqri_core::Measure::Ratio => &self.ratios,
            lqri_core::Measure::Iso2631 => &self.aw_mps2,
        }
    }
}

/// A speed whose windows were too few to keep.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SmallSpeed {
    /// Its median speed, m/s.
    pub speed_mps: f64,
    /// Its windows.
    pub windows: usize,
}

/// One terrain's recorded ground.
#[derive(Debug, Clone, PartialEq)]
pub struct RecordedGround {
    /// The terrain's label.
    pub label: String,
    /// The IMU's sampling rate, Hz (every log of a ground has the same).
    pub fs_hz: f64,
    /// Samples in a window (1 s).
    pub window_samples: usize,
    /// Its speeds, slowest first.
    pub speeds: Vec<RecordedSpeed>,
    /// Speeds left out for having fewer than [`MIN_SPEED_WINDOWS`] windows.
    pub small: Vec<SmallSpeed>,
    /// Windows lost to a gap or a non-finite sample, and steady windows left out because the
    /// log did not hold exactly one window's samples in them (a jitter the analysis mended).
    pub irregular_windows: usize,
    /// Steady windows left out for having no vibration (`r` at most [`MIN_RATIO`]).
    pub still_windows: usize,
    /// With the vector sum ([`Self::from_runs_summed`]): its factors `[k_x, k_y, k_z]`.
    pub aw_factors: Option<[f64; 3]>,
    /// Readings beyond the IMU's range ±16 g, on any axis read: their windows are dropped
    /// (among `irregular_windows`), as the node drops them.
    pub beyond_range_samples: u64,
    /// The logs that gave no straight, steady window with vibration in it: left out, as
    /// `lqri tune` leaves them out.
    pub unused_logs: Vec<String>,
}

impl RecordedGround {
    /// The ground of the runs `runs`, under `label`.
    pub fn from_runs(label: &str, runs: &[RunLog]) -> Result<Self, ReplayError> {
        Self::of_runs(label, runs, None)
    }

    /// [`Self::from_runs`] of runs read with their x, y and z accelerations
    /// ([`lqri_fit::load_run_xyz`]): the same windows, speeds and `r` (of z), each window's
    /// `a_w` the vector sum with `factors`, and the horizontal samples kept beside the vertical.
    pub fn from_runs_summed(label: &str, runs: &[RunLog], factors: [f64; 3]) -> Result<Self, ReplayError> {
        // As `tune --vector-sum` refuses them: too few axes, a dead or vertical horizontal one.
        for run in runs {
            lqri_fit::imu_check::vector_sum_axes(&run.az)
                .map_err(|message| ReplayError::Imu { log: run.name.clone(), message })?;
        }
        Self::of_runs(label, runs, Some(factors))
    }

    fn of_runs(label: &str, runs: &[RunLog], factors: Option<[f64; 3]>) -> Result<Self, ReplayError> {
        let mut fs_hz: Option<f64> = None;
        let (mut taken, mut irregular_windows, mut still_windows, mut no_speed_windows) =
            (Vec::new(), 0, 0, 0);
        let mut beyond_range_samples = 0u64;
        let mut unused_logs = Vec::new();
        for (log, run) in runs.iter().enumerate() {
            let fs = lqri_logs::median_rate_hz(&run.az).map_err(|e| ReplayError::log(&run.name, e))?;
            match fs_hz {
                Some(f) if (fs / f - 1.0).abs() > 0.01 => {
                    return Err(ReplayError::Rates {
                        label: label.into(),
                        first_hz: f,
                        log: run.name.clone(),
                        hz: fs,
                    });
                }
                Some(_) => {}
                None => fs_hz = Some(fs),
            }
            let fs = fs_hz.unwrap_or(fs);
            let (run, beyond) = as_played(run)?;
            beyond_range_samples += beyond;
            let before = taken.len();
            let counts = take_windows(&run, log, fs, factors, &mut taken)?;
            if taken.len() == before {
                unused_logs.push(run.name.clone());
            }
            irregular_windows += counts.irregular;
            still_windows += counts.still;
            no_speed_windows += counts.no_speed;
        }
        let fs_hz = fs_hz.ok_or_else(|| ReplayError::NoRuns { label: label.into() })?;
        let window_samples = (fs_hz.round() as usize).max(1);
        let (speeds, small) = group(taken, runs, 1.0 / fs_hz * window_samples as f64);
        if speeds.is_empty() {
            return Err(ReplayError::NoSpeed {
                label: label.into(),
                small,
                irregular_windows,
                still_windows,
                no_speed_windows,
                beyond_range_samples,
            });
        }
        Ok(Self {
            label: label.into(),
            fs_hz,
            window_samples,
            speeds,
            small,
            irregular_windows,
            still_windows,
            aw_factors: factors,
            beyond_range_samples,
            unused_logs,
        })
    }

    /// The same ground without its speed `index` (a leave-one-out check's plant).
    pub fn without(&self, index: usize) -> Self {
        let mut out = self.clone();
        if index < out.speeds.len() {
            out.speeds.remove(index);
        }
        out
    }

    /// Every window as `(speed m/s, its measure)`: what a slope is fitted to.
    pub fn windows(&self, measure: lqri_core::Measure) -> Vec<(f64, f64)> {
        self.speeds.iter().flat_map(|s| s.values(measure).iter().map(|&m| (s.speed_mps, m))).collect()
    }

    /// Mean vertical acceleration over every kept sample, m/s²: the gravity the plant adds back.
    pub fn gravity_mps2(&self) -> f64 {
        let (sum, n) = self
            .speeds
            .iter()
            .flat_map(|s| s.stretches.iter().flatten())
            .fold((0.0, 0usize), |(s, n), a| (s + a, n + 1));
        if n == 0 { 0.0 } else { sum / n as f64 }
    }
}

/// The windows grouped by speed as [`lqri_fit::groups`] does (sorted, a group spans at most
/// [`GROUP_WIDTH_MPS`]); within a group, in recorded order, windows that follow each other in
/// a log joined into stretches.
fn group(mut taken: Vec<Taken>, runs: &[RunLog], window_s: f64) -> (Vec<RecordedSpeed>, Vec<SmallSpeed>) {
    taken.sort_by(|a, b| a.speed_mps.total_cmp(&b.speed_mps));
    let (mut speeds, mut small) = (Vec::new(), Vec::new());
    let mut rest = taken.as_mut_slice();
    while let Some(first) = rest.first().map(|t| t.speed_mps) {
        let len = rest.iter().position(|t| t.speed_mps > first + GROUP_WIDTH_MPS).unwrap_or(rest.len());
        let (this, later) = rest.split_at_mut(len);
        let mut v: Vec<f64> = this.iter().map(|t| t.speed_mps).collect();
        v.sort_by(f64::total_cmp);
        let speed_mps = quantile_sorted(&v, 0.5);
        if this.len() < MIN_SPEED_WINDOWS {
            small.push(SmallSpeed { speed_mps, windows: this.len() });
        } else {
            this.sort_by(|a, b| a.log.cmp(&b.log).then(a.t_start_s.total_cmp(&b.t_start_s)));
            speeds.push(speed_of(this, runs, speed_mps, window_s));
        }
        rest = later;
    }
    (speeds, small)
}

fn speed_of(windows: &[Taken], runs: &[RunLog], speed_mps: f64, window_s: f64) -> RecordedSpeed {
    let mut stretches: Vec<Vec<f64>> = Vec::new();
    let mut horizontal: Vec<Vec<[f64; 2]>> = Vec::new();
    let mut logs: Vec<String> = Vec::new();
    let mut previous: Option<(usize, f64)> = None;
    for w in windows {
        let follows = previous
            .is_some_and(|(log, t)| log == w.log && (w.t_start_s - t - window_s).abs() < 0.25 * window_s);
        match stretches.last_mut() {
            Some(last) if follows => last.extend_from_slice(&w.samples),
            _ => stretches.push(w.samples.clone()),
        }
        if !w.horizontal.is_empty() {
            match horizontal.last_mut() {
                Some(last) if follows => last.extend_from_slice(&w.horizontal),
                _ => horizontal.push(w.horizontal.clone()),
            }
        }
        if let Some(run) = runs.get(w.log).filter(|r| !logs.contains(&r.name)) {
            logs.push(run.name.clone());
        }
        previous = Some((w.log, w.t_start_s));
    }
    RecordedSpeed {
        speed_mps,
        ratios: windows.iter().map(|w| w.r).collect(),
        aw_mps2: windows.iter().filter_map(|w| w.aw_mps2).collect(),
        stretches,
        horizontal,
        logs,
    }
}

/// Standard deviation of `ln r` over the positive `ratios` (NaN with fewer than two).
pub fn ln_sd(ratios: &[f64]) -> f64 {
    let ln: Vec<f64> = ratios.iter().filter(|r| **r > 0.0).map(|r| r.ln()).collect();
    if ln.len() < 2 {
        return f64::NAN;
    }
    let mean = ln.iter().sum::<f64>() / ln.len() as f64;
    (ln.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (ln.len() - 1) as f64).sqrt()
}
