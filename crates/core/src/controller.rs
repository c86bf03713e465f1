//! The LQR-I controller (paper Fig. 3): the ratio meter feeds the speed regulator, whose limit
//! scales the LQR tracking command.
//!
//! It has no clock: every input carries its time stamp, s, on one monotonic time base, and
//! [`LqriController::tick`] is called at the control rate (100 Hz in the paper). Once built,
//! nothing here allocates.

use crate::config::{ControllerConfig, Mode, SignalConfig};
use crate::error::ConfigError;
use crate::model::{DiffDrive, Pose2, Twist2, WheelSpeeds};
use crate::ratio::{MeterCounts, RatioMeter, WindowEnd};
use crate::regulator::{SpeedRegulator, limit_speed};
use crate::schedule::GainSchedule;
use crate::tracking::{WaypointTracker, track};

/// A gap between IMU samples longer than this many sample periods breaks the window.
const IMU_GAP_PERIODS: f64 = 1.5;

/// Why the command is zero.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StopReason {
    /// No good pose has arrived yet.
    NoPose,
    /// The last good pose is older than `watchdog.pose_timeout_s`.
    PoseStale,
    /// No good IMU sample yet, or the last is older than `watchdog.imu_timeout_s`.
    ImuStale,
    /// The tick's time stamp was not finite.
    BadTime,
    /// The gain or the command could not be computed as a finite value.
    NumericalFault,
}

impl StopReason {
    /// A short name for status messages.
    pub fn as_str(self) -> &'static str {
        match self {
            StopReason::NoPose => "no-pose",
            StopReason::PoseStale => "pose-stale",
            StopReason::ImuStale => "imu-stale",
            StopReason::BadTime => "bad-time",
            StopReason::NumericalFault => "numerical-fault",
        }
    }
}

/// What the controller is doing.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DriveState {
    /// Driving to the current waypoint.
    Tracking,
    /// Every waypoint reached (or none given): the command is zero.
    Arrived,
    /// Stopped by the watchdog or a fault: the command is zero.
    Stopped(StopReason),
}

/// Counters since construction.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Counts {
    /// IMU samples rejected: non-finite values or time stamps, or stamps not after the last.
    pub rejected_imu: u64,
    /// Poses rejected: non-finite values or time stamps, or stamps before the last.
    pub rejected_pose: u64,
    /// Gaps in the IMU stream longer than 1.5 sample periods.
    pub imu_gaps: u64,
    /// Windows that produced a ratio.
    pub completed_windows: u64,
    /// Windows discarded because samples were rejected or lost.
    pub discarded_windows: u64,
    /// LQR gains computed.
    pub gain_updates: u64,
}

/// The controller's state as reported with each command.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Status {
    /// Closed or open loop.
    pub mode: Mode,
    /// Tracking, arrived or stopped.
    pub state: DriveState,
    /// Ratio `r` of the last completed window, if any.
    pub last_ratio: Option<f64>,
    /// Current speed limit `V_max`, m/s.
    pub v_max_mps: f64,
    /// Index of the waypoint being tracked.
    pub waypoint_index: usize,
    /// Counters.
    pub counts: Counts,
}

/// One tick's output.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Command {
    /// Wheel speeds `[v_L, v_R]`, m/s.
    pub wheels: WheelSpeeds,
    /// The same command as a twist.
    pub twist: Twist2,
    /// The controller's state after this tick.
    pub status: Status,
}

/// The LQR-I controller. Configuration is fixed at construction; the state is the integrator,
/// the current window, the gain in use and the waypoint index.
#[derive(Debug)]
pub struct LqriController {
    mode: Mode,
    model: DiffDrive,
    signals: Vec<SignalConfig>,
    pose_timeout_s: f64,
    imu_timeout_s: f64,
    imu_gap_s: f64,
    schedule: GainSchedule,
    tracker: WaypointTracker,
    meter: RatioMeter,
    regulator: SpeedRegulator,
    pose: Option<(f64, Pose2)>,
    /// Stamp of the last IMU sample taken into the window, good or not.
    last_imu_stamp_s: Option<f64>,
    /// Stamp of the last IMU sample whose values were all finite (for the watchdog).
    last_good_imu_s: Option<f64>,
    last_ratio: Option<f64>,
    rejected_imu: u64,
    rejected_pose: u64,
    imu_gaps: u64,
}

impl LqriController {
    /// Builds the controller; the configuration is validated first.
    pub fn new(config: &ControllerConfig) -> Result<Self, ConfigError> {
        config.validate()?;
        let model = DiffDrive::new(config.vehicle.track_width_m).map_err(|e| {
            ConfigError::new("vehicle.track_width_m", config.vehicle.track_width_m, e.to_string())
        })?;
        let weights: Vec<f64> = config.imu.signals.iter().map(|s| s.weight).collect();
        Ok(Self {
            mode: config.mode,
            model,
            signals: config.imu.signals.clone(),
            pose_timeout_s: config.watchdog.pose_timeout_s,
            imu_timeout_s: config.watchdog.imu_timeout_s,
            imu_gap_s: IMU_GAP_PERIODS / config.ratio.fs_hz,
            schedule: GainSchedule::new(model, &config.lqr)?,
            tracker: WaypointTracker::new(&config.tracking)?,
            meter: RatioMeter::new(&config.ratio, &weights)?,
            regulator: SpeedRegulator::new(&config.regulator, config.ratio.window_s)?,
            pose: None,
            last_imu_stamp_s: None,
            last_good_imu_s: None,
            last_ratio: None,
            rejected_imu: 0,
            rejected_pose: 0,
            imu_gaps: 0,
        })
    }

    /// The vehicle model in use.
    pub fn model(&self) -> &DiffDrive {
        &self.model
    }

    /// The ratio meter (its window progress and last spectrum).
    pub fn meter(&self) -> &RatioMeter {
        &self.meter
    }

    /// The gain schedule (the gain in use and its linearisation point).
    pub fn schedule(&self) -> &GainSchedule {
        &self.schedule
    }

    /// Replaces the path (a new goal): tracking restarts at its first waypoint.
    pub fn set_waypoints(&mut self, waypoints: &[[f64; 2]]) -> Result<(), ConfigError> {
        self.tracker.set_waypoints(waypoints)
    }

    /// One IMU sample: body-frame linear acceleration `[a_x, a_y, a_z]`, m/s², gravity
    /// included, stamped `t_s`. Returns what became of a window this sample completed.
    ///
    /// A non-finite value is rejected and counted and its window discarded; a stamp that is not
    /// after the previous one is rejected and counted; a gap longer than 1.5 sample periods
    /// drops the partial window (counted) and starts a new one with this sample.
    pub fn push_imu(&mut self, t_s: f64, accel_mps2: [f64; 3]) -> Option<WindowEnd> {
        if !t_s.is_finite() || self.last_imu_stamp_s.is_some_and(|last| t_s <= last) {
            self.rejected_imu += 1;
            return None;
        }
        if self.last_imu_stamp_s.is_some_and(|last| t_s - last > self.imu_gap_s) {
            self.imu_gaps += 1;
            self.meter.restart();
        }
        self.last_imu_stamp_s = Some(t_s);
        let mut values = [0.0; 3];
        for (v, s) in values.iter_mut().zip(&self.signals) {
            *v = accel_mps2[s.axis.index()];
        }
        let values = &values[..self.signals.len()];
        if values.iter().all(|v| v.is_finite()) {
            self.last_good_imu_s = Some(t_s);
        } else {
            self.rejected_imu += 1;
        }
        let end = self.meter.push(values);
        if let Some(WindowEnd::Ratio(r)) = end {
            self.last_ratio = Some(r);
            if self.mode == Mode::ClosedLoop {
                self.regulator.update(r);
            }
        }
        end
    }

    /// One pose in the odometry frame, stamped `t_s`. A non-finite pose or stamp, or one older
    /// than the last, is rejected and counted.
    pub fn update_pose(&mut self, t_s: f64, pose: Pose2) -> bool {
        let stale = self.pose.is_some_and(|(last, _)| t_s < last);
        if !t_s.is_finite() || !pose.is_finite() || stale {
            self.rejected_pose += 1;
            return false;
        }
        self.pose = Some((t_s, pose));
        true
    }

    /// Age at `t_s` of the last good IMU sample, s (`None` before the first).
    pub fn imu_age_s(&self, t_s: f64) -> Option<f64> {
        self.last_good_imu_s.map(|t| t_s - t)
    }

    /// Whether the IMU is fresh enough at `t_s` for the watchdog
    /// (`watchdog.imu_timeout_s`).
    pub fn imu_fresh(&self, t_s: f64) -> bool {
        self.imu_age_s(t_s).is_some_and(|age| age <= self.imu_timeout_s)
    }

    /// Current speed limit `V_max`, m/s: the regulator's in closed loop, `V0` in open loop.
    pub fn v_max_mps(&self) -> f64 {
        match self.mode {
            Mode::ClosedLoop => self.regulator.v_max_mps(),
            Mode::OpenLoop => self.regulator.config().v0_mps,
        }
    }

    /// The controller's state without ticking.
    pub fn status(&self, state: DriveState) -> Status {
        let MeterCounts { completed_windows, discarded_windows, .. } = self.meter.counts();
        Status {
            mode: self.mode,
            state,
            last_ratio: self.last_ratio,
            v_max_mps: self.v_max_mps(),
            waypoint_index: self.tracker.index(),
            counts: Counts {
                rejected_imu: self.rejected_imu,
                rejected_pose: self.rejected_pose,
                imu_gaps: self.imu_gaps,
                completed_windows,
                discarded_windows,
                gain_updates: self.schedule.recomputations(),
            },
        }
    }

    /// One control step at time `t_s`: the wheel command, limited to `V_max` (eq. 7).
    pub fn tick(&mut self, t_s: f64) -> Command {
        let (wheels, state) = match self.drive(t_s) {
            Ok(Some(w)) => (w, DriveState::Tracking),
            Ok(None) => (WheelSpeeds::ZERO, DriveState::Arrived),
            Err(reason) => (WheelSpeeds::ZERO, DriveState::Stopped(reason)),
        };
        Command { wheels, twist: self.model.twist(wheels), status: self.status(state) }
    }

    /// The limited command, `None` once the path is done, or why the robot must stop.
    fn drive(&mut self, t_s: f64) -> Result<Option<WheelSpeeds>, StopReason> {
        if !t_s.is_finite() {
            return Err(StopReason::BadTime);
        }
        let (pose_t, pose) = self.pose.ok_or(StopReason::NoPose)?;
        if t_s - pose_t > self.pose_timeout_s {
            return Err(StopReason::PoseStale);
        }
        if self.mode == Mode::ClosedLoop
            && !self.last_good_imu_s.is_some_and(|t| t_s - t <= self.imu_timeout_s)
        {
            return Err(StopReason::ImuStale);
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
