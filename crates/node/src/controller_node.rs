//! `lqri node`: the DDS adapter around [`NodeTask`]. It drains the subscriptions, hands the
//! messages and the time to the task, publishes what the task returns and paces the loop on
//! the injected clock. Every decision is the task's.

use std::sync::atomic::{AtomicBool, Ordering};

use lqri_core::DriveState;
use lqri_msgs::{Imu, Odometry, PoseStamped, SpeedLimit, Status, Twist, TwistStamped};
use ros2_client::Publisher;

use crate::bridge::{goal_of, imu_in, odom_in, speed_limit_of, status_of, twist_of, twist_stamped_of};
use crate::clock::Clock;
use crate::config::{CmdType, NodeConfig, NodeMode};
use crate::dds::{Qos, advertise, drain, linger, start_node, subscribe};
use crate::error::NodeError;
use crate::task::{ImuMsg, Inputs, NodeTask, OdomMsg, Outputs};

/// Most messages read from one subscription in one tick.
const MAX_PER_TICK: usize = 1000;

/// What a finished node did.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct NodeReport {
    /// Ticks run.
    pub ticks: u64,
    /// IMU messages read.
    pub imu_messages: u64,
    /// Odometry messages read.
    pub odom_messages: u64,
    /// Messages that could not be decoded (dropped).
    pub bad_messages: u64,
    /// The state at the end.
    pub last_state: String,
    /// The controller's counters at the end.
    pub counts: lqri_core::controller::Counts,
}

enum CmdOut {
    Twist(Publisher<Twist>),
    Stamped(Publisher<TwistStamped>, String),
}

/// The node's publishers and subscriptions.
struct Wiring {
    imu: ros2_client::Subscription<Imu>,
    odom: ros2_client::Subscription<Odometry>,
    goal: Option<ros2_client::Subscription<PoseStamped>>,
    cmd: Option<(CmdOut, String)>,
    limit: Option<(Publisher<SpeedLimit>, String)>,
    status: Publisher<Status>,
}

fn wire(
    config: &NodeConfig,
    node: &mut ros2_client::Node,
    event: &mut dyn FnMut(&str),
) -> Result<Wiring, NodeError> {
    let ros = &config.ros;
    let topic = |t: &str| config.resolve(t);
    let track = ros.mode == NodeMode::Track;
    // Odometry in both modes: in limit mode the regulator's anti-windup needs to know how
    // fast the robot actually goes.
    let imu = subscribe::<Imu>(node, &topic(&ros.topics.imu), Qos::Sensor(ros.sensor_reliability, 64))?;
    let odom =
        subscribe::<Odometry>(node, &topic(&ros.topics.odom), Qos::Sensor(ros.sensor_reliability, 16))?;
    let goal = if track {
        Some(subscribe::<PoseStamped>(node, &topic(&ros.topics.goal), Qos::Command)?)
    } else {
        None
    };
    let cmd = if track {
        let name = topic(&ros.topics.cmd_vel);
        let out = match ros.cmd_type {
            CmdType::Twist => CmdOut::Twist(advertise::<Twist>(node, &name, Qos::Command)?),
            CmdType::TwistStamped => CmdOut::Stamped(
                advertise::<TwistStamped>(node, &name, Qos::Command)?,
                ros.cmd_frame_id.clone(),
            ),
        };
        Some((out, name))
    } else {
        None
    };
    let limit = if track {
        None
    } else {
        let name = topic(&ros.topics.speed_limit);
        Some((advertise::<SpeedLimit>(node, &name, Qos::Latched)?, name))
    };
    let status = advertise::<Status>(node, &topic(&ros.topics.status), Qos::Command)?;
    event(&format!(
        "{} mode, IMU {}, odometry {}, {}",
        if track { "track" } else { "limit" },
        topic(&ros.topics.imu),
        topic(&ros.topics.odom),
        match (&cmd, &limit) {
            (Some((_, name)), _) => format!("command {name}"),
            (_, Some((_, name))) => format!("speed limit {name}"),
            _ => String::new(),
        }
    ));
    Ok(Wiring { imu, odom, goal, cmd, limit, status })
}

/// Runs the controller node until `shutdown` is set, then publishes a final zero command
/// (track mode) or the stop limit (limit mode). `event` hears state changes and warnings.
pub fn run(
    config: &NodeConfig,
    domain_id: u16,
    clock: &dyn Clock,
    shutdown: &AtomicBool,
    event: &mut dyn FnMut(&str),
) -> Result<NodeReport, NodeError> {
    let mut task = NodeTask::new(config)?;
    let (_context, mut node) = start_node(domain_id, &config.ros.namespace, &config.ros.node_name)?;
    event(&format!("lqri node on domain {domain_id}"));
    let wiring = wire(config, &mut node, event)?;
    let mut report = NodeReport::default();
    let (mut imu, mut odom) =
        (Vec::<ImuMsg>::with_capacity(MAX_PER_TICK), Vec::<OdomMsg>::with_capacity(MAX_PER_TICK));
    let period_s = 1.0 / config.ros.tick_hz;
    let mut next_s = clock.now_s();
    let mut last_state;
    loop {
        let stopping = shutdown.load(Ordering::Relaxed);
        imu.clear();
        odom.clear();
        report.bad_messages += drain(&wiring.imu, MAX_PER_TICK, |m: Imu| imu.push(imu_in(&m)));
        report.bad_messages += drain(&wiring.odom, MAX_PER_TICK, |m: Odometry| odom.push(odom_in(&m)));
        let mut goal = None;
        if let Some(sub) = &wiring.goal {
            report.bad_messages += drain(sub, MAX_PER_TICK, |g: PoseStamped| goal = goal_of(&g).or(goal));
        }
        let out = task.step(clock.now_s(), &Inputs { imu: &imu, odom: &odom, goal, shutdown: stopping });
        publish(&wiring, &out, clock)?;
        for notice in out.notices.iter() {
            event(&notice.to_string());
        }
        last_state = out.state;
        if stopping {
            break;
        }
        next_s = clock.sleep_until(next_s + period_s, period_s);
    }
    linger();
    let (imu_messages, odom_messages, ticks) = task.message_counts();
    report.imu_messages = imu_messages;
    report.odom_messages = odom_messages;
    report.ticks = ticks;
    report.last_state = last_state.to_owned();
    report.counts = task.controller().status(DriveState::Arrived).counts;
    Ok(report)
}

fn publish(wiring: &Wiring, out: &Outputs, clock: &dyn Clock) -> Result<(), NodeError> {
    let stamp = clock.stamp();
    let failed = |topic: &str, e: String| NodeError::Publish { topic: topic.to_owned(), message: e };
    if let (Some((cmd, name)), Some(twist)) = (&wiring.cmd, out.command) {
        match cmd {
            CmdOut::Twist(p) => p.publish(twist_of(&twist)).map_err(|e| format!("{e:?}")),
            CmdOut::Stamped(p, frame) => {
                p.publish(twist_stamped_of(&twist, stamp, frame.as_str())).map_err(|e| format!("{e:?}"))
            }
        }
        .map_err(|e| failed(name, e))?;
    }
    if let (Some((p, name)), Some(limit)) = (&wiring.limit, out.speed_limit_mps) {
        p.publish(speed_limit_of(limit, stamp)).map_err(|e| failed(name, format!("{e:?}")))?;
    }
    // A status that cannot be sent must not stop the control loop: the command went out.
    let _ = wiring.status.publish(status_of(&out.status, out.state, stamp, ""));
    Ok(())
}
