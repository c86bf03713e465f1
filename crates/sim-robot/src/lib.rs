//! The simulator in ROS 2 terms: its outputs as ROS 2 messages ([`messages`]), its runs as
//! ROS 2 MCAP files ([`mcap_run`]), and, here, `lqri sim-robot`: the simulator as a stand-in
//! robot on ROS 2, for trying `lqri node` without a robot. Its physics runs in real
//! time on the node's clock; it publishes the IMU (best effort, as IMU drivers do) and the
//! odometry (reliable), and drives its wheels by the last command, stopping when commands
//! stop for `cmd_timeout_s` (as a Jackal does).

use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

use lqri_core::WheelSpeeds;
use lqri_msgs::{Imu, Odometry, Time, Twist, TwistStamped};
use lqri_sim::Resolved;
use lqri_sim::robot::Robot;

use lqri_node::clock::Clock;
use lqri_node::config::{CmdType, NodeConfig};
use lqri_node::dds::{Qos, advertise, drain, linger, start_node, subscribe};
use lqri_node::error::NodeError;
use thiserror::Error;

pub mod mcap_run;
pub mod messages;

/// Why the stand-in robot could not start or go on.
#[derive(Debug, Error)]
pub enum RobotError {
    /// The simulator refused its scenario.
    #[error(transparent)]
    Sim(#[from] lqri_sim::SimError),
    /// The ROS 2 side failed.
    #[error(transparent)]
    Node(#[from] NodeError),
}

/// Options of the stand-in robot.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RobotOptions {
    /// Stop publishing the IMU after this many seconds (to test a controller's watchdog).
    pub mute_imu_after_s: Option<f64>,
    /// Stop the wheels when no command came for this long, s.
    pub cmd_timeout_s: f64,
    /// Odometry rate, Hz.
    pub odom_hz: f64,
}

impl Default for RobotOptions {
    fn default() -> Self {
        Self { mute_imu_after_s: None, cmd_timeout_s: 0.5, odom_hz: 50.0 }
    }
}

/// What the robot did.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct RobotReport {
    /// IMU messages published.
    pub imu_messages: u64,
    /// Commands received.
    pub commands: u64,
    /// Final position, m.
    pub position_m: [f64; 2],
}

/// Runs the robot until `shutdown` is set.
pub fn run(
    resolved: &Resolved,
    config: &NodeConfig,
    options: &RobotOptions,
    domain_id: u16,
    clock: &dyn Clock,
    shutdown: &AtomicBool,
    event: &mut dyn FnMut(&str),
) -> Result<RobotReport, RobotError> {
    config.validate().map_err(NodeError::from)?;
    let ros = &config.ros;
    let mut robot = Robot::new(resolved)?;
    let (_context, mut node) = start_node(domain_id, &ros.namespace, "sim_robot")?;
    let imu_name = config.resolve(&ros.topics.imu);
    let odom_name = config.resolve(&ros.topics.odom);
    let cmd_name = config.resolve(&ros.topics.cmd_vel);
    let imu_pub = advertise::<Imu>(&mut node, &imu_name, Qos::SensorOut)?;
    let odom_pub = advertise::<Odometry>(&mut node, &odom_name, Qos::Command)?;
    let (twist_sub, stamped_sub) = match ros.cmd_type.resolve(None).0 {
        CmdType::Twist | CmdType::Auto => {
            (Some(subscribe::<Twist>(&mut node, &cmd_name, Qos::Command)?), None)
        }
        CmdType::TwistStamped => (None, Some(subscribe::<TwistStamped>(&mut node, &cmd_name, Qos::Command)?)),
    };
    event(&format!(
        "sim-robot {} on domain {domain_id}: IMU {imu_name} at {} Hz, odometry {odom_name}, commands {cmd_name}",
        resolved.vehicle.name, resolved.vehicle.imu.rate_hz
    ));
    let start = clock.now_s();
    let wall_start = clock.stamp().seconds();
    let stamp_at = |t: f64| Time::from_seconds(wall_start + t);
    let mut report = RobotReport::default();
    let mut samples = Vec::with_capacity(64);
    let (mut command, mut last_cmd_s) = (WheelSpeeds::ZERO, f64::NEG_INFINITY);
    let mut next_odom = 0.0;
    let mut muted = false;
    while !shutdown.load(Ordering::Relaxed) {
        let t = clock.now_s() - start;
        let mut latest = None;
        if let Some(sub) = &twist_sub {
            drain(sub, 1000, |m: Twist| latest = Some(m));
        }
        if let Some(sub) = &stamped_sub {
            drain(sub, 1000, |m: TwistStamped| latest = Some(m.twist));
        }
        if let Some(tw) = latest {
            let ok = tw.linear.x.is_finite() && tw.angular.z.is_finite();
            command = if ok { robot.wheels_for(tw.linear.x, tw.angular.z) } else { WheelSpeeds::ZERO };
            last_cmd_s = t;
            report.commands += 1;
        }
        let wheels = if t - last_cmd_s <= options.cmd_timeout_s { command } else { WheelSpeeds::ZERO };
        samples.clear();
        robot.advance(t, wheels, &mut samples);
        let mute = options.mute_imu_after_s.is_some_and(|m| t >= m);
        if mute && !muted {
            event(&format!("IMU muted at {t:.3} s"));
            muted = true;
        }
        for s in samples.iter().filter(|_| !mute) {
            imu_pub
                .publish(messages::imu_message(stamp_at(s.t_s), s))
                .map_err(|e| NodeError::Publish { topic: imu_name.clone(), message: e.to_string() })?;
            report.imu_messages += 1;
        }
        if robot.time_s() >= next_odom {
            next_odom += 1.0 / options.odom_hz;
            let o = robot.odometry();
            let odom = messages::odometry_message(stamp_at(o.t_s), o.pose, o.speed_mps, o.yaw_rate_radps);
            odom_pub
                .publish(odom)
                .map_err(|e| NodeError::Publish { topic: odom_name.clone(), message: e.to_string() })?;
        }
        std::thread::sleep(Duration::from_millis(2));
    }
    linger();
    let pose = robot.odometry().pose;
    report.position_m = [pose.x_m, pose.y_m];
    Ok(report)
}
