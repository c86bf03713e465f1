//! What can go wrong building or running a replay.

use lqri_core::ConfigError;
use lqri_fit::FitError;

use crate::ground::SmallSpeed;

/// A replay's error.
#[derive(Debug, thiserror::Error)]
pub enum ReplayError {
    /// A log could not be read or analysed.
    // Not a `source`: the message holds it already, and a chain printed on one line ("outer:
    // inner") said it twice.
    #[error("{log}: {error}")]
    Log {
        /// The log.
        log: String,
        /// Why.
        error: FitError,
    },
    /// A log's IMU cannot stand for the ground (its axes, or its vertical's scale).
    #[error("{log}: {message}")]
    Imu {
        /// The log.
        log: String,
        /// Why, in words.
        message: String,
    },
    /// A speed asked for gives a set point the measure does not take.
    #[error(
        "terrain {terrain} at {speed_mps:.3} m/s: the plant's median {symbol} there is {value:.4}{unit}, beyond the set points {symbol} takes ({low} to {high}{unit}): ask a speed where it is within them"
    )]
    SetPointRange {
        /// The terrain.
        terrain: String,
        /// The speed asked for, m/s.
        speed_mps: f64,
        /// The measure's symbol and unit.
        symbol: &'static str,
        /// Its unit, with a space before it (empty for `r`).
        unit: String,
        /// The median there.
        value: f64,
        /// The measure's set-point range.
        low: f64,
        /// Its top.
        high: f64,
    },
    /// The logs of one terrain were sampled at different rates.
    #[error(
        "terrain {label}: its logs have different IMU rates ({first_hz} Hz, and {hz} Hz in {log}): give each rate its own --label"
    )]
    Rates {
        /// The terrain.
        label: String,
        /// The first log's rate, Hz.
        first_hz: f64,
        /// The log that differs.
        log: String,
        /// Its rate, Hz.
        hz: f64,
    },
    /// No run was given for a terrain.
    #[error("terrain {label}: no run")]
    NoRuns {
        /// The terrain.
        label: String,
    },
    /// A terrain had no speed with enough straight, steady windows.
    #[error(
        "terrain {label}: no speed with at least {min} straight, steady windows{small}{lost}",
        min = crate::ground::MIN_SPEED_WINDOWS,
        small = describe_small(.small),
        lost = describe_lost(*.irregular_windows, *.still_windows, *.no_speed_windows, *.beyond_range_samples)
    )]
    NoSpeed {
        /// The terrain.
        label: String,
        /// The speeds it had, too small.
        small: Vec<SmallSpeed>,
        /// Windows lost to a gap or a non-finite sample.
        irregular_windows: usize,
        /// Steady windows left out for having no vibration.
        still_windows: usize,
        /// Windows with no speed sample in them.
        no_speed_windows: usize,
        /// Readings beyond the IMU's range, dropped with their windows.
        beyond_range_samples: u64,
    },
    /// No terrain had two recorded speeds to fit the slope the plant extrapolates with.
    #[error(
        "no terrain has two recorded speeds: the plant needs a slope d ln r / d ln v to go beyond a recorded speed"
    )]
    NoSlope,
    /// The meter's configuration was refused.
    #[error("the meter: {0}")]
    Meter(ConfigError),
    /// A setting was out of range.
    #[error("{0}")]
    Setting(ConfigError),
}

fn describe_small(small: &[SmallSpeed]) -> String {
    if small.is_empty() {
        return String::new();
    }
    let each: Vec<String> =
        small.iter().map(|s| format!("{} at {:.2} m/s", s.windows, s.speed_mps)).collect();
    format!(" (it had {})", each.join(", "))
}

fn describe_lost(irregular: usize, still: usize, no_speed: usize, beyond: u64) -> String {
    let mut parts = Vec::new();
    if beyond > 0 {
        parts.push(format!(
            "those with {beyond} readings beyond ±16 g, the range the node keeps (it takes them for no measurement)"
        ));
    }
    if irregular > 0 {
        parts.push(format!("{irregular} lost to gaps or non-finite samples"));
    }
    if still > 0 {
        parts.push(format!("{still} without vibration (an IMU that does not change)"));
    }
    if no_speed > 0 {
        parts.push(format!(
            "{no_speed} with no speed sample in them (do the IMU's and the speed's stamps overlap?)"
        ));
    }
    if parts.is_empty() { String::new() } else { format!("; windows left out: {}", parts.join(", ")) }
}

impl ReplayError {
    pub(crate) fn log(log: &str, source: impl Into<FitError>) -> Self {
        Self::Log { log: log.into(), error: source.into() }
    }
}
