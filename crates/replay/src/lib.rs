//! Real ground in the loop. A plant made of real recordings answers the speed a controller
//! drives with the IMU samples of a recorded run of that terrain, so that every measure the
//! controller computes comes from real samples through the project's own meter.
//!
//! - [`ground`]: recorded runs of one terrain, their straight, steady windows grouped by speed;
//! - `windows`: a run's steady windows as the plant plays them (range, gravity, axes);
//! - [`curve`]: the median measure (`r`, or `a_w`) against speed the plant follows between and
//!   beyond them;
//! - [`plant`]: the plant, sample by sample;
//! - [`validate`]: each recorded speed held out and predicted from the others;
//! - [`closed_loop`]: the core's controller driving a kinematic robot on the plant;
//! - [`builtin`]: the shared BorealTC runs, compiled in.
//!
//! docs/REPLAY.md gives the mapping's reasons and its limits.

pub mod builtin;
pub mod closed_loop;
pub mod curve;
pub mod error;
pub mod ground;
pub mod plant;
pub mod validate;
mod windows;

pub use error::ReplayError;
pub use ground::{RecordedGround, RecordedSpeed};
pub use plant::ReplayPlant;
pub use validate::{HeldOut, Validation, leave_one_out};
