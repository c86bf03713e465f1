//! Errors of fitting.

use lqri_logs::LogError;
use lqri_sim::SimError;
use thiserror::Error;

/// Why a fit or a prediction failed.
#[derive(Debug, Error)]
pub enum FitError {
    /// A log could not be read.
    #[error(transparent)]
    Log(#[from] LogError),
    /// The simulator refused its input.
    #[error(transparent)]
    Sim(#[from] SimError),
    /// A run argument is not `imu.csv,wheels.csv` or an MCAP file.
    #[error("run `{run}`: {message}")]
    RunSpec {
        /// The argument.
        run: String,
        /// What is wrong.
        message: String,
    },
    /// A run's IMU cannot stand for what the node will measure (its axes, its gravity). Its
    /// message names the run only through the caller's context (`tune` and the replay add it).
    #[error("{message}")]
    Imu {
        /// The argument.
        run: String,
        /// What is wrong.
        message: String,
    },
    /// No run has enough steady, straight windows at one speed.
    #[error("no steady straight driving to fit: {detail}")]
    NothingToFit {
        /// Windows seen per run.
        detail: String,
    },
    /// The logs were sampled at different rates: a configuration is for one IMU, and `r` (its
    /// band above `f_th` against the whole) depends on the rate.
    #[error(
        "the logs have different IMU rates ({first_hz} Hz in {first}, {hz} Hz in {log}): a configuration is for one IMU's rate; tune each rate on its own"
    )]
    Rates {
        /// The first log, and its rate.
        first: String,
        /// Its rate, Hz.
        first_hz: f64,
        /// A log at another rate.
        log: String,
        /// That log's rate, Hz.
        hz: f64,
    },
    /// The group asked to set `r0` on is not among the logs' labels.
    #[error("target group {label}: no log has that label; the groups are {groups}")]
    NoSuchGroup {
        /// The label asked for.
        label: String,
        /// The groups there are, comma-separated.
        groups: String,
    },
    /// A setting is out of range.
    #[error("{0}")]
    Range(lqri_core::ConfigError),
}
