//! The LQR-I controller (paper Fig. 3): the ratio meter feeds the speed regulator, whose limit
//! scales the LQR tracking command.
//!
//! It has no clock: every input carries its time stamp, s, on one monotonic time base, and
//! [`LqriController::tick`] is called at the control rate (100 Hz in the paper). Once built,
//! nothing here allocates.

use crate::comfort::Exposure;
use crate::config::{Gravity, Mode, SignalConfig, ValidConfig};
use crate::error::ConfigError;
use crate::grid::GridMeter;
use crate::measure::{Measure, WindowMeasure};
use crate::model::{DiffDrive, Pose2, Twist2, WheelSpeeds};
use crate::ratio::{MeterCounts, RatioMeter};
use crate::regulator::{MAX_SPEED_MPS, SpeedRegulator, WindowSpeeds, limit_speed};
use crate::schedule::GainSchedule;
use crate::tracking::{WaypointTracker, track};

mod imu;
pub use imu::MAX_DROPPED_IN_ROW;
mod live;
pub mod pose_check;
pub mod progress;
mod status;
mod window_check;

pub use live::LiveConfig;
pub use pose_check::{PoseTrack, PoseVerdict};
pub use progress::NoProgress;
use progress::ProgressWatch;

pub use status::{
    Command, Counts, DriveState, GravityFault, HorizontalAxis, HorizontalGravity, Status, StopReason,
};
pub use window_check::SATURATED_RATIO;
use window_check::WindowMean;

/// The LQR-I controller. Configuration is fixed at construction; the state is the integrator,
/// the current window, the gain in use, the waypoint index and the last command.
#[derive(Debug)]
pub struct LqriController {
    mode: Mode,
    model: DiffDrive,
    signals: Vec<SignalConfig>,
    gravity: Gravity,
    imu_range_mps2: f64,
    /// A sample of the current window read the accelerometer's range (it was clipped).
    window_saturated: bool,
    pose_timeout_s: f64,
    imu_timeout_s: f64,
    /// The timeouts before a live change, for the data that came before it.
    timeouts: live::Before,
    max_accel_mps2: f64,
    max_yaw_accel_radps2: f64,
    /// Longest time step the rate limits allow for, s (two ticks): a stalled caller does not
    /// earn a jump.
    max_step_s: f64,
    schedule: GainSchedule,
    tracker: WaypointTracker,
    /// The ratio meter, fed on the window's time grid.
    grid: GridMeter,
    /// Each window's measure (`r`, or `a_w` of the same samples), as configured.
    measure: WindowMeasure,
    /// Windows in a row that ended without a ratio (see [`StopReason::ImuUnusable`]).
    dropped_in_row: u32,
    regulator: SpeedRegulator,
    poses: PoseTrack,
    progress: ProgressWatch,
    /// The odometry did not follow the commands: the robot holds until a new path.
    no_progress: Option<NoProgress>,
    /// Stamp of the last IMU sample taken into the window, good or not.
    last_imu_stamp_s: Option<f64>,
    /// Stamp of the last IMU sample whose values were all finite (for the watchdog).
    last_good_imu_s: Option<f64>,
    last_ratio: Option<f64>,
    window_z: WindowMean,
    /// Peak measured speed since the last window ended, m/s.
    window_speed: Option<WindowSpeeds>,
    gravity_fault: Option<GravityFault>,
    /// The last window's vertical acceleration was one value repeated.
    frozen: bool,
    /// The limit the command is held to: `V_max` followed at `max_accel_mps2`, m/s.
    limit_mps: f64,
    /// The last command sent, and when.
    last_twist: Twist2,
    last_tick_s: Option<f64>,
    rejected_imu: u64,
    rejected_pose: u64,
}

impl LqriController {
    /// Builds the controller from a validated configuration: nothing in it can fail.
    pub fn new(config: &ValidConfig) -> Self {
        let weights: Vec<f64> = config.imu.signals.iter().map(|s| s.weight).collect();
        let regulator = SpeedRegulator::from_valid(&config.regulator, config.ratio.window_s);
        Self {
            mode: config.mode,
            model: config.model,
            signals: config.imu.signals.clone(),
            gravity: config.imu.gravity,
            imu_range_mps2: config.imu.range_mps2,
            window_saturated: false,
            pose_timeout_s: config.watchdog.pose_timeout_s,
            timeouts: live::Before::default(),
            imu_timeout_s: config.watchdog.imu_timeout_s,
            max_accel_mps2: config.command.max_accel_mps2,
            max_yaw_accel_radps2: config.command.max_yaw_accel_radps2,
            max_step_s: 2.0 * config.lqr.dt_s,
            schedule: GainSchedule::from_valid(config.model, config.weights, &config.lqr, config.k0),
            tracker: WaypointTracker::from_valid(&config.tracking),
            grid: GridMeter::around(RatioMeter::from_valid(&config.ratio, &weights)),
            measure: WindowMeasure::of_config(config),
            dropped_in_row: 0,
            limit_mps: regulator.v_max_mps(),
            regulator,
            poses: PoseTrack::with_track_width(config.model.track_width_m()),
            progress: ProgressWatch::default(),
            no_progress: None,
            last_imu_stamp_s: None,
            last_good_imu_s: None,
            last_ratio: None,
            window_z: WindowMean::default(),
            window_speed: None,
            gravity_fault: None,
            frozen: false,
            last_twist: Twist2::default(),
            last_tick_s: None,
            rejected_imu: 0,
            rejected_pose: 0,
        }
    }

    /// The vehicle model in use.
    pub fn model(&self) -> &DiffDrive {
        &self.model
    }

    /// The ratio meter (its window progress and last spectrum).
    pub fn meter(&self) -> &RatioMeter {
        self.grid.meter()
    }

    /// The measure the regulator reads (`ratio.measure`).
    pub fn measure(&self) -> Measure {
        self.grid.meter().config().measure
    }

    /// The person's exposure since the start over the windows measured, whichever the
    /// measure: VDV (m/s^1.75), MTVV, peak and crest factor of the Wk-weighted vertical signal
    /// (`None` when no signal is on z, and `a_w` is not the measure).
    pub fn exposure(&self) -> Option<&Exposure> {
        self.measure.exposure()
    }

    /// The last window's vertical `a_w` (ISO 2631-1, Wk), or with `ratio.aw_axes =
    /// "vector-sum"` its total over three axes, m/s², whichever the measure; `None` before the
    /// first, and after a window the IMU's checks refused.
    pub fn last_aw_mps2(&self) -> Option<f64> {
        self.measure.last_aw_mps2()
    }

    /// The gain schedule (the gain in use and its linearisation point).
    pub fn schedule(&self) -> &GainSchedule {
        &self.schedule
    }

    /// Replaces the path (a new goal): tracking restarts at its first waypoint, and a hold for
    /// odometry that did not follow ([`StopReason::OdometryStuck`]) ends, its window starting
    /// over. Without a hold the window goes on: a goal that came while the odometry stood
    /// (a goal behind the robot) used to start it over, and the robot drove on blind.
    pub fn set_waypoints(&mut self, waypoints: &[[f64; 2]]) -> Result<(), ConfigError> {
        self.tracker.set_waypoints(waypoints)?;
        if self.no_progress.take().is_some() {
            self.progress.clear();
        }
        Ok(())
    }

    /// What the odometry showed of the commands when it was taken as not following them, while
    /// the robot holds for it ([`StopReason::OdometryStuck`]).
    pub fn no_progress(&self) -> Option<NoProgress> {
        self.no_progress
    }

    /// The robot's measured forward speed, m/s, at `t_s` (odometry's twist): the
    /// regulator's anti-windup needs to know whether the limit is used. A non-finite speed, or
    /// one no ground robot makes (above `regulator::MAX_SPEED_MPS`, the largest `V_lim`), is
    /// ignored.
    pub fn update_speed(&mut self, t_s: f64, speed_mps: f64) {
        if t_s.is_finite() && speed_mps.is_finite() && speed_mps.abs() <= MAX_SPEED_MPS {
            let v = speed_mps.abs();
            self.window_speed = Some(self.window_speed.map_or(WindowSpeeds::steady(v), |w| w.with(v)));
        }
    }

    /// One pose in the odometry frame, stamped `t_s`, judged by [`PoseTrack::intake`]: a pose
    /// rejected (or a jump) is counted, and with only such poses the watchdog stops the robot;
    /// an odometry reset drops the path (its points are in the old odometry). The distance
    /// from the pose kept at least 0.1 s before, over the time between them, is a measured
    /// speed ([`Self::update_speed`]): over one message's step, squeezed stamps made spikes.
    pub fn update_pose(&mut self, t_s: f64, pose: Pose2) -> PoseVerdict {
        let verdict = self.poses.intake(t_s, pose, self.regulator.config().v_lim_mps);
        match verdict {
            PoseVerdict::Taken(Some(speed)) => {
                self.update_speed(t_s, speed);
                self.progress.pose(pose);
            }
            PoseVerdict::Taken(None) => self.progress.pose(pose),
            PoseVerdict::Rejected | PoseVerdict::Jump(_) => self.rejected_pose += 1,
            PoseVerdict::Reset => {
                let _ = self.set_waypoints(&[]);
                self.progress.forget_pose();
                self.progress.pose(pose);
            }
        }
        verdict
    }

    /// Age at `t_s` of the last good IMU sample, s (`None` before the first).
    pub fn imu_age_s(&self, t_s: f64) -> Option<f64> {
        self.last_good_imu_s.map(|t| t_s - t)
    }

    /// Whether the IMU is fresh enough at `t_s` for the watchdog
    /// (`watchdog.imu_timeout_s`).
    pub fn imu_fresh(&self, t_s: f64) -> bool {
        self.last_good_imu_s.is_some_and(|t| t_s - t <= self.timeouts.imu_for(t, self.imu_timeout_s))
    }

    /// Current speed limit `V_max`, m/s, that the command is held to: the regulator's in
    /// closed loop, `V0` in open loop, followed at `command.max_accel_mps2`.
    pub fn v_max_mps(&self) -> f64 {
        self.limit_mps
    }

    /// The regulator's own limit as of its last update, before the rate limit, m/s: what
    /// [`LqriController::v_max_mps`] moves towards at the next ticks.
    pub fn target_limit_mps(&self) -> f64 {
        match self.mode {
            Mode::ClosedLoop => self.regulator.v_max_mps(),
            Mode::OpenLoop => self.regulator.config().v0_mps,
        }
    }

    /// The controller's state without ticking, said as `state`.
    pub fn status(&self, state: DriveState) -> Status {
        Status {
            mode: self.mode,
            state,
            last_ratio: self.last_ratio,
            v_max_mps: self.v_max_mps(),
            at_floor: self.mode == Mode::ClosedLoop && self.regulator.at_floor(),
            waypoint_index: self.tracker.index(),
            counts: self.counts(),
        }
    }

    /// What the controller has counted since it was built: rejected inputs, gaps, windows,
    /// gain updates.
    pub fn counts(&self) -> Counts {
        let MeterCounts { completed_windows, discarded_windows, .. } = self.grid.meter_counts();
        Counts {
            rejected_imu: self.rejected_imu,
            rejected_pose: self.rejected_pose,
            imu_gaps: self.grid.counts().breaks,
            short_windows: self.grid.counts().short_windows,
            completed_windows,
            discarded_windows,
            gain_updates: self.schedule.recomputations(),
        }
    }

    /// One control step at time `t_s`: the wheel command, limited to `V_max` (eq. 7) and in
    /// its rate of change (`command`). A stop is immediate.
    pub fn tick(&mut self, t_s: f64) -> Command {
        let driven_s = match self.last_tick_s {
            Some(last) if t_s.is_finite() => (t_s - last).clamp(0.0, MAX_DRIVEN_STEP_S),
            _ => 0.0,
        };
        let step_s = driven_s.min(self.max_step_s);
        if t_s.is_finite() {
            self.last_tick_s = Some(t_s);
        }
        let target = self.target_limit_mps();
        self.limit_mps = toward(self.limit_mps, target, self.max_accel_mps2, step_s);
        let (twist, wheels, state) = match self.drive(t_s) {
            Ok(Some(w)) => {
                let desired = self.model.twist(w);
                let twist = Twist2 {
                    linear_mps: toward(
                        self.last_twist.linear_mps,
                        desired.linear_mps,
                        self.max_accel_mps2,
                        step_s,
                    ),
                    angular_radps: toward(
                        self.last_twist.angular_radps,
                        desired.angular_radps,
                        self.max_yaw_accel_radps2,
                        step_s,
                    ),
                };
                // Unlimited, the wheels stay as the LQR and eq. 7 made them (bit for bit).
                let wheels = if twist == desired { w } else { self.model.wheels(twist) };
                (twist, wheels, DriveState::Tracking)
            }
            Ok(None) => (Twist2::default(), WheelSpeeds::ZERO, DriveState::Arrived),
            Err(reason) => (Twist2::default(), WheelSpeeds::ZERO, DriveState::Stopped(reason)),
        };
        // The last command was driven over the step just ended, however long (a coarse clock
        // ticking every 0.25 s counted 8 % of the commands when the step was capped).
        if state == DriveState::Tracking
            && let Some(stuck) =
                self.progress.driven(t_s, self.last_twist.linear_mps, self.last_twist.angular_radps, driven_s)
        {
            self.no_progress = Some(stuck);
        }
        self.last_twist = twist;
        Command { wheels, twist, status: self.status(state) }
    }

    /// One step of the limit alone, at time `t_s`, for a robot that tracks its path by other
    /// means (Nav2): `V_max` is followed at its rate limit and the state is `Tracking` while
    /// the IMU is fresh, moving and fits `imu.gravity` (closed loop; the open loop does not
    /// use the IMU), else why not. No pose is needed.
    pub fn limit_tick(&mut self, t_s: f64) -> Status {
        if let Some(last) = self.last_tick_s.filter(|_| t_s.is_finite()) {
            let step_s = (t_s - last).clamp(0.0, self.max_step_s);
            self.limit_mps = toward(self.limit_mps, self.target_limit_mps(), self.max_accel_mps2, step_s);
        }
        if t_s.is_finite() {
            self.last_tick_s = Some(t_s);
        }
        let state = if !t_s.is_finite() {
            DriveState::Stopped(StopReason::BadTime)
        } else if let Some(reason) = self.imu_fault(t_s) {
            DriveState::Stopped(reason)
        } else {
            DriveState::Tracking
        };
        self.status(state)
    }

    /// The limited command, `None` once the path is done, or why the robot must stop.
    fn drive(&mut self, t_s: f64) -> Result<Option<WheelSpeeds>, StopReason> {
        if !t_s.is_finite() {
            return Err(StopReason::BadTime);
        }
        let (pose_t, pose) = self.poses.last().ok_or(StopReason::NoPose)?;
        if t_s - pose_t > self.timeouts.pose_for(pose_t, self.pose_timeout_s) {
            return Err(StopReason::PoseStale);
        }
        if let Some(reason) = self.imu_fault(t_s) {
            return Err(reason);
        }
        if self.no_progress.is_some() {
            return Err(StopReason::OdometryStuck);
        }
        let Some(waypoint) = self.tracker.advance(&pose) else {
            return Ok(None);
        };
        let gain = self.schedule.gain_at(t_s, pose.theta_rad).map_err(|_| StopReason::NumericalFault)?;
        let wheels = limit_speed(track(&gain.k, &pose, waypoint), self.v_max_mps());
        if wheels.left_mps.is_finite() && wheels.right_mps.is_finite() {
            Ok(Some(wheels))
        } else {
            Err(StopReason::NumericalFault)
        }
    }
}

/// The longest step between ticks over which the last command counts as driven, s: the
/// watchdog has stopped the robot by then.
const MAX_DRIVEN_STEP_S: f64 = 0.5;

/// `from` moved towards `to` by at most `rate · step_s` (no limit for an infinite rate).
fn toward(from: f64, to: f64, rate: f64, step_s: f64) -> f64 {
    if rate.is_infinite() {
        return to;
    }
    let max_step = rate * step_s;
    from + (to - from).clamp(-max_step, max_step)
}
