//! The high-frequency content ratio (paper §4.1–4.2, eq. 5; SPEC §5) as a streaming meter.
//!
//! Samples arrive one at a time at `f_s`. Every `N = f_s·Δt_win` samples form a window; for
//! each signal `i` the one-sided power spectrum `α⁽ⁱ⁾[j] = |DFT(a⁽ⁱ⁾)[j]|²` on the DFT bins
//! `f_j = j·f_s/N`, `j = 0…⌊N/2⌋`, is computed, the spectra are combined as
//! `α = Σ βᵢ α⁽ⁱ⁾`, and `r = Σ_{f_j ≥ f_th} α[j] / Σ_j α[j]`, a fraction in `[0, 1]`.
//! A window with no power at all (a signal identically zero) has `r = 0`.

use std::sync::Arc;

use realfft::num_complex::Complex;
use realfft::{RealFftPlanner, RealToComplex};
use serde::{Deserialize, Serialize};

use crate::error::{ConfigError, field_path};

/// Relative slack for "`f_j ≥ f_th`", so that a bin computed as 4.9999999 Hz from a measured
/// sampling rate still counts as the 5 Hz bin: ROS stamps are whole nanoseconds, so a 60 Hz
/// rate measured from them is off by parts in 10⁸.
const BIN_EDGE_TOL: f64 = 1e-6;

/// A step between samples longer than this many sample periods is a gap: the controller's
/// window breaks at one, and log analysis counts it and skips the windows that need it.
pub const GAP_PERIODS: f64 = 1.5;

/// Highest IMU rate accepted, Hz.
pub const MAX_FS_HZ: f64 = 10_000.0;
/// Most samples in one window: bounds the meter's buffers (a few MB).
pub const MAX_WINDOW_SAMPLES: usize = 65_536;

/// Taper applied to each window before the DFT.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum WindowFunction {
    /// No taper (the paper's choice).
    #[default]
    Rectangular,
    /// Periodic Hann, `w[i] = ½(1 − cos(2πi/N))` (scipy's `hann(N, sym=False)`).
    Hann,
}

/// How the ratio is scaled.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum RatioScaling {
    /// The fraction of power at or above `f_th`, in `[0, 1]` (SPEC §5's default).
    #[default]
    Fraction,
    /// Eq. 5 as printed: the fraction times `f_s / (2(N − 1))`. Not bounded by 1.
    LiteralEq5,
}

/// Window and spectrum settings of the meter (SPEC §5, §8 defaults).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RatioConfig {
    /// IMU sampling rate `f_s`, Hz.
    pub fs_hz: f64,
    /// Window duration `Δt_win`, s; `f_s·Δt_win` must be a whole number of samples.
    pub window_s: f64,
    /// Threshold frequency `f_th`, Hz, in `(0, f_s/2)`.
    pub f_threshold_hz: f64,
    /// Subtract each window's mean before the DFT (removes gravity's DC).
    pub remove_mean: bool,
    /// Taper applied before the DFT.
    pub window: WindowFunction,
    /// Fraction (default) or eq. 5's literal scaling.
    pub scaling: RatioScaling,
    /// The measure the regulator reads of each window: `r` (default) or ISO 2631-1's `a_w`.
    pub measure: crate::measure::Measure,
    /// The axes `a_w` is taken over: the vertical alone (default) or ISO 2631-1's vector sum.
    pub aw_axes: crate::comfort::AwAxes,
    /// The vector sum's multiplying factors `[k_x, k_y, k_z]`, each from 0.1 to 2.
    #[serde(deserialize_with = "crate::comfort::axes::three_factors")]
    pub aw_factors: [f64; 3],
}

impl Default for RatioConfig {
    fn default() -> Self {
        Self {
            fs_hz: 60.0,
            window_s: 1.0,
            f_threshold_hz: 5.0,
            remove_mean: false,
            window: WindowFunction::Rectangular,
            scaling: RatioScaling::Fraction,
            measure: crate::measure::Measure::Ratio,
            aw_axes: crate::comfort::AwAxes::Vertical,
            aw_factors: crate::comfort::axes::COMFORT_FACTORS,
        }
    }
}

impl RatioConfig {
    /// Samples per window, `N = f_s·Δt_win`, once validated.
    pub fn window_samples(&self) -> usize {
        (self.fs_hz * self.window_s).round() as usize
    }

    /// Checks every field; `prefix` is the table the fields sit in (e.g. `"ratio"`).
    pub fn validate(&self, prefix: &str) -> Result<(), ConfigError> {
        let field = |name: &str| field_path(prefix, name);
        if !(self.fs_hz.is_finite() && self.fs_hz > 0.0 && self.fs_hz <= MAX_FS_HZ) {
            return Err(ConfigError::new(field("fs_hz"), self.fs_hz, format!("(0, {MAX_FS_HZ}] Hz")));
        }
        if !(self.window_s.is_finite() && self.window_s > 0.0) {
            return Err(ConfigError::new(field("window_s"), self.window_s, "a finite duration above 0 s"));
        }
        let n = self.fs_hz * self.window_s;
        if (n - n.round()).abs() > 1e-6 * n.max(1.0) || n.round() < 4.0 || n > MAX_WINDOW_SAMPLES as f64 {
            return Err(ConfigError::new(
                field("window_s"),
                self.window_s,
                format!(
                    "a duration holding a whole number of samples from 4 to {MAX_WINDOW_SAMPLES} at fs_hz = {} (f_s·Δt_win = {})",
                    crate::error::short(self.fs_hz),
                    crate::error::short(n)
                ),
            ));
        }
        let nyquist = self.fs_hz / 2.0;
        if !(self.f_threshold_hz.is_finite() && self.f_threshold_hz > 0.0 && self.f_threshold_hz < nyquist) {
            return Err(ConfigError::new(
                field("f_threshold_hz"),
                self.f_threshold_hz,
                format!("(0, f_s/2) = (0, {}) Hz", crate::error::short(nyquist)),
            ));
        }
        if self.measure == crate::measure::Measure::Iso2631 && self.window != WindowFunction::Rectangular {
            return Err(ConfigError::new(
                field("window"),
                "hann",
                "\"rectangular\" with measure = \"iso2631\" (a_w is taken over the window untapered)",
            ));
        }
        crate::comfort::axes::validate_factors(self.aw_factors, &field("aw_factors"))
    }
}

/// Checks the spectrum weights `βᵢ`: each finite and positive, summing to 1 (within 10⁻⁶).
pub fn validate_weights(weights: &[f64], field: &str) -> Result<(), ConfigError> {
    if weights.is_empty() {
        return Err(ConfigError::new(field, "[]", "at least one signal"));
    }
    if let Some(&bad) = weights.iter().find(|w| !(w.is_finite() && **w > 0.0)) {
        return Err(ConfigError::new(field, bad, "weights above 0"));
    }
    let sum: f64 = weights.iter().sum();
    if (sum - 1.0).abs() > 1e-6 {
        let listed: Vec<String> = weights.iter().map(|w| crate::error::echo(*w)).collect();
        return Err(ConfigError::new(
            field,
            format!("[{}] (sum {})", listed.join(", "), crate::error::short(sum)),
            "weights summing to 1",
        ));
    }
    Ok(())
}

/// What became of a window when its last slot was filled.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum WindowEnd {
    /// Every sample was good: the window's ratio.
    Ratio(f64),
    /// Some samples were rejected or lost: no ratio, the regulator holds.
    Discarded,
}

/// Counters of a meter's life, for status reports.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct MeterCounts {
    /// Samples rejected (non-finite or of the wrong width).
    pub rejected_samples: u64,
    /// Windows that produced a ratio.
    pub completed_windows: u64,
    /// Windows thrown away because samples were rejected or lost.
    pub discarded_windows: u64,
}

/// Streaming high-frequency content ratio over one or more signals.
///
/// All buffers and the FFT plan are made in [`RatioMeter::new`]; [`RatioMeter::push`]
/// allocates nothing.
pub struct RatioMeter {
    config: RatioConfig,
    weights: Vec<f64>,
    n: usize,
    threshold_bin: usize,
    /// Signal-major: signal `i`'s window is `samples[i*n .. (i+1)*n]`.
    samples: Vec<f64>,
    filled: usize,
    tainted: bool,
    taper: Vec<f64>,
    fft: Arc<dyn RealToComplex<f64>>,
    fft_in: Vec<f64>,
    fft_out: Vec<Complex<f64>>,
    scratch: Vec<Complex<f64>>,
    power: Vec<f64>,
    counts: MeterCounts,
}

impl std::fmt::Debug for RatioMeter {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("RatioMeter")
            .field("config", &self.config)
            .field("weights", &self.weights)
            .field("filled", &self.filled)
            .field("counts", &self.counts)
            .finish_non_exhaustive()
    }
}

impl RatioMeter {
    /// A meter over `weights.len()` signals with spectrum weights `βᵢ`.
    pub fn new(config: &RatioConfig, weights: &[f64]) -> Result<Self, ConfigError> {
        config.validate("")?;
        validate_weights(weights, "weights")?;
        Ok(Self::from_valid(config, weights))
    }

    /// A meter from settings already validated.
    pub(crate) fn from_valid(config: &RatioConfig, weights: &[f64]) -> Self {
        let n = config.window_samples();
        let fft = RealFftPlanner::<f64>::new().plan_fft_forward(n);
        let taper = (0..n)
            .map(|i| match config.window {
                WindowFunction::Rectangular => 1.0,
                WindowFunction::Hann => 0.5 * (1.0 - (std::f64::consts::TAU * i as f64 / n as f64).cos()),
            })
            .collect();
        let threshold_bin =
            (config.f_threshold_hz * n as f64 / config.fs_hz - BIN_EDGE_TOL).ceil().max(0.0) as usize;
        Self {
            config: config.clone(),
            weights: weights.to_vec(),
            n,
            threshold_bin,
            samples: vec![0.0; n * weights.len()],
            filled: 0,
            tainted: false,
            taper,
            fft_in: fft.make_input_vec(),
            fft_out: fft.make_output_vec(),
            scratch: fft.make_scratch_vec(),
            power: vec![0.0; n / 2 + 1],
            fft,
            counts: MeterCounts::default(),
        }
    }

    /// The settings the meter was made with.
    pub fn config(&self) -> &RatioConfig {
        &self.config
    }

    /// Samples per window, `N`.
    pub fn window_samples(&self) -> usize {
        self.n
    }

    /// Number of signals per sample.
    pub fn signal_count(&self) -> usize {
        self.weights.len()
    }

    /// Index of the first bin counted as high frequency (`f_j ≥ f_th`).
    pub fn threshold_bin(&self) -> usize {
        self.threshold_bin
    }

    /// Samples already in the current window.
    pub fn filled(&self) -> usize {
        self.filled
    }

    /// Counters since construction.
    pub fn counts(&self) -> MeterCounts {
        self.counts
    }

    /// The combined spectrum `α[j] = Σ βᵢ|DFT(a⁽ⁱ⁾)[j]|²` of the last completed window.
    pub fn power_spectrum(&self) -> &[f64] {
        &self.power
    }

    /// Signal `signal`'s samples of the window that [`Self::push`] has just completed, in order
    /// (a sibling measure of the same window reads them, the comfort meter's `a_w` say). Valid
    /// from the push that ended the window until the next push; `None` for a signal that does
    /// not exist.
    pub fn last_window(&self, signal: usize) -> Option<&[f64]> {
        self.samples.get(signal * self.n..(signal + 1) * self.n)
    }

    /// Adds one sample (one value per signal). A sample that is not finite, or has the wrong
    /// number of values, is rejected and counted: it still takes its slot in time, and the
    /// window it falls in is discarded. Returns what became of the window if this sample
    /// completed it.
    pub fn push(&mut self, sample: &[f64]) -> Option<WindowEnd> {
        if sample.len() == self.weights.len() && sample.iter().all(|v| v.is_finite()) {
            // `samples` holds one window per signal, back to back.
            for (window, &v) in self.samples.chunks_exact_mut(self.n).zip(sample) {
                if let Some(slot) = window.get_mut(self.filled) {
                    *slot = v;
                }
            }
        } else {
            self.counts.rejected_samples += 1;
            self.tainted = true;
        }
        self.filled += 1;
        if self.filled < self.n {
            return None;
        }
        self.filled = 0;
        if std::mem::take(&mut self.tainted) {
            self.counts.discarded_windows += 1;
            return Some(WindowEnd::Discarded);
        }
        match self.compute_ratio() {
            Some(r) => {
                self.counts.completed_windows += 1;
                Some(WindowEnd::Ratio(r))
            }
            None => {
                self.counts.discarded_windows += 1;
                Some(WindowEnd::Discarded)
            }
        }
    }

    /// Marks the current window as discarded when it ends, as a non-finite sample would, without
    /// counting a rejected sample (the time grid's verdict: too few samples, or a bad one that
    /// fell between grid points).
    pub fn discard_window(&mut self) {
        self.tainted = true;
    }

    /// Drops the current partial window (after a gap in the samples, say); the next sample
    /// starts a new window. A partial window with samples in it counts as discarded.
    pub fn restart(&mut self) {
        if self.filled > 0 {
            self.counts.discarded_windows += 1;
        }
        self.filled = 0;
        self.tainted = false;
    }

    fn compute_ratio(&mut self) -> Option<f64> {
        self.power.fill(0.0);
        for (window, &beta) in self.samples.chunks_exact(self.n).zip(&self.weights) {
            let mean = if self.config.remove_mean { window.iter().sum::<f64>() / self.n as f64 } else { 0.0 };
            for ((dst, &src), &w) in self.fft_in.iter_mut().zip(window).zip(&self.taper) {
                *dst = (src - mean) * w;
            }
            self.fft.process_with_scratch(&mut self.fft_in, &mut self.fft_out, &mut self.scratch).ok()?;
            for (p, c) in self.power.iter_mut().zip(&self.fft_out) {
                *p += beta * c.norm_sqr();
            }
        }
        let total: f64 = self.power.iter().sum();
        let high: f64 = self.power.iter().skip(self.threshold_bin).sum();
        // Finite samples so large that their power overflows (±1e307) give no ratio: without
        // this check a NaN total read as "no power" and gave r = 0.
        if !(total.is_finite() && high.is_finite()) {
            return None;
        }
        let fraction = if total > 0.0 { (high / total).clamp(0.0, 1.0) } else { 0.0 };
        let r = match self.config.scaling {
            RatioScaling::Fraction => fraction,
            RatioScaling::LiteralEq5 => fraction * self.config.fs_hz / (2.0 * (self.n as f64 - 1.0)),
        };
        r.is_finite().then_some(r)
    }
}
