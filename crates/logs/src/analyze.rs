//! The high-frequency content ratio per window over a whole log, with the core's meter.
//!
//! Real logs are irregular; this is how each irregularity is handled:
//! - **out of order**: samples are put in time order (a stable sort); each sample stamped
//!   before its predecessor in the file is counted;
//! - **duplicates**: of several samples with the same stamp the first is kept, the others are
//!   dropped and counted;
//! - **non-finite**: a sample with a non-finite stamp is dropped; one with a non-finite value
//!   spoils its window (the meter's rule). Both are counted as rejected;
//! - **unrepresentable stamps**: a stamp so large (|t| above about 1.1·10¹¹ s at 100 Hz: 3500
//!   years) that a double cannot resolve a quarter of 1 % of a sample period there is dropped
//!   and counted as rejected, as a non-finite one is: no time grid can be laid at it;
//! - **the rate** (unless given) is the median step between the sorted, distinct stamps;
//! - **windows are defined by time** ([`lqri_core::grid`], the rule the online controller
//!   follows too): window `k` is sampled on the grid `t₀ + k·Δt_win + j/f_s`, `j = 0 … N−1`.
//!   Each sample takes the next slot as it is when stamped within a period of it (jitter is
//!   in the stamps, not in the sensor's sampling); a slot with no sample (a lost one) is
//!   interpolated linearly between its neighbours, and a sample more than a period early for
//!   its slot (a faster sensor) is surplus, dropped and counted;
//! - **gaps**: a step longer than the longest gap bridged (0.1 s for 1 s windows) is a gap:
//!   counted, the longest step reported, the window it falls in skipped and counted, never
//!   filled in, and the grid starts again at the first sample after it (the windows keep
//!   their numbers from `t₀`);
//! - **missing samples**: a window with more than a tenth of its `N` slots interpolated is
//!   skipped and counted (`short_windows`).

use lqri_core::ConfigError;
use lqri_core::comfort::{Exposure, Weighting};
use lqri_core::ratio::{RatioConfig, RatioMeter};
use lqri_core::stats::quantile_sorted;

use crate::comfort_pass::ComfortPass;
use crate::csv_log::CsvColumns;
use crate::error::LogError;
use crate::rate::check_resolvable;
pub use crate::rate::median_rate_hz;

/// A window's result.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WindowRatio {
    /// The window's number on the time grid (0 from the first stamp), so that windows lost to
    /// gaps or bad samples leave a hole in the numbering instead of renumbering the rest.
    pub index: u64,
    /// Stamp of the window's first sample (of its first grid point if it was resampled), s.
    pub t_start_s: f64,
    /// The ratio `r`.
    pub r: f64,
    /// The first signal's frequency-weighted r.m.s. acceleration `a_w` over the window, m/s²,
    /// when a weighting was asked for ([`analyze_weighted`]).
    pub aw_mps2: Option<f64>,
}

/// What was irregular in a log's time stamps, and what it cost.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct TimingReport {
    /// Samples stamped before their predecessor in the file (put back in order).
    pub out_of_order: u64,
    /// Samples dropped because an earlier one has the same stamp.
    pub duplicates: u64,
    /// Steps longer than the longest gap a window bridges ([`lqri_core::grid::longest_gap_s`]).
    pub gaps: u64,
    /// The longest step, s (0 with fewer than two samples).
    pub longest_step_s: f64,
    /// Windows with a ratio that had a slot interpolated (a lost sample bridged).
    pub resampled_windows: u64,
    /// Windows skipped because a gap fell in them (or they lay wholly inside one).
    pub skipped_windows: u64,
    /// Windows skipped because more than a tenth of their `N` slots had no sample.
    pub short_windows: u64,
    /// Samples dropped for coming more than a period before their slot.
    pub surplus_samples: u64,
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
    /// Windows dropped because they held a non-finite value (or one so large its power
    /// overflowed).
    pub discarded_windows: u64,
    /// Irregular stamps.
    pub timing: TimingReport,
    /// With a weighting ([`analyze_weighted`]): the exposure over the windows' weighted
    /// signals (VDV, MTVV, crest factor), each window's content taken as periodic in it, as its
    /// `a_w` does.
    pub exposure: Option<Exposure>,
    /// With the vector sum ([`analyze_summed`]): its factors `[k_x, k_y, k_z]`; each window's
    /// `aw_mps2` is then the total over three axes, and the exposure the vertical's.
    pub vector_sum_factors: Option<[f64; 3]>,
}

impl Analysis {
    /// Median, minimum and maximum of `r`, if there is any window.
    pub fn summary(&self) -> Option<(f64, f64, f64)> {
        let mut r: Vec<f64> = self.windows.iter().map(|w| w.r).collect();
        if r.is_empty() {
            return None;
        }
        r.sort_by(f64::total_cmp);
        Some((quantile_sorted(&r, 0.5), quantile_sorted(&r, 0.0), quantile_sorted(&r, 1.0)))
    }
}

use lqri_core::grid::GridMeter;

/// The finest a stamp must resolve, in periods: a quarter of this is the most a double may
/// round a stamp by (beyond about 10¹¹ s at 100 Hz it cannot).
pub(crate) const RESOLUTION_PERIODS: f64 = 0.01;

/// Ratio per window, with windows defined by time (see the module's documentation).
/// `config.fs_hz` is replaced by the log's median rate unless `fs_hz` is given; the window is
/// snapped to a whole number of samples of that rate.
pub fn analyze(
    columns: &CsvColumns,
    weights: &[f64],
    config: &RatioConfig,
    fs_hz: Option<f64>,
) -> Result<Analysis, LogError> {
    analyze_counted(columns, weights, config, fs_hz, None).map(|(a, _)| a)
}

/// [`analyze`], with each window's `a_w` of its first signal under `weighting` as well (ISO
/// 2631-1: Wk for the vertical axis), from the very samples the ratio was computed on.
pub fn analyze_weighted(
    columns: &CsvColumns,
    weights: &[f64],
    config: &RatioConfig,
    fs_hz: Option<f64>,
    weighting: Weighting,
) -> Result<Analysis, LogError> {
    analyze_counted(columns, weights, config, fs_hz, Some((weighting, None))).map(|(a, _)| a)
}

/// [`analyze`], with each window's ISO 2631-1 vector sum over its three signals, in the order
/// x, y, z (Wd, Wd, Wk) with the factors `[k_x, k_y, k_z]`; the exposure is the vertical's.
pub fn analyze_summed(
    columns: &CsvColumns,
    weights: &[f64],
    config: &RatioConfig,
    fs_hz: Option<f64>,
    factors: [f64; 3],
) -> Result<Analysis, LogError> {
    if columns.signals.len() != 3 {
        return Err(LogError::Config(ConfigError::new(
            "signals",
            columns.signals.len(),
            "three, in the order x, y, z, for the vector sum",
        )));
    }
    analyze_counted(columns, weights, config, fs_hz, Some((lqri_core::comfort::WK, Some(factors))))
        .map(|(a, _)| a)
}

/// [`analyze`], and how many grid points it filled (for the test that work stays linear in
/// the number of samples whatever the stamps).
fn analyze_counted(
    columns: &CsvColumns,
    weights: &[f64],
    config: &RatioConfig,
    fs_hz: Option<f64>,
    weighting: Option<(Weighting, Option<[f64; 3]>)>,
) -> Result<(Analysis, u64), LogError> {
    let (meter, fs_hz) = meter_for(columns, weights, config, fs_hz)?;
    let n = meter.window_samples();
    let mut comfort = weighting.map(|(w, k)| ComfortPass::new(fs_hz, n, w, k)).transpose()?;
    let period = 1.0 / fs_hz;
    // Beyond this magnitude a double's spacing exceeds a quarter of the grid tolerance.
    let (order, mut timing, bad_stamps) =
        ordered(columns, RESOLUTION_PERIODS * period / (4.0 * f64::EPSILON));
    for (&a, &b) in order.iter().zip(order.iter().skip(1)) {
        let step = row(&columns.time_s, b) - row(&columns.time_s, a);
        timing.longest_step_s = timing.longest_step_s.max(step);
    }
    let mut grid = GridMeter::around(meter);
    let windows = crate::grid::lay(columns, &order, &mut grid, &mut timing, comfort.as_mut());
    let counts = grid.meter_counts();
    let grid_counts = grid.counts();
    // Every non-finite value in the log, whether or not a window needed it.
    let bad_values =
        order.iter().filter(|&&i| columns.signals.iter().any(|c| !row(c, i).is_finite())).count() as u64;
    let analysis = Analysis {
        fs_hz,
        window_samples: n,
        samples: columns.len(),
        windows,
        rejected_samples: bad_stamps + bad_values,
        discarded_windows: counts
            .discarded_windows
            .saturating_sub(grid_counts.gap_windows + grid_counts.short_windows),
        timing,
        vector_sum_factors: weighting.and_then(|(_, k)| k),
        exposure: comfort.map(|c| c.weighed.into_exposure()),
    };
    Ok((analysis, grid_counts.points))
}

/// The meter for a log: at `fs_hz` if given, else at the rate its stamps measure (with the
/// window snapped to whole samples); the rate it runs at.
fn meter_for(
    columns: &CsvColumns,
    weights: &[f64],
    config: &RatioConfig,
    fs_hz: Option<f64>,
) -> Result<(RatioMeter, f64), LogError> {
    let measured = fs_hz.is_none();
    let fs_hz = match fs_hz {
        Some(f) => f,
        None => median_rate_hz(columns)?,
    };
    if fs_hz.is_finite() && fs_hz > 0.0 {
        check_resolvable(columns, fs_hz)?;
    }
    // A measured 100.000000000002 Hz is a 100 Hz IMU: f_th = 50 Hz is its Nyquist frequency,
    // refused as a configuration at 100 Hz refuses it, not taken for just below it.
    let nominal_hz = (fs_hz * 1e3).round() / 1e3;
    if measured && nominal_hz > 0.0 && config.f_threshold_hz >= 0.5 * nominal_hz {
        return Err(lqri_core::ConfigError::new(
            "f_threshold_hz",
            config.f_threshold_hz,
            format!("(0, f_s/2) = (0, {}) Hz at the log's {nominal_hz} Hz", 0.5 * nominal_hz),
        )
        .into());
    }
    let asked_window_s = config.window_s;
    let mut config = RatioConfig { fs_hz, ..config.clone() };
    // A measured rate is never exact: snap the window to whole samples rather than refuse it.
    // A rate the user gave is exact, and a window that does not fit it is theirs to fix.
    let n = (fs_hz * config.window_s).round();
    if measured && fs_hz.is_finite() && n.is_finite() && n >= 1.0 {
        config.window_s = n / fs_hz;
    }
    match RatioMeter::new(&config, weights) {
        Ok(m) => Ok((m, fs_hz)),
        // A rate measured from absurd stamps (out of range, or under 4 samples a second, which
        // no IMU log has) is the file's fault, not a setting's.
        Err(e)
            if measured
                && (e.field == "fs_hz" || (e.field == "window_s" && (fs_hz.is_nan() || fs_hz < 4.0))) =>
        {
            let short = lqri_core::error::short;
            Err(LogError::Timing {
                file: columns.source.clone(),
                message: format!(
                    "the stamps' median step gives a rate of {} Hz, at which a window of {} s holds {} samples \
                     (a window needs 4 to {}); stamps must be in seconds (convert milliseconds or \
                     nanoseconds first)",
                    short(fs_hz),
                    short(asked_window_s),
                    short(fs_hz * asked_window_s),
                    lqri_core::ratio::MAX_WINDOW_SAMPLES,
                ),
                needs_rate: true,
            })
        }
        // The window asked for, not the one snapped to the measured rate (0.00999999999999801).
        Err(e) if measured && e.field == "window_s" => {
            Err(lqri_core::ConfigError::new(e.field, asked_window_s, e.allowed).into())
        }
        Err(e) => Err(e.into()),
    }
}

/// Indices of the samples with stamps within `largest_s` of 0, in time order without
/// repeated stamps; the counts of out-of-order and duplicated stamps; the number of stamps
/// dropped (non-finite or too large).
/// Row `i` of `column`; the rows of every column are those of the stamps, so the NaN (a
/// missing value) never shows in practice.
pub(crate) fn row(column: &[f64], i: usize) -> f64 {
    column.get(i).copied().unwrap_or(f64::NAN)
}

pub(crate) fn ordered(columns: &CsvColumns, largest_s: f64) -> (Vec<usize>, TimingReport, u64) {
    let t = &columns.time_s;
    let mut timing = TimingReport::default();
    let mut order: Vec<usize> =
        t.iter().enumerate().filter(|(_, s)| s.is_finite() && s.abs() <= largest_s).map(|(i, _)| i).collect();
    let bad_stamps = (t.len() - order.len()) as u64;
    let at = |i: usize| row(t, i);
    timing.out_of_order =
        order.iter().zip(order.iter().skip(1)).filter(|&(&a, &b)| at(b) < at(a)).count() as u64;
    if timing.out_of_order > 0 {
        order.sort_by(|&a, &b| at(a).total_cmp(&at(b)));
    }
    let before = order.len();
    order.dedup_by(|later, earlier| at(*later) == at(*earlier));
    timing.duplicates = (before - order.len()) as u64;
    (order, timing, bad_stamps)
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn log(times: Vec<f64>) -> CsvColumns {
        let az = times.iter().map(|t| 9.81 + (t * 75.0).sin()).collect();
        CsvColumns {
            source: "log.csv".into(),
            time_s: times,
            signals: vec![az],
            signal_names: vec!["az".into()],
        }
    }

    fn stamp() -> impl Strategy<Value = f64> {
        prop_oneof![
            8 => -1.0..30.0f64,
            1 => prop_oneof![Just(-1e308), Just(-1e22), Just(1e9), Just(1e300), Just(-1e9), Just(f64::NAN)],
            1 => -1e12..1e12f64,
        ]
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 300, rng_seed: proptest::test_runner::RngSeed::Fixed(11), ..ProptestConfig::default() })]

        /// Whatever the stamps, each sample fills at most the grid points of the longest gap
        /// (0.1 s: 10 at 100 Hz) and one more; a gap beyond it costs nothing.
        #[test]
        fn work_is_linear_in_the_samples_whatever_the_stamps(times in proptest::collection::vec(stamp(), 0..800)) {
            let len = times.len() as u64;
            if let Ok((a, points)) = analyze_counted(&log(times), &[1.0], &RatioConfig::default(), Some(100.0), None) {
                prop_assert!(points <= 11 * len, "{points} grid points filled for {len} samples");
                prop_assert!(a.windows.iter().all(|w| (0.0..=1.0).contains(&w.r)));
            }
        }
    }
}
