//! The LQR-I controller as a ROS 2 node over DDS with the pure-Rust `ros2-client` (no ROS
//! installation needed).
//!
//! - [`task`]: every decision of the node as a pure task: messages and time in, what to
//!   publish out;
//! - [`config`]: topics, namespace, mode (track or limit), command type, QoS;
//! - [`bridge`]: messages to and from the core, pure; [`stamps`]: senders' stamps on the
//!   node's clock;
//! - [`dds`]: context, node, topics, QoS profiles;
//! - [`controller_node`]: `lqri node`, the thin DDS adapter around the task;
//! - [`clock`]: the injected clock, and [`sim_time`] the one that follows `/clock`;
//! - [`health`]: what `/diagnostics` says, pure;
//! - [`params`]: `--ros-args` (remappings, parameters, parameter files) applied to the
//!   configuration;
//! - [`record`]: `--record`, every message in and out to an MCAP file, off the control thread;
//! - [`parameters`]: every configuration field as a ROS 2 parameter, the live ones changed
//!   while the node runs ([`live`]), served by the [`side`] thread with the output's
//!   discovery check ([`graph`]);
//! - [`log`]: the log off the control path, to stderr and `/rosout` ([`log_sinks`]);
//! - [`notice`]: what the task tells the operator.

pub mod bridge;
pub mod clock;
pub mod config;
pub mod controller_node;
pub mod dds;
pub mod error;
pub mod graph;
pub mod health;
pub mod live;
pub mod log;
pub mod log_sinks;
pub mod notice;
pub mod parameters;
pub mod params;
pub mod record;
pub mod side;
pub mod sim_time;
pub mod stamps;
pub mod task;
pub mod wiring;

pub use clock::{Clock, SystemClock};
pub use config::{CmdType, J100_TRACK_WIDTH_M, NodeConfig, NodeMode, Reliability, RosConfig, Topics};
pub use error::{NodeError, SetupError};
pub use params::{ParamError, RosArgs};
pub use task::{GoalMsg, Inputs, NodeTask, Outputs};
