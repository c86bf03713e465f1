//! The LQR-I vibration-aware speed controller for unmanned ground vehicles, as a pure library.
//!
//! After "High-Frequency Vibration Reduction for Unmanned Ground Vehicles on Unstructured
//! Terrain": an FFT of 1 s windows of vertical acceleration gives the high-frequency content
//! ratio `r` ([`ratio`], on a time grid: [`grid`]), an integral regulator with projection turns `r0 − r` into a speed
//! limit ([`regulator`]), and a finite-horizon LQR on the linearised differential drive
//! ([`model`], [`discretize`], [`lqr`], [`schedule`], [`tracking`]) tracks waypoints with its
//! command scaled down to the limit ([`controller`]), configured by [`config`] (validated
//! field by field, errors in [`error`]); [`stats`] holds the quantiles every crate takes.
//!
//! No files, clocks, threads or printing: every input carries its own time stamp, and the
//! controller allocates nothing once built.
//!
//! ```
//! use lqri_core::{ControllerConfig, LqriController, Pose2};
//!
//! // The paper's controller; `ControllerConfig::default()` adds what a robot needs (rate
//! // limits, anti-windup, a lookahead).
//! let mut ctl = LqriController::new(&ControllerConfig::paper().validate()?);
//! ctl.update_pose(0.0, Pose2::new(0.0, 0.0, 0.0));
//! ctl.push_imu(0.0, [0.0, 0.0, 9.81]);
//! let cmd = ctl.tick(0.0);
//! // Far from the 15 m waypoint the LQR asks for more than V0 = 1 m/s; eq. 7 scales it down.
//! assert!((cmd.twist.linear_mps - 1.0).abs() < 1e-12);
//! # Ok::<(), lqri_core::ConfigError>(())
//! ```

pub mod comfort;
pub mod config;
mod config_text;
pub mod controller;
pub mod discretize;
pub mod error;
mod exact;
pub mod grid;
pub mod lqr;
pub mod measure;
pub mod model;
pub mod ratio;
pub mod regulator;
pub mod schedule;
pub mod stats;
pub mod tracking;

pub use config::{ControllerConfig, Gravity, J100_TRACK_WIDTH_M, Mode, ValidConfig};
pub use controller::{
    Command, Counts, DriveState, GravityFault, HorizontalAxis, HorizontalGravity, LiveConfig, LqriController,
    NoProgress, Status, StopReason,
};
pub use error::{ConfigError, LqrError};
pub use measure::{Measure, MeasureMeter};
pub use model::{DiffDrive, Pose2, Twist2, WheelSpeeds};
pub use ratio::{RatioConfig, RatioMeter, WindowEnd};

// The library page's Rust example is compiled and run as a doctest.
#[cfg(doctest)]
#[doc = include_str!("../../../docs/LIBRARY.md")]
struct LibraryDoctests;
