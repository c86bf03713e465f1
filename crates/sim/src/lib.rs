//! A terrain, vehicle and IMU simulator in which the paper's physics happens, so that the
//! LQR-I controller can run here exactly as on a robot.
//!
//! - [`surface`]: what a surface is (ISO 8608 roughness, joints, stones and roots, lug relief);
//! - [`terrain`]: the road profile of a sequence of surfaces, with the contact-patch low-pass;
//! - [`vehicle`]: the vehicle's parameters and the presets `jackal` and `husky`;
//! - [`body`]: its dynamics, lagging wheels and a rigid body on its tyres (heave and pitch, no
//!   suspension);
//! - [`roll`]: the body's roll, from the left and right tracks' difference;
//! - [`tread`]: the lugged tyres' own periodic excitation;
//! - [`run`]: physics, IMU and controller on their own clocks;
//! - [`robot`]: the simulator driven from outside (a ROS 2 stand-in robot);
//! - [`scenario`]: the TOML scenario a run is a pure function of;
//! - [`constant`]: a straight run at one constant speed (what a surface's curve is measured from);
//! - [`presets`]: the named surfaces and vehicles;
//! - [`synthetic`]: the benchmark's cheap plant (eq. 2 and a synthetic IMU);
//! - [`error`]: what a scenario that cannot be simulated reports.

pub mod body;

/// What the simulated IMU's horizontal axes carry, for a report of ISO 2631-1's vector sum on
/// the simulator: the body's tilt and swing, none of the translation a real robot's tyres give.
pub const SIMULATED_HORIZONTAL_NOTE: &str = "the simulated IMU's x and y carry the body's pitch and \
roll, its own accelerations and its turning,\nnone of the push and scrub of a real robot's tyres: its \
total is close to its vertical but at the slowest speeds,\nwhere a real robot's is not (docs/COMFORT.md, \
\"The vector sum on the simulator\").\n";
pub mod constant;
pub mod error;
mod imu;
pub mod presets;
pub mod robot;
pub mod roll;
pub mod run;
pub mod scenario;
pub mod surface;
pub mod synthetic;
pub mod terrain;
pub mod tread;
pub mod vehicle;
mod world;

pub use error::SimError;
pub use run::{ImuRecord, Row, RunResult, WindowRecord, simulate};
pub use scenario::{Resolved, Scenario};
