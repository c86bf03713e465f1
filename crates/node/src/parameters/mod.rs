//! The node's configuration as ROS 2 parameters, served as `ros2 param` expects: every field
//! under its dotted name (`controller.regulator.r0`), listed, read and described, the live
//! ones changed while the node runs and the structural ones refused, each change told on
//! `/parameter_events`.
//!
//! - [`values`]: the configuration's fields as parameter values (nested ones written flat);
//! - [`docs`]: what each parameter means;
//! - [`store`]: the parameters and the rules of a change, pure;
//! - [`services`]: the six `rcl_interfaces` services and `/parameter_events` over DDS.

pub mod docs;
pub mod services;
pub mod store;
pub mod values;

pub use store::{Change, ParamStore};
