//! A log's sampling rate, measured from its stamps, and whether the stamps can be read as
//! seconds on a time grid at all.

use lqri_core::stats::quantile_sorted;

use crate::analyze::{RESOLUTION_PERIODS, ordered, row};
use crate::csv_log::CsvColumns;
use crate::error::LogError;

/// The sampling rate from the median step between the sorted, distinct finite stamps, Hz
/// (so that rows out of order do not change it).
pub fn median_rate_hz(columns: &CsvColumns) -> Result<f64, LogError> {
    let (order, _, _) = ordered(columns, f64::INFINITY);
    rate_of(&order, columns)
}

fn rate_of(order: &[usize], columns: &CsvColumns) -> Result<f64, LogError> {
    let t = &columns.time_s;
    let mut steps: Vec<f64> = order
        .iter()
        .zip(order.iter().skip(1))
        .map(|(&a, &b)| row(t, b) - row(t, a))
        .filter(|d| d.is_finite() && *d > 0.0)
        .collect();
    if steps.is_empty() {
        return Err(LogError::Timing {
            file: columns.source.clone(),
            message: "the stamps hold no two increasing finite values to measure the sampling rate from"
                .to_owned(),
            needs_rate: true,
        });
    }
    steps.sort_by(f64::total_cmp);
    let rate_hz = 1.0 / quantile_sorted(&steps, 0.5);
    // No IMU log is sampled at under 4 Hz: its stamps are in another unit. Said here, for
    // every reader of a log's rate (replay had said "window_s = 1 is out of range").
    if rate_hz.is_nan() || rate_hz < MIN_LOG_RATE_HZ {
        let short = lqri_core::error::short;
        return Err(LogError::Timing {
            file: columns.source.clone(),
            message: format!(
                "the stamps' median step gives a rate of {} Hz, under the {MIN_LOG_RATE_HZ} Hz of any IMU log: \
                 stamps must be in seconds (convert milliseconds or nanoseconds first)",
                short(rate_hz)
            ),
            // A rate given would not mend stamps in another unit.
            needs_rate: false,
        });
    }
    Ok(rate_hz)
}

/// The slowest rate a log's stamps may measure, Hz: a window of 1 s must hold 4 samples.
const MIN_LOG_RATE_HZ: f64 = 4.0;

/// Refuses a log whose every stamp is too large for a double to place on a time grid at
/// `rate_hz` (the bound the analysis drops a stamp beyond): it had been read as a log with every
/// sample rejected, or, at 1e15 s, as one sampled at 8 Hz.
pub(crate) fn check_resolvable(columns: &CsvColumns, rate_hz: f64) -> Result<(), LogError> {
    let largest_s = RESOLUTION_PERIODS / rate_hz / (4.0 * f64::EPSILON);
    let smallest =
        columns.time_s.iter().filter(|t| t.is_finite()).map(|t| t.abs()).fold(f64::INFINITY, f64::min);
    if smallest.is_finite() && smallest > largest_s {
        let short = lqri_core::error::short;
        return Err(LogError::Timing {
            file: columns.source.clone(),
            message: format!(
                "the stamps start at {} s, where a double's spacing is about {} s: too coarse to place samples \
                 on a time grid; give the stamps from the log's start (subtract the first)",
                short(smallest),
                short(smallest * f64::EPSILON)
            ),
            needs_rate: false,
        });
    }
    Ok(())
}
