//! `lqri node`: the DDS adapter around [`NodeTask`]. It drains the subscriptions, hands the
//! messages and the time to the task, publishes what the task returns and paces the loop on
//! the injected clock (or on `/clock` with `ros.use_sim_time`). Every decision is the task's.

use std::collections::BTreeMap;
use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};

use lqri_core::DriveState;
use lqri_logs::mcap_out::to_ns;
use lqri_msgs::{Imu, Odometry, PoseStamped};

use crate::bridge::{imu_in, odom_in};
use crate::clock::Clock;
use crate::config::NodeConfig;
use crate::dds::{drain, linger, start_node};
use crate::error::NodeError;
use crate::record::{RecordReport, RecorderSetup};
use crate::sim_time::{ClockSource, SimClock};
use crate::task::{GoalMsg, GoalRefusal, ImuMsg, Inputs, LimitMsg, NodeTask, Notice, OdomMsg};
use crate::wiring::{Published, Wiring, wire};

/// Most messages read from one subscription in one tick.
const MAX_PER_TICK: usize = 1000;
/// `/diagnostics` period on the node's clock, s (diagnostic_updater's default rate).
const DIAGNOSTICS_PERIOD_S: f64 = 1.0;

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

/// Options of a run beyond the configuration.
#[derive(Debug, Clone, Copy, Default)]
pub struct RunOptions<'a> {
    /// Record every message in and out to this new MCAP file.
    pub record: Option<&'a Path>,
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

/// Runs the controller node until `shutdown` is set, then publishes a final zero command
/// (track mode) or the stop limit (limit mode). `wall` is the machine's clock (the node's
/// clock too, unless `ros.use_sim_time`); `event` hears state changes and warnings.
pub fn run(
    config: &NodeConfig,
    domain_id: u16,
    wall: &dyn Clock,
    shutdown: &AtomicBool,
    options: RunOptions<'_>,
    event: &mut dyn FnMut(&str),
) -> Result<NodeReport, NodeError> {
    let task = NodeTask::new(config)?;
    let recorder = match options.record {
        Some(path) => Some(RecorderSetup::create(path, metadata(config))?),
        None => None,
    };
    let (_context, mut node) = start_node(domain_id, &config.ros.namespace, &config.ros.node_name)?;
    event(&format!("lqri node {} on domain {domain_id}", node.fully_qualified_name()));
    let mut wiring = wire(config, &mut node, recorder, event)?;
    match wiring.clock.take() {
        Some(sub) => {
            let sim = SimClock::new(ClockTopic(&sub), shutdown);
            event(&format!("use_sim_time: waiting for {}", config.resolve(&config.ros.topics.clock)));
            if !sim.wait_for_first() {
                let report = NodeReport { last_state: "waiting for /clock".into(), ..NodeReport::default() };
                return finish(task, wiring, report);
            }
            event(&format!("use_sim_time: the clock is at {:.3} s", sim.now_s()));
            spin(config, task, wiring, &sim, wall, shutdown, event)
        }
        None => spin(config, task, wiring, wall, wall, shutdown, event),
    }
}

/// The node's loop on `clock`; `wall` stamps the recording.
fn spin(
    config: &NodeConfig,
    mut task: NodeTask,
    mut wiring: Wiring,
    clock: &dyn Clock,
    wall: &dyn Clock,
    shutdown: &AtomicBool,
    event: &mut dyn FnMut(&str),
) -> Result<NodeReport, NodeError> {
    let mut report = NodeReport::default();
    let (mut imu, mut odom) =
        (Vec::<ImuMsg>::with_capacity(MAX_PER_TICK), Vec::<OdomMsg>::with_capacity(MAX_PER_TICK));
    let mut odom_frame = String::with_capacity(64);
    // The frame of the last goal that came, for a refusal told later (a goal waits for
    // the first odometry).
    let mut goal_frame = String::new();
    let period_s = 1.0 / config.ros.tick_hz;
    let mut next_s = clock.now_s();
    // The first report after a second: rates need time to measure.
    let mut next_diagnostics_s = next_s + DIAGNOSTICS_PERIOD_S;
    let mut last_state;
    loop {
        let stopping = shutdown.load(Ordering::Relaxed);
        imu.clear();
        odom.clear();
        // Wall-clock time only for the recording.
        let wall_ns = if wiring.record.is_on() { to_ns(wall.stamp().seconds()) } else { 0 };
        let rec = &mut wiring.record;
        report.bad_messages += drain(&wiring.imu, MAX_PER_TICK, |m: Imu| {
            imu.push(imu_in(&m));
            rec.imu(wall_ns, &m);
        });
        let mut odom_came = false;
        report.bad_messages += drain(&wiring.odom, MAX_PER_TICK, |m: Odometry| {
            odom.push(odom_in(&m));
            odom_frame.clone_from(&m.header.frame_id);
            odom_came = true;
            rec.odom(wall_ns, &m);
        });
        let mut goal: Option<PoseStamped> = None;
        if let Some(sub) = &wiring.goal {
            report.bad_messages += drain(sub, MAX_PER_TICK, |g: PoseStamped| {
                rec.goal(wall_ns, &g);
                goal = Some(g);
            });
        }
        let mut external_limit = None;
        if let Some(sub) = &wiring.limit_in {
            report.bad_messages += drain(sub, MAX_PER_TICK, |m: lqri_msgs::SpeedLimit| {
                rec.limit_in(wall_ns, &m);
                external_limit = Some(LimitMsg { percentage: m.percentage, speed_limit: m.speed_limit });
            });
        }
        if let Some(g) = &goal {
            goal_frame.clone_from(&g.header.frame_id);
        }
        let now_s = clock.now_s();
        let stamp = clock.stamp();
        wiring.record.clock(wall_ns, stamp);
        let goal_in = goal
            .as_ref()
            .map(|g| GoalMsg { xy: [g.pose.position.x, g.pose.position.y], frame_id: &g.header.frame_id });
        let inputs = Inputs {
            external_limit,
            imu: &imu,
            odom: &odom,
            odom_frame: odom_came.then_some(odom_frame.as_str()),
            goal: goal_in,
            shutdown: stopping,
        };
        let out = task.step(now_s, &inputs);
        wiring.publish(&Published { out: &out, stamp, wall_ns })?;
        // A clock that went back (use_sim_time) must not silence the reports until it
        // catches up.
        if now_s < next_diagnostics_s - DIAGNOSTICS_PERIOD_S {
            next_diagnostics_s = now_s;
        }
        if now_s >= next_diagnostics_s || stopping {
            next_diagnostics_s = now_s + DIAGNOSTICS_PERIOD_S;
            let health = task.health(now_s, report.bad_messages);
            wiring.diagnose(&health, &config.ros.node_name, stamp, wall_ns);
        }
        for notice in out.notices.iter() {
            match notice {
                Notice::GoalRefused(GoalRefusal::ForeignFrame) => event(&format!(
                    "{notice}: the goal is in {goal_frame:?}, the odometry in {:?}",
                    task.odom_frame()
                )),
                _ => event(&notice.to_string()),
            }
        }
        last_state = out.state;
        if stopping {
            break;
        }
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
    report.counts = task.controller().status(DriveState::Arrived).counts;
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
