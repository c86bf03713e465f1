//! The LQR-I controller as a ROS 2 node, and the simulator as a stand-in robot, over DDS
//! with the pure-Rust `ros2-client` (no ROS installation needed).
//!
//! - [`config`]: topics, namespace, mode (track or limit), command type, QoS;
//! - [`bridge`]: messages to and from the core, pure;
//! - [`dds`]: context, topics, QoS profiles, the spinner;
//! - [`controller_node`]: `lqri node`, the controller ticking on the node's clock;
//! - [`robot_node`]: `lqri sim-robot`, the simulator publishing IMU and odometry and obeying
//!   the command;
//! - [`clock`]: the injected clock.
#![forbid(unsafe_code)]

pub mod bridge;
pub mod clock;
pub mod config;
pub mod controller_node;
pub mod dds;
pub mod error;
pub mod robot_node;

pub use clock::{Clock, SystemClock};
pub use config::{CmdType, NodeConfig, NodeMode, Reliability, RosConfig, Topics};
pub use error::NodeError;
