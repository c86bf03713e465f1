//! `lqri node`: the controller on a robot. IMU and odometry in, the limited command (track
//! mode) or a Nav2 speed limit (limit mode) out, and the status, on a fixed tick of the
//! node's clock.

use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

use lqri_core::{Command, DriveState, LqriController, StopReason};
use lqri_msgs::{Imu, Odometry, PoseStamped, SpeedLimit, Status, Twist, TwistStamped};
use ros2_client::Publisher;

use crate::bridge::{StampMapper, goal_of, imu_acceleration, pose_of, speed_limit_of, state_text, status_of};
use crate::clock::Clock;
use crate::config::{CmdType, NodeConfig, NodeMode};
use crate::dds::{Qos, advertise, drain, linger, start_node, subscribe};
use crate::error::NodeError;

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

/// Runs the controller node until `shutdown` is set, then publishes a final zero command
/// (track mode) or the stop limit (limit mode). `event` hears state changes and warnings.
pub fn run(
    config: &NodeConfig,
    domain_id: u16,
    clock: &dyn Clock,
    shutdown: &AtomicBool,
    event: &mut dyn FnMut(&str),
) -> Result<NodeReport, NodeError> {
    config.validate()?;
    let ros = &config.ros;
    let mut controller = LqriController::new(&config.controller)?;
    let (_context, mut node) = start_node(domain_id, &ros.namespace, &ros.node_name)?;
    let topic = |t: &str| config.resolve(t);
    let imu_sub =
        subscribe::<Imu>(&mut node, &topic(&ros.topics.imu), Qos::Sensor(ros.sensor_reliability, 64))?;
    let track = ros.mode == NodeMode::Track;
    let odom_sub = if track {
        Some(subscribe::<Odometry>(
            &mut node,
            &topic(&ros.topics.odom),
            Qos::Sensor(ros.sensor_reliability, 16),
        )?)
    } else {
        None
    };
    let goal_sub = if track {
        Some(subscribe::<PoseStamped>(&mut node, &topic(&ros.topics.goal), Qos::Command)?)
    } else {
        None
    };
    let cmd_name = topic(&ros.topics.cmd_vel);
    let cmd = if !track {
        None
    } else {
        Some(match ros.cmd_type {
            CmdType::Twist => CmdOut::Twist(advertise::<Twist>(&mut node, &cmd_name, Qos::Command)?),
            CmdType::TwistStamped => CmdOut::Stamped(
                advertise::<TwistStamped>(&mut node, &cmd_name, Qos::Command)?,
                ros.cmd_frame_id.clone(),
            ),
        })
    };
    let limit_name = topic(&ros.topics.speed_limit);
    let limit_pub =
        if track { None } else { Some(advertise::<SpeedLimit>(&mut node, &limit_name, Qos::Latched)?) };
    let status_name = topic(&ros.topics.status);
    let status_pub = advertise::<Status>(&mut node, &status_name, Qos::Command)?;
    event(&format!(
        "lqri node on domain {domain_id}: {} mode, IMU {}, {}",
        if track { "track" } else { "limit" },
        topic(&ros.topics.imu),
        if track {
            format!("odometry {}, command {cmd_name}", topic(&ros.topics.odom))
        } else {
            format!("speed limit {limit_name}")
        }
    ));

    let publish_err = |topic: &str, e: String| NodeError::Publish { topic: topic.to_owned(), message: e };
    let (mut imu_map, mut odom_map) = (StampMapper::default(), StampMapper::default());
    let mut report = NodeReport::default();
    let mut last_state = "";
    let mut last_limit = f64::NAN;
    let mut rate = RateCheck::new(config.controller.ratio.fs_hz);
    let period = 1.0 / ros.tick_hz;
    let limit_every = (ros.tick_hz / ros.limit_rate_hz).round().max(1.0) as u64;
    let mut next = clock.now_s();
    loop {
        let stopping = shutdown.load(Ordering::Relaxed);
        let now = clock.now_s();
        report.bad_messages += drain(&imu_sub, MAX_PER_TICK, |imu: Imu| {
            let t = imu_map.map(imu.header.stamp.seconds(), now);
            controller.push_imu(t, imu_acceleration(&imu));
            rate.push(t);
            report.imu_messages += 1;
        });
        if let Some(sub) = &odom_sub {
            report.bad_messages += drain(sub, MAX_PER_TICK, |odom: Odometry| {
                let t = odom_map.map(odom.header.stamp.seconds(), now);
                controller.update_pose(t, pose_of(&odom));
                report.odom_messages += 1;
            });
        }
        if let Some(sub) = &goal_sub {
            let mut goal = None;
            report.bad_messages += drain(sub, MAX_PER_TICK, |g: PoseStamped| goal = goal_of(&g).or(goal));
            if let Some(g) = goal {
                if controller.set_waypoints(&[g]).is_ok() {
                    event(&format!("goal ({:.2}, {:.2}) m", g[0], g[1]));
                }
            }
        }
        if let Some(warning) = rate.warning() {
            event(&warning);
        }
        let stamp = clock.stamp();
        let (state, status) = match &cmd {
            Some(out) => {
                let mut command = controller.tick(now);
                if stopping {
                    command = zero(command);
                }
                match out {
                    CmdOut::Twist(p) => {
                        p.publish(crate::bridge::twist_of(&command)).map_err(|e| format!("{e:?}"))
                    }
                    CmdOut::Stamped(p, frame) => p
                        .publish(crate::bridge::twist_stamped_of(&command, stamp, frame))
                        .map_err(|e| format!("{e:?}")),
                }
                .map_err(|e| publish_err(&cmd_name, e))?;
                (state_text(command.status.state), command.status)
            }
            None => {
                let fresh = controller.imu_fresh(now) && !stopping;
                let limit = if fresh { controller.v_max_mps() } else { ros.stop_limit_mps };
                if let Some(p) = &limit_pub
                    && (limit != last_limit || report.ticks % limit_every == 0 || stopping)
                {
                    p.publish(speed_limit_of(limit, stamp))
                        .map_err(|e| publish_err(&limit_name, format!("{e:?}")))?;
                    last_limit = limit;
                }
                let state =
                    if fresh { DriveState::Tracking } else { DriveState::Stopped(StopReason::ImuStale) };
                let text = if fresh { "limiting" } else { state_text(state) };
                (text, controller.status(state))
            }
        };
        // A status that cannot be sent must not stop the control loop: the command went out.
        let _ = status_pub.publish(status_of(&status, state, stamp, ""));
        if state != last_state {
            event(&format!("state: {state}"));
            last_state = state;
        }
        report.ticks += 1;
        if stopping {
            break;
        }
        next += period;
        let wait = next - clock.now_s();
        if wait > 0.0 {
            std::thread::sleep(Duration::from_secs_f64(wait));
        } else if wait < -10.0 * period {
            // Far behind (the machine was suspended, or a debugger stopped it): do not race.
            next = clock.now_s();
        }
    }
    linger();
    report.last_state = last_state.to_owned();
    report.counts = controller.status(DriveState::Arrived).counts;
    Ok(report)
}

fn zero(mut command: Command) -> Command {
    command.wheels = lqri_core::WheelSpeeds::ZERO;
    command.twist = lqri_core::Twist2 { linear_mps: 0.0, angular_radps: 0.0 };
    command
}

/// Compares the IMU's measured rate with the configured `ratio.fs_hz` once, after 200
/// samples: the ratio's windows count samples, so a wrong rate mislabels frequencies.
struct RateCheck {
    fs_hz: f64,
    first: Option<f64>,
    count: u64,
    last: f64,
    done: bool,
}

impl RateCheck {
    fn new(fs_hz: f64) -> Self {
        Self { fs_hz, first: None, count: 0, last: 0.0, done: false }
    }

    fn push(&mut self, t: f64) {
        self.first.get_or_insert(t);
        self.count += 1;
        self.last = t;
    }

    fn warning(&mut self) -> Option<String> {
        let first = self.first?;
        if self.done || self.count < 200 || self.last <= first {
            return None;
        }
        self.done = true;
        let measured = (self.count - 1) as f64 / (self.last - first);
        ((measured / self.fs_hz - 1.0).abs() > 0.05).then(|| {
            format!(
                "warning: the IMU arrives at {measured:.1} Hz but controller.ratio.fs_hz = {} Hz: \
                 set it to the IMU's rate",
                self.fs_hz
            )
        })
    }
}
