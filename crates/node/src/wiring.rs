//! The node's publishers and subscriptions, and the recording's topics beside them: what
//! [`crate::controller_node`] reads from and writes to.

use lqri_files::Topic;
use lqri_msgs::{
    Clock, DiagnosticArray, DiagnosticStatus, Float64, Header, Imu, KeyValue, Message, Odometry, PoseStamped,
    SpeedLimit, Status, Time, Twist, TwistStamped,
};
use ros2_client::{Publisher, Subscription};
use serde::Serialize;

use crate::bridge::{speed_limit_of, status_of, twist_of, twist_stamped_of};
use crate::config::{CmdType, NodeConfig, NodeMode};
use crate::dds::{Qos, advertise, subscribe};
use crate::error::NodeError;
use crate::health::Health;
use crate::record::{RecordReport, Recorder, RecorderSetup};
use crate::task::Outputs;

enum CmdOut {
    Twist(Publisher<Twist>),
    Stamped(Publisher<TwistStamped>, String),
}

/// One output: its publisher, its full topic name, and its topic in the recording.
struct Out<M: Serialize> {
    publisher: Publisher<M>,
    name: String,
    recorded: Option<Topic>,
}

/// The recording's topics (each `None` when not recording or not in this mode).
#[derive(Default)]
pub struct Recording {
    recorder: Option<Recorder>,
    imu: Option<Topic>,
    odom: Option<Topic>,
    goal: Option<Topic>,
    clock: Option<Topic>,
    limit_in: Option<Topic>,
}

impl Recording {
    fn put<M: Message>(&mut self, topic: Option<Topic>, wall_ns: u64, message: &M) {
        if let (Some(r), Some(t)) = (&mut self.recorder, topic) {
            r.record(t, wall_ns, message);
        }
    }

    /// Whether a recording runs.
    pub fn is_on(&self) -> bool {
        self.recorder.is_some()
    }

    /// An IMU message taken.
    pub fn imu(&mut self, wall_ns: u64, m: &Imu) {
        self.put(self.imu, wall_ns, m);
    }

    /// An odometry message taken.
    pub fn odom(&mut self, wall_ns: u64, m: &Odometry) {
        self.put(self.odom, wall_ns, m);
    }

    /// A goal taken.
    pub fn goal(&mut self, wall_ns: u64, m: &PoseStamped) {
        self.put(self.goal, wall_ns, m);
    }

    /// Another source's speed limit taken.
    pub fn limit_in(&mut self, wall_ns: u64, m: &SpeedLimit) {
        self.put(self.limit_in, wall_ns, m);
    }

    /// The simulated time of a tick (`use_sim_time`).
    pub fn clock(&mut self, wall_ns: u64, stamp: Time) {
        self.put(self.clock, wall_ns, &Clock { clock: stamp });
    }

    /// Completes the file.
    pub fn finish(self) -> Result<Option<RecordReport>, NodeError> {
        self.recorder.map(Recorder::finish).transpose()
    }
}

/// The node's publishers and subscriptions.
pub struct Wiring {
    /// IMU in.
    pub imu: Subscription<Imu>,
    /// Odometry in.
    pub odom: Subscription<Odometry>,
    /// Goals in (track mode).
    pub goal: Option<Subscription<PoseStamped>>,
    /// `/clock` in (`use_sim_time`).
    pub clock: Option<Subscription<Clock>>,
    /// Another source's speed limit in (limit mode, `ros.topics.speed_limit_in`).
    pub limit_in: Option<Subscription<SpeedLimit>>,
    cmd: Option<(CmdOut, String, Option<Topic>)>,
    limit: Option<Out<SpeedLimit>>,
    status: Out<Status>,
    ratio: Out<Float64>,
    comfort: Out<Float64>,
    v_max: Out<Float64>,
    diagnostics: Out<DiagnosticArray>,
    /// The recording.
    pub record: Recording,
}

/// What one tick publishes.
pub struct Published<'a> {
    /// The task's outputs.
    pub out: &'a Outputs,
    /// The node clock's stamp for headers.
    pub stamp: Time,
    /// Wall clock for the recording, ns.
    pub wall_ns: u64,
}

fn out<M: Message + Serialize>(
    node: &mut ros2_client::Node,
    setup: &mut Option<RecorderSetup>,
    name: String,
    qos: Qos,
) -> Result<Out<M>, NodeError> {
    let publisher = advertise::<M>(node, &name, qos)?;
    let recorded = setup.as_mut().map(|s| s.topic::<M>(&name)).transpose()?;
    Ok(Out { publisher, name, recorded })
}

fn recorded<M: Message>(setup: &mut Option<RecorderSetup>, name: &str) -> Result<Option<Topic>, NodeError> {
    setup.as_mut().map(|s| s.topic::<M>(name)).transpose()
}

/// Subscribes and advertises the node's topics for `config`, adding each to the recording.
pub fn wire(
    config: &NodeConfig,
    node: &mut ros2_client::Node,
    mut setup: Option<RecorderSetup>,
    event: &mut dyn FnMut(&str),
) -> Result<Wiring, NodeError> {
    let ros = &config.ros;
    let topic = |t: &str| config.resolve(t);
    let track = ros.mode == NodeMode::Track;
    let s = &mut setup;
    // Odometry in both modes: in limit mode the regulator's anti-windup needs to know how
    // fast the robot actually goes.
    let (imu_name, odom_name) = (topic(&ros.topics.imu), topic(&ros.topics.odom));
    let imu = subscribe::<Imu>(node, &imu_name, Qos::Sensor(ros.sensor_reliability, 64))?;
    let odom = subscribe::<Odometry>(node, &odom_name, Qos::Sensor(ros.sensor_reliability, 16))?;
    let mut record = Recording {
        imu: recorded::<Imu>(s, &imu_name)?,
        odom: recorded::<Odometry>(s, &odom_name)?,
        ..Recording::default()
    };
    let goal = if track {
        let name = topic(&ros.topics.goal);
        record.goal = recorded::<PoseStamped>(s, &name)?;
        Some(subscribe::<PoseStamped>(node, &name, Qos::Command)?)
    } else {
        None
    };
    let clock = if ros.use_sim_time {
        // rclcpp's TimeSource subscribes to /clock best effort, keeping the last message.
        let name = topic(&ros.topics.clock);
        record.clock = recorded::<Clock>(s, &name)?;
        Some(subscribe::<Clock>(node, &name, Qos::Sensor(crate::config::Reliability::BestEffort, 1))?)
    } else {
        None
    };
    // Nav2's speed filter publishes reliable and volatile (rclcpp::QoS(10)): a reliable,
    // volatile reader matches it, and a transient-local writer too.
    let limit_in = if !track && !ros.topics.speed_limit_in.is_empty() {
        let name = topic(&ros.topics.speed_limit_in);
        record.limit_in = recorded::<SpeedLimit>(s, &name)?;
        event(&format!("speed limit in {name}: the lower of it and V_max is published"));
        Some(subscribe::<SpeedLimit>(node, &name, Qos::Command)?)
    } else {
        None
    };
    let cmd = if track { Some(command_out(config, node, s)?) } else { None };
    let limit = if track {
        None
    } else {
        Some(out::<SpeedLimit>(node, s, topic(&ros.topics.speed_limit), Qos::Latched)?)
    };
    let status = out::<Status>(node, s, topic(&ros.topics.status), Qos::Command)?;
    let ratio = out::<Float64>(node, s, topic(&ros.topics.ratio), Qos::Command)?;
    let comfort = out::<Float64>(node, s, topic(&ros.topics.comfort), Qos::Command)?;
    let v_max = out::<Float64>(node, s, topic(&ros.topics.v_max), Qos::Command)?;
    let diagnostics = out::<DiagnosticArray>(node, s, topic(&ros.topics.diagnostics), Qos::Command)?;
    let outs = [&status.name, &ratio.name, &v_max.name, &comfort.name, &diagnostics.name].map(String::as_str);
    event(&wired(track, (&imu_name, &odom_name), &cmd, &limit, outs));
    record.recorder = setup.map(RecorderSetup::start).transpose()?;
    Ok(Wiring {
        imu,
        odom,
        goal,
        clock,
        limit_in,
        cmd,
        limit,
        status,
        ratio,
        comfort,
        v_max,
        diagnostics,
        record,
    })
}

/// The command's publisher (`Twist` or `TwistStamped`), its topic, and its recording.
fn command_out(
    config: &NodeConfig,
    node: &mut ros2_client::Node,
    s: &mut Option<RecorderSetup>,
) -> Result<(CmdOut, String, Option<Topic>), NodeError> {
    let ros = &config.ros;
    let name = config.resolve(&ros.topics.cmd_vel);
    // `auto` is resolved from ROS_DISTRO before the node is wired; alone, it is a Twist.
    let (out, rec) = match ros.cmd_type.resolve(None).0 {
        CmdType::Twist | CmdType::Auto => {
            (CmdOut::Twist(advertise::<Twist>(node, &name, Qos::Command)?), recorded::<Twist>(s, &name)?)
        }
        CmdType::TwistStamped => (
            CmdOut::Stamped(advertise::<TwistStamped>(node, &name, Qos::Command)?, ros.cmd_frame_id.clone()),
            recorded::<TwistStamped>(s, &name)?,
        ),
    };
    Ok((out, name, rec))
}

/// What the node is wired to, in one line of its log.
fn wired(
    track: bool,
    (imu_name, odom_name): (&str, &str),
    cmd: &Option<(CmdOut, String, Option<Topic>)>,
    limit: &Option<Out<SpeedLimit>>,
    [status, ratio, v_max, comfort, diagnostics]: [&str; 5],
) -> String {
    format!(
        "{} mode, IMU {imu_name}, odometry {odom_name}, {}; status {status}, {ratio}, {v_max}, {comfort}, {diagnostics}",
        if track { "track" } else { "limit" },
        match (cmd, limit) {
            (Some((_, name, _)), _) => format!("command {name}"),
            (_, Some(l)) => format!("speed limit {}", l.name),
            _ => String::new(),
        },
    )
}

impl Wiring {
    /// Publishes one tick's outputs (and records them).
    pub fn publish(&mut self, p: &Published<'_>) -> Result<(), NodeError> {
        let (out, stamp, wall_ns) = (p.out, p.stamp, p.wall_ns);
        let failed = |topic: &str, e: String| NodeError::Publish { topic: topic.to_owned(), message: e };
        if let (Some((cmd, name, rec)), Some(twist)) = (&self.cmd, out.command) {
            match cmd {
                CmdOut::Twist(p) => {
                    let m = twist_of(&twist);
                    self.record.put(*rec, wall_ns, &m);
                    p.publish(m).map_err(|e| failed(name, e.to_string()))?;
                }
                CmdOut::Stamped(p, frame) => {
                    let m = twist_stamped_of(&twist, stamp, frame.as_str());
                    self.record.put(*rec, wall_ns, &m);
                    p.publish(m).map_err(|e| failed(name, e.to_string()))?;
                }
            }
        }
        if let (Some(l), Some(limit)) = (&self.limit, out.speed_limit_mps) {
            let m = speed_limit_of(limit, stamp);
            self.record.put(l.recorded, wall_ns, &m);
            l.publisher.publish(m).map_err(|e| failed(&l.name, e.to_string()))?;
        }
        // What follows is for people and tools: a message that cannot be sent must not stop
        // the control loop, the command went out.
        let status = status_of(&out.status, out.state, stamp, "", out.warning, &out.felt);
        self.record.put(self.status.recorded, wall_ns, &status);
        let _ = self.status.publisher.publish(status);
        let v_max = Float64 { data: out.status.v_max_mps };
        self.record.put(self.v_max.recorded, wall_ns, &v_max);
        let _ = self.v_max.publisher.publish(v_max);
        if let Some(r) = out.ratio {
            let ratio = Float64 { data: r };
            self.record.put(self.ratio.recorded, wall_ns, &ratio);
            let _ = self.ratio.publisher.publish(ratio);
        }
        if let Some(a) = out.comfort {
            let comfort = Float64 { data: a };
            self.record.put(self.comfort.recorded, wall_ns, &comfort);
            let _ = self.comfort.publisher.publish(comfort);
        }
        Ok(())
    }

    /// Publishes the health report on `/diagnostics`, named as diagnostic_updater names a
    /// task (`node: task`).
    pub fn diagnose(
        &mut self,
        health: &Health,
        node_name: &str,
        hardware_id: &str,
        stamp: Time,
        wall_ns: u64,
    ) {
        let status = DiagnosticStatus {
            level: health.level,
            name: format!("{node_name}: vibration speed limit"),
            message: health.message.clone(),
            hardware_id: hardware_id.to_owned(),
            values: health
                .values
                .iter()
                .map(|(k, v)| KeyValue { key: (*k).to_owned(), value: v.clone() })
                .collect(),
        };
        let array =
            DiagnosticArray { header: Header { stamp, frame_id: String::new() }, status: vec![status] };
        self.record.put(self.diagnostics.recorded, wall_ns, &array);
        let _ = self.diagnostics.publisher.publish(array);
    }
}
