//! What the controller reports: its command, its state and why it stopped, its counts.

use crate::config::{Gravity, Mode};
use crate::model::{Twist2, WheelSpeeds};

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
    /// The last window's mean vertical acceleration contradicts `imu.gravity` (see
    /// [`LqriController::gravity_fault`]): the ratio would be meaningless.
    ImuGravity,
    /// The last window's vertical acceleration repeated one value bit for bit for half the
    /// window or more: a real accelerometer always has noise, so the IMU is stuck (its driver
    /// republishing one reading).
    ImuFrozen,
    /// Over [`progress::PROGRESS_WINDOW_S`](super::progress::PROGRESS_WINDOW_S) of driving,
    /// the poses showed less than a quarter of the distance commanded (a driver republishing
    /// one pose, or two in turn): held until a new path (see
    /// [`LqriController::no_progress`](super::LqriController::no_progress)).
    OdometryStuck,
    /// [`MAX_DROPPED_IN_ROW`](super::MAX_DROPPED_IN_ROW) windows in a row ended without
    /// a ratio (bad samples, gaps, too few samples): the regulator is blind. Lasts until a
    /// window gives a ratio.
    ImuUnusable,
}

impl StopReason {
    /// Every reason, for whatever must name or list them all.
    pub const ALL: [StopReason; 9] = [
        StopReason::NoPose,
        StopReason::PoseStale,
        StopReason::ImuStale,
        StopReason::BadTime,
        StopReason::NumericalFault,
        StopReason::ImuGravity,
        StopReason::ImuFrozen,
        StopReason::OdometryStuck,
        StopReason::ImuUnusable,
    ];

    /// A short name for status messages.
    pub fn as_str(self) -> &'static str {
        match self {
            StopReason::NoPose => "no-pose",
            StopReason::PoseStale => "pose-stale",
            StopReason::ImuStale => "imu-stale",
            StopReason::BadTime => "bad-time",
            StopReason::NumericalFault => "numerical-fault",
            StopReason::ImuGravity => "imu-gravity",
            StopReason::ImuFrozen => "imu-frozen",
            StopReason::OdometryStuck => "odometry-stuck",
            StopReason::ImuUnusable => "imu-unusable",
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
    /// Gaps in the IMU stream longer than the window's grid bridges
    /// ([`grid::longest_gap_s`](crate::grid::longest_gap_s): 0.1 s for 1 s windows).
    pub imu_gaps: u64,
    /// Windows dropped for missing more than a tenth of their samples
    /// ([`grid::MISSING_SHARE`](crate::grid::MISSING_SHARE)).
    pub short_windows: u64,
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
    /// Current speed limit `V_max`, m/s (rate-limited by `command.max_accel_mps2`).
    pub v_max_mps: f64,
    /// The regulator sits at its floor `regulator.v_min_mps`: the ground is rougher than
    /// `r0` even there.
    pub at_floor: bool,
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

/// A window whose mean acceleration contradicts `imu.gravity`, or puts gravity on x or y.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GravityFault {
    /// The mean z acceleration as the driver published it, m/s²: the window's, or with
    /// [`Self::horizontal`] that of the part (the window or a half of it) gravity was found in.
    pub mean_z_mps2: f64,
    /// The setting in force.
    pub setting: Gravity,
    /// The setting the data fit, if either does (`None`: the z axis does not point up, or
    /// the unit is not m/s²).
    pub fits: Option<Gravity>,
    /// Gravity found on x or y instead (in the window, or in either half of it): the IMU's z
    /// axis is not the vertical, whichever the setting.
    pub horizontal: Option<HorizontalGravity>,
}

/// A horizontal axis of the IMU.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum HorizontalAxis {
    /// Forward.
    X,
    /// Left.
    Y,
}

impl HorizontalAxis {
    /// Its name: `x` or `y`.
    pub fn as_str(self) -> &'static str {
        match self {
            HorizontalAxis::X => "x",
            HorizontalAxis::Y => "y",
        }
    }
}

/// Gravity on a horizontal axis of the IMU.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HorizontalGravity {
    /// The axis.
    pub axis: HorizontalAxis,
    /// Its mean acceleration, m/s², as published.
    pub mean_mps2: f64,
}

#[cfg(test)]
mod tests {
    use super::StopReason;

    #[test]
    fn all_lists_every_reason_once() {
        // The match fails to compile when a reason is added, until it is numbered here.
        let index = |r: StopReason| match r {
            StopReason::NoPose => 0,
            StopReason::PoseStale => 1,
            StopReason::ImuStale => 2,
            StopReason::BadTime => 3,
            StopReason::NumericalFault => 4,
            StopReason::ImuGravity => 5,
            StopReason::ImuFrozen => 6,
            StopReason::OdometryStuck => 7,
            StopReason::ImuUnusable => 8,
        };
        assert_eq!(StopReason::ALL.map(index), [0, 1, 2, 3, 4, 5, 6, 7, 8]);
    }
}
