//! `lqri node`: the DDS adapter around [`NodeTask`]. It drains the subscriptions, hands the
//! messages, the time, the live settings and the output's verdict to the task, publishes what
//! the task returns and paces the loop on the injected clock (or on `/clock` with
//! `ros.use_sim_time`). Every decision is the task's; the log, the parameter services and the
//! discovery check run on threads of their own ([`crate::log`], [`crate::side`]).

use std::collections::BTreeMap;
use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

use ros2_client::NodeOptions;

use lqri_core::DriveState;
use lqri_files::to_ns;
use lqri_msgs::{Imu, Odometry, PoseStamped};

use crate::bridge::{imu_in, odom_in};
use crate::clock::Clock;
use crate::config::NodeConfig;
use crate::dds::{drain, linger, start_node_with};
use crate::error::{NodeError, SetupError};
use crate::log::{Level, Log, Say, Sink, Writer};
use crate::parameters::services::ParamServices;
use crate::record::{RecordReport, RecorderSetup};
use crate::side::Side;
use crate::sim_time::{ClockSource, SimClock};
use crate::task::{GoalMsg, ImuMsg, Inputs, LimitMsg, NodeTask, OdomMsg};
use crate::wiring::{Published, Wiring, wire};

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
    /// Goals refused.
    pub goals_refused: u64,
    /// The state at the end.
    pub last_state: String,
    /// The controller's counters at the end.
    pub counts: lqri_core::controller::Counts,
    /// The recording, with `--record`.
    pub record: Option<RecordReport>,
}

/// How the node logs: at which level and above, and to which of stderr and `/rosout`
/// (`--ros-args --log-level LEVEL --disable-stdout-logs --disable-rosout-logs`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct LogSettings {
    /// The lowest level written.
    pub level: Level,
    /// Lines on stderr.
    pub stdout: bool,
    /// Lines on `/rosout`.
    pub rosout: bool,
}

impl Default for LogSettings {
    fn default() -> Self {
        Self { level: Level::Info, stdout: true, rosout: true }
    }
}

/// Options of a run beyond the configuration.
#[derive(Debug, Clone, Copy, Default)]
pub struct RunOptions<'a> {
    /// Record every message in and out to this new MCAP file.
    pub record: Option<&'a Path>,
    /// The log.
    pub log: LogSettings,
    /// Stop, as on SIGINT, once the path is driven to its end (track mode).
    pub exit_on_arrival: bool,
}

/// `/clock` from its subscription: the newest message waiting.
struct ClockTopic<'a>(&'a ros2_client::Subscription<lqri_msgs::Clock>);

impl ClockSource for ClockTopic<'_> {
    fn latest(&self) -> Option<lqri_msgs::Time> {
        let mut latest = None;
        drain(self.0, MAX_PER_TICK, |c: lqri_msgs::Clock| latest = Some(c.clock));
        latest
    }
}

/// The node's time as the stamp of a log line or an event, ns since the epoch.
fn ns_of(t: lqri_msgs::Time) -> i64 {
    i64::from(t.sec) * 1_000_000_000 + i64::from(t.nanosec)
}

/// The node's log on stderr (prefixed `lqri node`) and `/rosout`, as `settings` says.
fn start_log(
    settings: LogSettings,
    node: &ros2_client::Node,
    name: &str,
) -> Result<(Log, Writer), NodeError> {
    let mut sinks: Vec<Box<dyn Sink>> = Vec::new();
    if settings.stdout {
        sinks.push(Box::new(crate::log_sinks::Stderr { prefix: "lqri node".into() }));
    }
    if settings.rosout {
        let logger = crate::log::logger_name(node.namespace(), name);
        sinks.push(Box::new(crate::log_sinks::Rosout { handle: node.logging_handle(), logger }));
    }
    Log::start(settings.level, sinks).map_err(SetupError::thread("log"))
}

/// Runs the controller node until `shutdown` is set, then publishes a final zero command
/// (track mode) or the stop limit (limit mode). `wall` is the machine's clock (the node's
/// clock too, unless `ros.use_sim_time`). `ros.cmd_type = "auto"` is resolved here, from
/// `ROS_DISTRO`.
pub fn run(
    config: &NodeConfig,
    domain_id: u16,
    wall: &dyn Clock,
    shutdown: &AtomicBool,
    options: RunOptions<'_>,
) -> Result<NodeReport, NodeError> {
    let mut config = config.clone();
    let (cmd_type, why) = config.ros.cmd_type.resolve(std::env::var("ROS_DISTRO").ok().as_deref());
    config.ros.cmd_type = cmd_type;
    let task = NodeTask::new(&config)?;
    let exit_on_arrival = options.exit_on_arrival;
    let recorder = match options.record {
        Some(path) => Some(RecorderSetup::create(path, metadata(&config))?),
        None => None,
    };
    let node_options = NodeOptions::new().enable_rosout(options.log.rosout).start_parameter_services(false);
    let (context, mut node) =
        start_node_with(domain_id, &config.ros.namespace, &config.ros.node_name, node_options)?;
    let (log, writer) = start_log(options.log, &node, &config.ros.node_name)?;
    let now = || ns_of(wall.stamp());
    log.text(Level::Info, now(), format!("lqri node {} on domain {domain_id}", node.fully_qualified_name()));
    if config.ros.mode == crate::config::NodeMode::Track {
        log.text(Level::Info, now(), format!("command type {} ({why})", cmd_type.message_name()));
    }
    let recorder = recorder.map(|r| r.telling(log.clone()));
    let mut wiring = wire(&config, &mut node, recorder, &mut |e| log.text(Level::Info, now(), e))?;
    let services = ParamServices::create(
        &mut node,
        &context.get_parameter_events_topic(),
        context.domain_participant(),
    )?;
    let side = Side::start(&config, services, context.domain_participant(), log.clone())?;
    let result = match wiring.clock.take() {
        Some(sub) => {
            let w = &config.controller.watchdog;
            let sim = SimClock::new(ClockTopic(&sub), shutdown, w.imu_timeout_s.min(w.pose_timeout_s));
            log.text(
                Level::Info,
                now(),
                format!("use_sim_time: waiting for {}", config.resolve(&config.ros.topics.clock)),
            );
            if sim.wait_for_first() {
                log.text(Level::Info, now(), format!("use_sim_time: the clock is at {:.3} s", sim.now_s()));
                spin(
                    &config,
                    task,
                    wiring,
                    Loop { clock: &sim, wall, shutdown, log: &log, side: &side, exit_on_arrival },
                )
            } else {
                let report =
                    NodeReport { last_state: crate::task::WAITING_FOR_CLOCK.into(), ..NodeReport::default() };
                finish(task, wiring, report)
            }
        }
        None => spin(
            &config,
            task,
            wiring,
            Loop { clock: wall, wall, shutdown, log: &log, side: &side, exit_on_arrival },
        ),
    };
    side.stop();
    // A recording that stopped early was told when it did, and the report says it again.
    if let Ok(Some(r)) = result.as_ref().map(|r| r.record.as_ref())
        && r.error.is_none()
    {
        log.text(Level::Info, now(), format!("wrote {}", r.file));
    }
    drop(log);
    // A stderr nobody reads must not keep the node from exiting.
    writer.close(Duration::from_secs(1));
    result
}

/// What the loop runs on: its clock, the wall clock for the recording, the shutdown flag, the
/// log and the side thread.
struct Loop<'a> {
    clock: &'a dyn Clock,
    wall: &'a dyn Clock,
    shutdown: &'a AtomicBool,
    log: &'a Log,
    side: &'a Side,
    /// Stop once the path is driven to its end.
    exit_on_arrival: bool,
}

/// One tick's messages, drained from the subscriptions into buffers made once.
struct Drained {
    imu: Vec<ImuMsg>,
    imu_unprovided: usize,
    odom: Vec<OdomMsg>,
    odom_frame: String,
    odom_came: bool,
    goal: Option<PoseStamped>,
    external_limit: Option<LimitMsg>,
}

impl Drained {
    fn new() -> Self {
        Self {
            imu: Vec::with_capacity(MAX_PER_TICK),
            imu_unprovided: 0,
            odom: Vec::with_capacity(MAX_PER_TICK),
            odom_frame: String::with_capacity(64),
            odom_came: false,
            goal: None,
            external_limit: None,
        }
    }

    /// What came since the last tick, recorded as it is read; returns how many messages could
    /// not be decoded.
    fn read(&mut self, wiring: &mut Wiring, wall_ns: u64) -> u64 {
        self.imu.clear();
        self.odom.clear();
        (self.imu_unprovided, self.odom_came, self.goal, self.external_limit) = (0, false, None, None);
        let rec = &mut wiring.record;
        let mut bad = drain(&wiring.imu, MAX_PER_TICK, |m: Imu| {
            self.imu_unprovided += usize::from(crate::bridge::no_acceleration(&m));
            self.imu.push(imu_in(&m));
            rec.imu(wall_ns, &m);
        });
        bad += drain(&wiring.odom, MAX_PER_TICK, |m: Odometry| {
            self.odom.push(odom_in(&m));
            self.odom_frame.clone_from(&m.header.frame_id);
            self.odom_came = true;
            rec.odom(wall_ns, &m);
        });
        if let Some(sub) = &wiring.goal {
            bad += drain(sub, MAX_PER_TICK, |g: PoseStamped| {
                rec.goal(wall_ns, &g);
                self.goal = Some(g);
            });
        }
        if let Some(sub) = &wiring.limit_in {
            bad += drain(sub, MAX_PER_TICK, |m: lqri_msgs::SpeedLimit| {
                rec.limit_in(wall_ns, &m);
                self.external_limit = Some(LimitMsg::from_fields(m.percentage, m.speed_limit));
            });
        }
        bad
    }

    /// The task's inputs: these messages, and what the loop knows of the clock and the side.
    fn inputs(&self, stopping: bool, clock_stalled: bool, side: &Side) -> Inputs<'_> {
        let goal = self
            .goal
            .as_ref()
            .map(|g| GoalMsg { xy: [g.pose.position.x, g.pose.position.y], frame_id: &g.header.frame_id });
        Inputs {
            external_limit: self.external_limit,
            imu: &self.imu,
            imu_unprovided: self.imu_unprovided,
            odom: &self.odom,
            odom_frame: self.odom_came.then_some(self.odom_frame.as_str()),
            goal,
            shutdown: stopping,
            clock_stalled,
            live: side.live(),
            output: side.output(),
        }
    }
}

/// The control loop: every tick, what came is read, the task steps, its outputs go out.
fn spin(
    config: &NodeConfig,
    mut task: NodeTask,
    mut wiring: Wiring,
    lp: Loop<'_>,
) -> Result<NodeReport, NodeError> {
    let (clock, wall, shutdown, log) = (lp.clock, lp.wall, lp.shutdown, lp.log);
    let mut report = NodeReport::default();
    let mut drained = Drained::new();
    let period_s = 1.0 / config.ros.tick_hz;
    let mut next_s = clock.now_s();
    let mut last_state;
    let mut arrived = false;
    loop {
        // The step after arrival, with --exit-on-arrival, is the last, as on SIGINT.
        let stopping = shutdown.load(Ordering::Relaxed) || arrived;
        // Wall-clock time only for the recording.
        let wall_ns = if wiring.record.is_on() { to_ns(wall.stamp().seconds()) } else { 0 };
        report.bad_messages += drained.read(&mut wiring, wall_ns);
        let now_s = clock.now_s();
        let stamp = clock.stamp();
        let stamp_ns = ns_of(stamp);
        lp.side.set_clock_ns(stamp_ns);
        wiring.record.clock(wall_ns, stamp);
        let out = task.step(now_s, &drained.inputs(stopping, clock.stalled(), lp.side));
        wiring.publish(&Published { out: &out, stamp, wall_ns })?;
        if let Some(health) = task.diagnostics(now_s, stopping, report.bad_messages) {
            wiring.diagnose(&health, &config.ros.node_name, config.hardware_id(), stamp, wall_ns);
        }
        for notice in out.notices.iter() {
            let level = crate::log::level_of(notice);
            match task.notice_text(notice) {
                // Rare, and with names in it: a text.
                Some(text) => log.text(level, stamp_ns, text),
                None => log.say(level, stamp_ns, Say::Notice(*notice)),
            }
        }
        last_state = out.state;
        if stopping {
            break;
        }
        arrived = lp.exit_on_arrival && out.state == crate::task::state_text(DriveState::Arrived);
        next_s = clock.sleep_until(next_s + period_s, period_s);
    }
    report.last_state = last_state.to_owned();
    finish(task, wiring, report)
}

fn finish(task: NodeTask, wiring: Wiring, mut report: NodeReport) -> Result<NodeReport, NodeError> {
    linger();
    let (imu_messages, odom_messages, ticks) = task.message_counts();
    report.imu_messages = imu_messages;
    report.odom_messages = odom_messages;
    report.ticks = ticks;
    report.goals_refused = task.goals_refused();
    report.counts = task.controller().counts();
    report.record = wiring.record.finish()?;
    Ok(report)
}

/// The recording's metadata record: what wrote it and how it was configured.
fn metadata(config: &NodeConfig) -> BTreeMap<String, String> {
    BTreeMap::from([
        ("version".to_owned(), env!("CARGO_PKG_VERSION").to_owned()),
        ("command".to_owned(), "lqri node".to_owned()),
        ("configuration".to_owned(), toml::to_string(config).unwrap_or_default()),
    ])
}
