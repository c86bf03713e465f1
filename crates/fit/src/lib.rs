//! Terrain models: a surface's ratio against speed ([`curve`]), and surfaces fitted to real
//! runs.
//!
//! A real run is reduced to groups of steady, straight windows at one speed, each with its
//! median high-frequency ratio `r` (the paper's, ≥ 5 Hz) and its median low-frequency share
//! (1–5 Hz). The simulator is reduced the same way, by the same code, from its own IMU. The
//! fit finds the surface ([`lqri_sim::terrain::Surface`]: ISO 8608 roughness level and lug
//! relief) whose simulated groups match the measured ones at the measured speeds.
//!
//! - [`curve`]: a surface's median `r` against constant speed, and the oracle speed;
//! - [`observe`]: windows of a log and their grouping by speed;
//! - [`power_law`]: `r = c·v^s` fitted to windows, what `lqri tune` and the scale-free
//!   regulator use;
//! - [`runs`]: reading a run (BorealTC's `imu_XX.csv,pro_XX.csv`, or an MCAP file);
//! - [`model`]: the simulated groups of a surface;
//! - [`fit`]: the search;
//! - [`tune`]: a robot's logs to the set point and slope of its controller.

pub mod curve;
pub mod error;
pub mod fit;
pub mod imu_check;
mod left_out;
pub mod model;
pub mod observe;
pub mod power_law;
pub mod runs;
pub mod tune;

pub use error::FitError;
pub use fit::{FitResult, FitSettings, GroupFit, fit_surface, fit_surface_tracked};
pub use model::{ModelSettings, simulated_group};
pub use observe::{SpeedGroup, WindowObs, groups, observe};
pub use runs::{RunLog, load_run, load_run_xyz};
