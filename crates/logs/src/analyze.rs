//! The high-frequency content ratio per window over a whole log, with the core's meter.

use lqri_core::ratio::{RatioConfig, RatioMeter, WindowEnd};

use crate::csv_log::CsvColumns;
use crate::error::LogError;

/// A window's result.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WindowRatio {
    /// Time stamp of the window's first sample, s.
    pub t_start_s: f64,
    /// The ratio `r`.
    pub r: f64,
}

/// The ratio of every complete window of a log.
#[derive(Debug, Clone, PartialEq)]
pub struct Analysis {
    /// Sampling rate used, Hz (measured or given).
    pub fs_hz: f64,
    /// Samples per window.
    pub window_samples: usize,
    /// Samples read.
    pub samples: usize,
    /// Windows with a ratio, in time order.
    pub windows: Vec<WindowRatio>,
    /// Samples rejected as non-finite (a non-finite time or signal value).
    pub rejected_samples: u64,
    /// Windows dropped because they held a rejected sample.
    pub discarded_windows: u64,
}

impl Analysis {
    /// Median, minimum and maximum of `r`, if there is any window.
    pub fn summary(&self) -> Option<(f64, f64, f64)> {
        let mut r: Vec<f64> = self.windows.iter().map(|w| w.r).collect();
        if r.is_empty() {
            return None;
        }
        r.sort_by(f64::total_cmp);
        let n = r.len();
        let median = if n % 2 == 1 { r[n / 2] } else { 0.5 * (r[n / 2 - 1] + r[n / 2]) };
        Some((median, r[0], r[n - 1]))
    }
}

/// The sampling rate from the median of the finite, positive time steps, Hz.
pub fn median_rate_hz(columns: &CsvColumns) -> Result<f64, LogError> {
    let mut steps: Vec<f64> =
        columns.time_s.windows(2).map(|w| w[1] - w[0]).filter(|d| d.is_finite() && *d > 0.0).collect();
    if steps.is_empty() {
        return Err(LogError::Timing {
            file: columns.source.clone(),
            message: "the time column has no two increasing finite stamps to measure the sampling rate from \
                      (give --fs)"
                .to_owned(),
        });
    }
    steps.sort_by(f64::total_cmp);
    let n = steps.len();
    let median = if n % 2 == 1 { steps[n / 2] } else { 0.5 * (steps[n / 2 - 1] + steps[n / 2]) };
    Ok(1.0 / median)
}

/// Ratio per window. `config.fs_hz` is replaced by the log's median rate unless `fs_hz` is
/// given. Windows hold `N = round(f_s·Δt_win)` consecutive samples from the first one; a
/// trailing partial window is dropped; a sample with a non-finite time or value is rejected,
/// and its window with it.
pub fn analyze(
    columns: &CsvColumns,
    weights: &[f64],
    config: &RatioConfig,
    fs_hz: Option<f64>,
) -> Result<Analysis, LogError> {
    let fs_hz = match fs_hz {
        Some(f) => f,
        None => median_rate_hz(columns)?,
    };
    let mut config = RatioConfig { fs_hz, ..config.clone() };
    // A measured rate is never exact: snap the window to whole samples rather than refuse it.
    let n = (fs_hz * config.window_s).round();
    if fs_hz.is_finite() && n >= 1.0 {
        config.window_s = n / fs_hz;
    }
    let mut meter = RatioMeter::new(&config, weights)?;
    let n = meter.window_samples();
    let mut sample = vec![0.0; columns.signals.len()];
    let mut windows = Vec::with_capacity(columns.len() / n);
    let t0 = columns.time_s.first().copied().unwrap_or(0.0);
    for (i, &t) in columns.time_s.iter().enumerate() {
        for (s, col) in sample.iter_mut().zip(&columns.signals) {
            // A bad time stamp spoils the sample as a bad value does.
            *s = if t.is_finite() { col[i] } else { f64::NAN };
        }
        if let Some(WindowEnd::Ratio(r)) = meter.push(&sample) {
            let first = i + 1 - n;
            let stamp = columns.time_s[first];
            let t_start_s = if stamp.is_finite() { stamp } else { t0 + first as f64 / fs_hz };
            windows.push(WindowRatio { t_start_s, r });
        }
    }
    let counts = meter.counts();
    Ok(Analysis {
        fs_hz,
        window_samples: n,
        samples: columns.len(),
        windows,
        rejected_samples: counts.rejected_samples,
        discarded_windows: counts.discarded_windows,
    })
}
