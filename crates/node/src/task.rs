//! The node's logic as a pure task: the time and the messages that arrived in, what to
//! publish out (the shape of a copper-rs task). Every decision is here: stamp mapping, the
//! watchdog, the rate check, the gravity check, the limit-mode policy and shutdown. The DDS
//! adapter ([`crate::controller_node`]) and the simulator's fault campaign drive this same
//! task, so what is tested without DDS is what drives the robot.

use lqri_core::controller::PoseVerdict;
use lqri_core::{ConfigError, DriveState, LqriController, Pose2, Status, StopReason, Twist2};

pub use crate::notice::{GoalRefusal, Notice, Notices, OutputNotice, describe_gravity};

use crate::config::{NodeConfig, NodeMode};
use crate::graph::{OutputMatch, OutputWatch};
use crate::live::LiveSettings;
use crate::stamps::StampMapper;

/// An IMU message as the task needs it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ImuMsg {
    /// Header stamp on the sender's clock, s (0: not stamped).
    pub stamp_s: f64,
    /// Linear acceleration `[x, y, z]`, m/s².
    pub accel_mps2: [f64; 3],
}

/// An odometry message as the task needs it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OdomMsg {
    /// Header stamp on the sender's clock, s (0: not stamped).
    pub stamp_s: f64,
    /// Pose in the odometry frame.
    pub pose: Pose2,
    /// Forward speed from the twist, m/s.
    pub speed_mps: f64,
}

/// A goal as the task needs it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GoalMsg<'a> {
    /// Position `[x, y]`, m.
    pub xy: [f64; 2],
    /// The frame it is in: it must be the odometry's.
    pub frame_id: &'a str,
}

/// A `nav2_msgs/SpeedLimit` from another source (Nav2's speed filter), for limit mode to
/// combine with its own.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LimitMsg {
    /// `speed_limit` is a percentage of Nav2's base speed (else m/s).
    pub percentage: bool,
    /// The limit; 0 is no limit.
    pub speed_limit: f64,
}

/// What arrived since the last step.
#[derive(Debug, Clone, Copy, Default)]
pub struct Inputs<'a> {
    /// The latest speed limit from another source (limit mode), if one came.
    pub external_limit: Option<LimitMsg>,
    /// IMU messages, in arrival order.
    pub imu: &'a [ImuMsg],
    /// Odometry messages, in arrival order.
    pub odom: &'a [OdomMsg],
    /// The `header.frame_id` of the latest odometry message, if one came.
    pub odom_frame: Option<&'a str>,
    /// The latest goal, if one came.
    pub goal: Option<GoalMsg<'a>>,
    /// The node is shutting down: this is the last step.
    pub shutdown: bool,
    /// The node's clock (simulated time) has stood longer than the watchdog allows, in wall
    /// time: the robot is told to stop (a zero command, the stop limit) as at shutdown.
    pub clock_stalled: bool,
    /// New live settings (a parameter changed), to take from this step on.
    pub live: Option<LiveSettings>,
    /// What DDS discovery says of the subscribers of the output (the command, or the speed
    /// limit).
    pub output: OutputMatch,
}

/// What to publish after a step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Outputs {
    /// Track mode: the command (every step).
    pub command: Option<Twist2>,
    /// Limit mode: a `SpeedLimit` to publish now, m/s, always finite and at least
    /// `ros.stop_limit_mps` (Nav2 reads 0 as no limit).
    pub speed_limit_mps: Option<f64>,
    /// The controller's status.
    pub status: Status,
    /// The state as the status message says it.
    pub state: &'static str,
    /// What the operator should hear of.
    pub notices: Notices,
    /// A finding that stands (empty: none), for the status message.
    pub warning: &'static str,
}

/// The node's decisions, with no I/O and no clock of its own.
#[derive(Debug)]
pub struct NodeTask {
    controller: LqriController,
    /// The configuration the controller was built from, to start over when the clock goes back.
    valid: lqri_core::ValidConfig,
    last_now_s: Option<f64>,
    mode: NodeMode,
    stop_limit_mps: f64,
    /// The highest limit published: just below Nav2's base speed.
    top_limit_mps: f64,
    limit_period_s: f64,
    /// When odometry last arrived (limit mode needs it for the anti-windup), and whether its
    /// absence was told.
    last_odom_s: Option<f64>,
    /// When the controller started (or started over), on the node's clock.
    started_s: Option<f64>,
    odom_missing_told: bool,
    imu_map: StampMapper,
    /// IMU messages with no stamp, laid out at the IMU's period.
    imu_unstamped: crate::stamps::Unstamped,
    odom_map: StampMapper,
    rate: RateCheck,
    last_limit: Option<(f64, f64)>,
    last_state: &'static str,
    gravity_told: bool,
    imu_messages: u64,
    odom_messages: u64,
    steps: u64,
    /// The odometry's frame, as its last message said (empty before the first).
    odom_frame: String,
    goals_refused: u64,
    /// The rate check's finding, kept for the health report.
    rate_mismatch: Option<(f64, f64)>,
    health: crate::health::HealthMemory,
    first_step_s: Option<f64>,
    /// A goal that came before any odometry, with its frame.
    pending_goal: Option<([f64; 2], String)>,
    /// The configuration has a path; and whether the robot has one now.
    configured_path: bool,
    has_path: bool,
    /// A jump of the odometry was told, and no pose has been taken since.
    jump_told: bool,
    /// The last step was on a stalled clock (told when it began).
    stall_told: bool,
    /// Since when there has been nothing to drive (track mode).
    idle_since_s: Option<f64>,
    /// The path was driven to its end (arrived), and no new one came.
    path_done: bool,
    /// The last odometry message's pose, for a frozen driver's.
    last_pose: Option<Pose2>,
    /// Limit mode: the other source's limit, m/s (`None`: it sets none).
    external_mps: Option<f64>,
    /// Nav2's base speed, for a percentage limit, m/s.
    nav2_base_mps: f64,
    /// The live settings in force (a controller started over takes them again).
    live: LiveSettings,
    /// Who takes the output, over time, and the names to tell it with.
    output: OutputWatch,
    output_finding: Option<OutputMatch>,
    output_names: OutputNotice,
}

/// A published limit this far above the last one is published at once, m/s (any fall is).
const LIMIT_CHANGE_MPS: f64 = 0.005;
/// The published limit stays this far below Nav2's base speed, m/s.
const NAV2_MARGIN_MPS: f64 = 0.001;
/// Limit mode without odometry for this long is told, s.
const ODOM_MISSING_S: f64 = 2.0;
/// Track mode's state before any goal, with no path configured.
pub const WAITING_FOR_GOAL: &str = "waiting: no goal";

/// How long the node publishes a zero command once there is nothing to drive (no goal,
/// arrived), s, before it falls quiet: twice the 0.5 s after which twist_mux drops a silent
/// input (Clearpath's `clearpath_control/config/twist_mux.yaml`, `topics.external.timeout`)
/// and `diff_drive_controller` zeroes a stale command (`cmd_vel_timeout`), so both have seen
/// the zero. A zero at 100 Hz forever held twist_mux's input, and anything else on the same
/// topic was interleaved with it.
pub const IDLE_ZERO_S: f64 = 1.0;

/// A frame's name as tf2 compares it: one leading `/` dropped (tf2's `stripSlash`), so
/// `/odom` is `odom`, and `//odom` is not (goals and the odometry's own frame alike).
fn frame_key(frame: &str) -> &str {
    frame.strip_prefix('/').unwrap_or(frame)
}

/// A twist this fast with the pose not moved at all is a frozen odometry driver, m/s.
const FROZEN_POSE_MPS: f64 = 0.05;
/// A step this much earlier than the last one is the clock going back, s.
const CLOCK_BACK_S: f64 = 1e-3;

impl NodeTask {
    /// The task of a node configuration, validated here.
    pub fn new(config: &NodeConfig) -> Result<Self, ConfigError> {
        let valid = config.validate()?;
        let live = LiveSettings::of(config, &valid);
        let output_names = output_names(config);
        Ok(Self {
            controller: LqriController::new(&valid),
            valid,
            last_now_s: None,
            mode: config.ros.mode,
            stop_limit_mps: config.ros.stop_limit_mps,
            top_limit_mps: config.ros.nav2_max_speed_mps - NAV2_MARGIN_MPS,
            last_odom_s: None,
            started_s: None,
            odom_missing_told: false,
            limit_period_s: 1.0 / config.ros.limit_rate_hz,
            imu_map: StampMapper::default(),
            imu_unstamped: crate::stamps::Unstamped::new(config.controller.ratio.fs_hz),
            odom_map: StampMapper::default(),
            rate: RateCheck::new(config.controller.ratio.fs_hz),
            last_limit: None,
            last_state: "",
            gravity_told: false,
            imu_messages: 0,
            odom_messages: 0,
            steps: 0,
            odom_frame: String::new(),
            goals_refused: 0,
            rate_mismatch: None,
            health: crate::health::HealthMemory::default(),
            first_step_s: None,
            pending_goal: None,
            configured_path: !config.controller.tracking.waypoints.is_empty(),
            has_path: !config.controller.tracking.waypoints.is_empty(),
            jump_told: false,
            stall_told: false,
            idle_since_s: None,
            path_done: false,
            last_pose: None,
            external_mps: None,
            nav2_base_mps: config.ros.nav2_max_speed_mps,
            live,
            output: OutputWatch::default(),
            output_finding: None,
            output_names,
        })
    }

    /// The controller inside.
    pub fn controller(&self) -> &LqriController {
        &self.controller
    }

    /// IMU and odometry messages taken, and steps run.
    pub fn message_counts(&self) -> (u64, u64, u64) {
        (self.imu_messages, self.odom_messages, self.steps)
    }

    /// Goals refused (non-finite, out of range, or in a frame not the odometry's).
    pub fn goals_refused(&self) -> u64 {
        self.goals_refused
    }

    /// The odometry's frame as its last message said (empty before the first).
    pub fn odom_frame(&self) -> &str {
        &self.odom_frame
    }

    /// Limit mode: the other source's limit now, m/s (`None`: none).
    pub fn external_limit_mps(&self) -> Option<f64> {
        self.external_mps
    }

    /// One step at `now_s` on the node's clock with what arrived since the last.
    pub fn step(&mut self, now_s: f64, inputs: &Inputs<'_>) -> Outputs {
        self.first_step_s.get_or_insert(now_s);
        if self.started_s.is_none() && now_s.is_finite() {
            self.started_s = Some(now_s);
        }
        let mut notices = Notices::default();
        // Samples and poses stamped before a jump back would look fresh until the clock caught
        // up with them: the robot would drive on a frozen pose. Start over instead.
        if let Some(last) = self.last_now_s
            && now_s < last - CLOCK_BACK_S
        {
            self.start_over(now_s);
            notices.push(Notice::ClockBack(last - now_s));
        }
        if now_s.is_finite() {
            self.last_now_s = Some(now_s);
        }
        self.intake_settings(now_s, inputs, &mut notices);
        self.intake_imu(now_s, inputs.imu);
        self.intake_odom(now_s, inputs.odom, &mut notices);
        if let Some(frame) = inputs.odom_frame {
            self.intake_frame(frame, &mut notices);
        }
        match inputs.goal {
            Some(goal) if self.odom_messages == 0 => {
                // Rare: a goal's frame is kept (allocated) only until odometry comes.
                self.pending_goal = Some((goal.xy, goal.frame_id.to_owned()));
                notices.push(Notice::GoalPending);
            }
            Some(goal) => self.goal(goal, &mut notices),
            None if self.odom_messages > 0 => {
                if let Some((xy, frame)) = self.pending_goal.take() {
                    self.goal(GoalMsg { xy, frame_id: &frame }, &mut notices);
                }
            }
            None => {}
        }
        if let Some((measured_hz, configured_hz)) = self.rate.check() {
            notices.push(Notice::Rate { measured_hz, configured_hz });
        }
        // The diagnostics say the mismatch while it lasts, the last rate told.
        self.rate_mismatch = self.rate.told_hz.map(|m| (m, self.rate.fs_hz));
        if let Some(m) = inputs.external_limit {
            // Nav2's reading: 0 is no limit, a percentage is of the base speed. A limit that
            // is not a finite non-negative number is ignored and told.
            if m.speed_limit.is_finite() && m.speed_limit >= 0.0 {
                self.external_mps = (m.speed_limit > 0.0).then(|| {
                    if m.percentage { m.speed_limit / 100.0 * self.nav2_base_mps } else { m.speed_limit }
                });
            } else {
                notices.push(Notice::BadExternalLimit);
            }
        }
        if inputs.clock_stalled && !self.stall_told {
            notices.push(Notice::ClockStalled);
        }
        self.stall_told = inputs.clock_stalled;
        let hold = inputs.shutdown || inputs.clock_stalled;
        let (command, speed_limit_mps, status, state) = match self.mode {
            NodeMode::Track => {
                let mut cmd = self.controller.tick(now_s);
                if hold {
                    cmd.twist = Twist2::default();
                }
                let state = if cmd.status.state == DriveState::Arrived && !self.has_path {
                    WAITING_FOR_GOAL
                } else {
                    track_state_text(&cmd.status)
                };
                (self.idle_command(now_s, &cmd, inputs.shutdown), None, cmd.status, state)
            }
            NodeMode::Limit => {
                let (status, limit) = self.limit(now_s, hold, &mut notices);
                (None, limit, status, limit_state_text(&status))
            }
        };
        if state != self.last_state {
            notices.push(Notice::State(state));
            self.last_state = state;
        }
        match self.controller.gravity_fault() {
            Some(g) if !self.gravity_told => {
                notices.push(Notice::Gravity(g));
                self.gravity_told = true;
            }
            None => self.gravity_told = false,
            Some(_) => {}
        }
        self.steps += 1;
        Outputs { command, speed_limit_mps, status, state, notices, warning: self.warning() }
    }

    /// The command to publish, if any: nothing once there has been nothing to drive for
    /// [`IDLE_ZERO_S`]. A robot held by a fault mid-path gets zeros for as long as the fault
    /// lasts (it must stay stopped, and its input stay the mux's); so does every shutdown.
    fn idle_command(&mut self, now_s: f64, cmd: &lqri_core::Command, shutdown: bool) -> Option<Twist2> {
        // Arrived stays idle until a new path comes, whatever holds the robot after it.
        self.path_done |= cmd.status.state == DriveState::Arrived;
        let idle = self.path_done || !self.has_path;
        if !idle {
            self.idle_since_s = None;
        } else if self.idle_since_s.is_none_or(|t| now_s < t) {
            self.idle_since_s = Some(now_s);
        }
        let quiet = self.idle_since_s.is_some_and(|t| now_s - t > IDLE_ZERO_S) && !shutdown;
        (!quiet).then_some(cmd.twist)
    }

    /// IMU messages into the controller: stamped ones on the node's clock, unstamped ones laid
    /// out at the IMU's period.
    fn intake_imu(&mut self, now_s: f64, imu: &[ImuMsg]) {
        let unstamped = imu.iter().filter(|m| m.stamp_s == 0.0).count();
        let mut k = 0;
        for m in imu {
            let t = if m.stamp_s != 0.0 {
                self.imu_map.map(m.stamp_s, now_s)
            } else {
                k += 1;
                self.imu_unstamped.time(now_s, k - 1, unstamped)
            };
            self.controller.push_imu(t, m.accel_mps2);
            self.rate.push(t);
            self.imu_messages += 1;
        }
    }

    /// Odometry messages into the controller, on the node's clock. A jump is told once until
    /// a pose is taken again; a reset drops the path, as a change of frame does.
    fn intake_odom(&mut self, now_s: f64, odom: &[OdomMsg], notices: &mut Notices) {
        for m in odom {
            let mut t = self.odom_map.map(m.stamp_s, now_s);
            // A pose repeated bit for bit while its twist says the robot moves is a frozen
            // driver, not a robot: no data (a driver republishing one message with stamp 0
            // drove the robot 4.8 m while its odometry stood at 0.05 m).
            if self.last_pose.is_some_and(|p| p == m.pose) && m.speed_mps.abs() > FROZEN_POSE_MPS {
                t = f64::NAN;
            }
            self.last_pose = Some(m.pose);
            match self.controller.update_pose(t, m.pose) {
                PoseVerdict::Taken(_) => {
                    self.controller.update_speed(t, m.speed_mps);
                    self.jump_told = false;
                }
                PoseVerdict::Jump(m) if !self.jump_told => {
                    notices.push(Notice::PoseJump(m));
                    self.jump_told = true;
                }
                PoseVerdict::Reset => {
                    self.has_path = false;
                    self.jump_told = false;
                    notices.push(Notice::OdometryReset);
                }
                PoseVerdict::Jump(_) | PoseVerdict::Rejected => {}
            }
            self.odom_messages += 1;
            self.last_odom_s = Some(now_s);
        }
    }

    /// The odometry's frame as its latest message says it.
    fn intake_frame(&mut self, frame: &str, notices: &mut Notices) {
        if frame_key(frame) != frame_key(&self.odom_frame) {
            // A path is points in the odometry's frame: in another one (odom → map) it would
            // send the robot wherever the two frames differ. It is dropped, the robot held
            // until a goal in the new frame comes.
            if !self.odom_frame.is_empty() && self.has_path {
                let _ = self.controller.set_waypoints(&[]);
                self.has_path = false;
                notices.push(Notice::FrameChanged);
            }
            // Only when it changes: no allocation on the steady path.
            frame.clone_into(&mut self.odom_frame);
        }
    }

    /// New live settings, and the output's verdict, taken at the start of a step.
    fn intake_settings(&mut self, now_s: f64, inputs: &Inputs<'_>, notices: &mut Notices) {
        if let Some(live) = &inputs.live {
            self.retune(live);
        }
        let (finding, tell) = self.output.step(now_s, inputs.output);
        self.output_finding = finding;
        if let (Some(verdict), true) = (finding, tell) {
            notices.push(Notice::Output(OutputNotice { verdict, ..self.output_names }));
        }
    }

    /// Takes new live settings without starting over: the controller keeps its limit and
    /// goes on with the new set point, gains and limits; limit mode's own settings apply from
    /// this step.
    pub fn retune(&mut self, live: &LiveSettings) {
        self.controller.retune(&live.controller);
        self.live = *live;
        self.top_limit_mps = live.nav2_max_speed_mps - NAV2_MARGIN_MPS;
        self.nav2_base_mps = live.nav2_max_speed_mps;
        self.stop_limit_mps = live.stop_limit_mps;
        self.limit_period_s = 1.0 / live.limit_rate_hz;
    }

    /// The standing finding, for the status message (static text: nothing to allocate).
    fn warning(&self) -> &'static str {
        match self.output_finding {
            Some(OutputMatch::OtherType) => {
                "the output's subscribers take the other command type: nothing drives the robot"
            }
            Some(_) => "nobody subscribes to the output",
            None => "",
        }
    }

    /// A fresh controller, stamp mappers and rate check at `now_s` (a rare event: this
    /// allocates).
    fn start_over(&mut self, now_s: f64) {
        self.controller = LqriController::restarted(&self.valid, &self.live.controller);
        self.imu_map = StampMapper::default();
        self.imu_unstamped = crate::stamps::Unstamped::new(self.rate.fs_hz);
        self.odom_map = StampMapper::default();
        self.last_odom_s = None;
        self.started_s = Some(now_s);
        self.rate = RateCheck::new(self.rate.fs_hz);
        self.odom_missing_told = false;
        self.last_limit = None;
        self.gravity_told = false;
        self.pending_goal = None;
        self.has_path = self.configured_path;
        self.path_done = false;
    }

    /// A goal taken, or refused and counted.
    fn goal(&mut self, goal: GoalMsg<'_>, notices: &mut Notices) {
        match self.take_goal(&goal) {
            Ok(()) => {
                self.has_path = true;
                self.path_done = false;
                notices.push(Notice::Goal(goal.xy));
            }
            Err(why) => {
                self.goals_refused += 1;
                notices.push(Notice::GoalRefused(why));
            }
        }
    }

    /// A goal's frame checked against the odometry's (leading `/` aside, as tf2 ignores it),
    /// then the goal set as the one waypoint.
    fn take_goal(&mut self, goal: &GoalMsg<'_>) -> Result<(), GoalRefusal> {
        let [x, y] = goal.xy;
        if !(x.is_finite() && y.is_finite()) {
            return Err(GoalRefusal::NotFinite);
        }
        if frame_key(goal.frame_id) != frame_key(&self.odom_frame) {
            return Err(GoalRefusal::ForeignFrame);
        }
        self.controller.set_waypoints(&[goal.xy]).map_err(|_| GoalRefusal::OutOfRange)
    }

    /// The node's health since the last call, for `/diagnostics`; `dropped` counts the
    /// messages the adapter could not decode so far.
    pub fn health(&mut self, now_s: f64, dropped: u64) -> crate::health::Health {
        let status = self.controller.status(DriveState::Arrived);
        let counts = crate::health::Counters {
            imu_messages: self.imu_messages,
            odom_messages: self.odom_messages,
            rejected_imu: status.counts.rejected_imu,
            rejected_pose: status.counts.rejected_pose,
            discarded_windows: status.counts.discarded_windows,
            goals_refused: self.goals_refused,
            dropped,
        };
        let odom_missing = self.mode == NodeMode::Limit && self.odom_missing_told;
        let output = self.output_finding.map(|verdict| OutputNotice { verdict, ..self.output_names });
        let findings = crate::health::Findings { rate_mismatch: self.rate_mismatch, odom_missing, output };
        self.health.report(
            now_s,
            self.first_step_s.unwrap_or(now_s),
            &status,
            self.last_state,
            counts,
            findings,
        )
    }

    /// Limit mode's tick: the limit to publish now, if one is due (every fall, a rise of
    /// `LIMIT_CHANGE_MPS`, the period, and at shutdown), never below the stop limit.
    fn limit(&mut self, now_s: f64, shutdown: bool, notices: &mut Notices) -> (Status, Option<f64>) {
        let status = self.controller.limit_tick(now_s);
        let live = status.state == DriveState::Tracking && !shutdown;
        let limit = if live {
            // The lower of the two sources, never under the stop limit (Nav2's 0 is no limit).
            let own = status.v_max_mps.min(self.top_limit_mps);
            self.external_mps.map_or(own, |e| own.min(e)).max(self.stop_limit_mps)
        } else {
            self.stop_limit_mps
        };
        let due = match self.last_limit {
            None => true,
            Some((t, v)) => {
                let age_s = now_s - t;
                limit < v
                    || limit - v >= LIMIT_CHANGE_MPS
                    || age_s >= self.limit_period_s
                    || age_s < 0.0
                    || age_s.is_nan()
            }
        };
        // Since the last odometry, or since the controller (re)started when none came yet: a
        // node on simulated time starts at thousands of seconds, not at 0.
        let since = self.last_odom_s.or(self.started_s).unwrap_or(now_s);
        let odom_age = now_s - since;
        if odom_age > ODOM_MISSING_S && !self.odom_missing_told {
            notices.push(Notice::NoOdometry);
            self.odom_missing_told = true;
        } else if odom_age <= ODOM_MISSING_S {
            self.odom_missing_told = false;
        }
        let publish = (due || shutdown) && limit.is_finite();
        if publish {
            self.last_limit = Some((now_s, limit));
        }
        (status, publish.then_some(limit))
    }
}

/// The output's names, to tell who does not take it: the command and its other type in
/// track mode (a type left to `auto` here is taken as without `ROS_DISTRO`: the adapter
/// resolves it first), the speed limit in limit mode.
fn output_names(config: &NodeConfig) -> OutputNotice {
    match config.ros.mode {
        NodeMode::Track => {
            let ours = config.ros.cmd_type.resolve(None).0;
            let (other, fix) = ours.other();
            OutputNotice {
                verdict: OutputMatch::NoSubscriber,
                field: "ros.topics.cmd_vel",
                ours: ours.message_name(),
                other: Some((other.message_name(), fix)),
            }
        }
        NodeMode::Limit => OutputNotice {
            verdict: OutputMatch::NoSubscriber,
            field: "ros.topics.speed_limit",
            ours: "nav2_msgs/msg/SpeedLimit",
            other: None,
        },
    }
}

/// The state of track mode as the status says it.
pub fn track_state_text(status: &Status) -> &'static str {
    match status.state {
        DriveState::Tracking if status.at_floor => "tracking: at floor",
        state => crate::bridge::state_text(state),
    }
}

/// The state of limit mode as the status says it.
pub fn limit_state_text(status: &Status) -> &'static str {
    match status.state {
        DriveState::Tracking if status.at_floor => "limiting: at floor",
        DriveState::Tracking | DriveState::Arrived => "limiting",
        DriveState::Stopped(StopReason::ImuStale) => "stopped: imu-stale",
        state => crate::bridge::state_text(state),
    }
}

/// Compares the IMU's measured rate with the configured `ratio.fs_hz` over each block of at
/// least 200 samples and 2 s: the ratio's windows count samples, so a wrong rate mislabels
/// frequencies. A mismatch is told when it begins and again when the rate moves by more than
/// 20 % from the one told (a flood of messages is told once, not once a block); a rate back
/// within 5 % clears it, so a later change is told again. (It was checked once, at start.)
#[derive(Debug)]
struct RateCheck {
    fs_hz: f64,
    first: Option<f64>,
    count: u64,
    last: f64,
    /// The mismatched rate last told, while the mismatch lasts.
    told_hz: Option<f64>,
}

impl RateCheck {
    /// Samples and seconds a block needs at least.
    const BLOCK_SAMPLES: u64 = 200;
    const BLOCK_S: f64 = 2.0;

    fn new(fs_hz: f64) -> Self {
        Self { fs_hz, first: None, count: 0, last: 0.0, told_hz: None }
    }

    fn push(&mut self, t: f64) {
        if t.is_finite() {
            self.first.get_or_insert(t);
            self.count += 1;
            self.last = t;
        }
    }

    /// `(measured, configured)` at the end of a block, if they differ by more than 5 % and
    /// that was not told yet.
    fn check(&mut self) -> Option<(f64, f64)> {
        let first = self.first?;
        if self.count < Self::BLOCK_SAMPLES || self.last - first < Self::BLOCK_S {
            return None;
        }
        let measured = (self.count - 1) as f64 / (self.last - first);
        (self.first, self.count) = (None, 0);
        if (measured / self.fs_hz - 1.0).abs() <= 0.05 {
            self.told_hz = None;
            return None;
        }
        if self.told_hz.is_some_and(|told| (measured / told - 1.0).abs() <= 0.2) {
            return None;
        }
        self.told_hz = Some(measured);
        Some((measured, self.fs_hz))
    }
}
