//! The node's logic as a pure task: the time and the messages that arrived in, what to
//! publish out (the shape of a copper-rs task). Every decision is here: stamp mapping, the
//! watchdog, the rate check, the gravity check, the limit-mode policy and shutdown. The DDS
//! adapter ([`crate::controller_node`]) and the simulator's fault campaign drive this same
//! task, so what is tested without DDS is what drives the robot.

use lqri_core::{ConfigError, DriveState, LqriController, Pose2, Status, Twist2};

pub use crate::notice::{GoalRefusal, Notice, Notices, OutputNotice, describe_gravity};

use crate::config::{NodeConfig, NodeMode};
use crate::graph::{OutputMatch, OutputWatch};
use crate::live::LiveSettings;
use crate::stamps::StampMapper;

mod intake;
mod limit;
mod messages;
mod rate;
mod report;
mod states;

pub use messages::{Felt, GoalMsg, ImuMsg, Inputs, LimitMsg, OdomMsg, Outputs};
use rate::RateCheck;
pub use states::{WAITING_FOR_CLOCK, WAITING_FOR_GOAL, limit_state_text, state_text, track_state_text};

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
    /// IMU messages without a linear acceleration were told (until one with it comes).
    unprovided_told: bool,
    /// The odometry's not following the commands was told.
    stuck_told: bool,
    imu_messages: u64,
    odom_messages: u64,
    steps: u64,
    /// The odometry's frame, as its last message said (empty before the first).
    odom_frame: String,
    goals_refused: u64,
    /// The frame of the last goal refused for being in another frame than the odometry's.
    refused_frame: String,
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
    /// When `/diagnostics` is next due (`None` before the first step).
    next_diagnostics_s: Option<f64>,
    /// Completed windows when `lqri/ratio` was last given.
    windows_published: u64,
}

/// The published limit stays this far below Nav2's base speed, m/s.
const NAV2_MARGIN_MPS: f64 = 0.001;

/// How long the node publishes a zero command once there is nothing to drive (no goal,
/// arrived), s, before it falls quiet: twice the 0.5 s after which twist_mux drops a silent
/// input (Clearpath's `clearpath_control/config/twist_mux.yaml`, `topics.external.timeout`)
/// and `diff_drive_controller` zeroes a stale command (`cmd_vel_timeout`), so both have seen
/// the zero. A zero at 100 Hz forever held twist_mux's input, and anything else on the same
/// topic was interleaved with it.
pub const IDLE_ZERO_S: f64 = 1.0;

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
            rate: RateCheck::new(config.controller.ratio.fs_hz, config.controller.watchdog.imu_timeout_s),
            last_limit: None,
            last_state: "",
            gravity_told: false,
            unprovided_told: false,
            stuck_told: false,
            imu_messages: 0,
            odom_messages: 0,
            steps: 0,
            odom_frame: String::new(),
            goals_refused: 0,
            refused_frame: String::new(),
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
            next_diagnostics_s: None,
            windows_published: 0,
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

    /// What the log says of `notice` when its fixed text is not enough: a goal refused for
    /// its frame names both frames. `None`: the notice's own text says it.
    pub fn notice_text(&self, notice: &Notice) -> Option<String> {
        match notice {
            Notice::GoalRefused(GoalRefusal::ForeignFrame) => Some(format!(
                "{notice}: the goal is in {:?}, the odometry in {:?}",
                self.refused_frame, self.odom_frame
            )),
            _ => None,
        }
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
        self.tell_unprovided(inputs, &mut notices);
        self.intake_odom(now_s, inputs.odom, &mut notices);
        if let Some(frame) = inputs.odom_frame {
            self.intake_frame(frame, &mut notices);
        }
        self.intake_goal(inputs.goal, &mut notices);
        if let Some((measured_hz, configured_hz)) = self.rate.check() {
            notices.push(Notice::Rate { measured_hz, configured_hz });
        }
        // The diagnostics say the mismatch while it lasts, the last rate told.
        self.rate_mismatch = self.rate.told_hz.map(|m| (m, self.rate.fs_hz));
        self.intake_external_limit(inputs, &mut notices);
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
        self.tell_faults(&mut notices);
        self.steps += 1;
        let ratio = self.new_ratio(&status);
        // The same window's vertical a_w, whichever measure the regulator reads.
        let comfort = ratio.and(self.controller.last_aw_mps2());
        let felt = Felt {
            measure: self.controller.measure(),
            aw_mps2: self.controller.last_aw_mps2(),
            vdv_ms175: self.controller.exposure().map_or(0.0, |e| e.vdv()),
        };
        let warning = self.warning();
        Outputs { command, speed_limit_mps, status, state, notices, warning, ratio, comfort, felt }
    }

    /// The ratio of a window completed since the last one given, for `lqri/ratio` (a
    /// controller started over counts its windows from 0 again).
    fn new_ratio(&mut self, status: &Status) -> Option<f64> {
        let windows = status.counts.completed_windows;
        let ratio = status.last_ratio.filter(|_| windows != self.windows_published && windows > 0)?;
        self.windows_published = windows;
        Some(ratio)
    }

    /// IMU messages without an acceleration: told when they begin, and again after messages
    /// with one came between.
    fn tell_unprovided(&mut self, inputs: &Inputs<'_>, notices: &mut Notices) {
        if inputs.imu_unprovided > 0 {
            if !self.unprovided_told {
                notices.push(Notice::ImuUnprovided);
            }
            self.unprovided_told = true;
        } else if !inputs.imu.is_empty() {
            self.unprovided_told = false;
        }
    }

    /// The controller's standing faults, each told once when it begins.
    fn tell_faults(&mut self, notices: &mut Notices) {
        let gravity = self.controller.gravity_fault().map(Notice::Gravity);
        tell_once(gravity, &mut self.gravity_told, notices);
        let stuck = self.controller.no_progress().map(Notice::NoProgress);
        tell_once(stuck, &mut self.stuck_told, notices);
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
        self.rate = RateCheck::new(self.rate.fs_hz, self.rate.silence_s);
        self.odom_missing_told = false;
        self.last_limit = None;
        self.gravity_told = false;
        self.pending_goal = None;
        self.has_path = self.configured_path;
        self.path_done = false;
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

/// `notice` of a standing fault, told when it begins (`told` keeps whether it was), cleared
/// when the fault ends.
fn tell_once(notice: Option<Notice>, told: &mut bool, notices: &mut Notices) {
    match notice {
        Some(n) if !*told => {
            notices.push(n);
            *told = true;
        }
        None => *told = false,
        Some(_) => {}
    }
}
