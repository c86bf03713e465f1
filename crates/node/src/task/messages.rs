//! What a step takes and gives: the messages as the task needs them.

use lqri_core::{Pose2, Status, Twist2};

use crate::graph::OutputMatch;
use crate::live::LiveSettings;
use crate::notice::Notices;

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
/// combine with its own: the message's `percentage` flag says which of the two its
/// `speed_limit` is. In either, 0 is Nav2's "no limit".
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum LimitMsg {
    /// An absolute limit, m/s.
    Absolute(f64),
    /// A percentage of Nav2's base speed, %.
    Percentage(f64),
}

impl LimitMsg {
    /// From the message's fields.
    pub fn from_fields(percentage: bool, speed_limit: f64) -> Self {
        if percentage { Self::Percentage(speed_limit) } else { Self::Absolute(speed_limit) }
    }

    /// What the number says: `Some(None)` for no limit (0), `Some(Some(m/s))` for a limit,
    /// and `None` for a value Nav2 could not mean (negative, NaN, infinite).
    pub fn speed_mps(self, nav2_base_mps: f64) -> Option<Option<f64>> {
        let (value, mps) = match self {
            Self::Absolute(mps) => (mps, mps),
            Self::Percentage(percent) => (percent, percent / 100.0 * nav2_base_mps),
        };
        (value.is_finite() && value >= 0.0).then(|| (value > 0.0).then_some(mps))
    }
}

/// What arrived since the last step.
#[derive(Debug, Clone, Copy, Default)]
pub struct Inputs<'a> {
    /// The latest speed limit from another source (limit mode), if one came.
    pub external_limit: Option<LimitMsg>,
    /// IMU messages, in arrival order.
    pub imu: &'a [ImuMsg],
    /// How many of the IMU messages say they have no linear acceleration (covariance −1):
    /// their values are NaN, rejected; this tells why.
    pub imu_unprovided: usize,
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
    /// The measure of a window completed this step, for `lqri/ratio`.
    pub ratio: Option<f64>,
    /// The same window's vertical `a_w` (ISO 2631-1, Wk), m/s², for `lqri/comfort`.
    pub comfort: Option<f64>,
    /// What a person on board feels so far, for the status message.
    pub felt: Felt,
}

/// What a person on board feels so far, whichever the measure: the last window's vertical
/// `a_w` and the dose since the start (ISO 2631-1 §6.3.2), and which measure the regulator
/// reads (the status message's `ratio` is `r` only when it is the measure).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Felt {
    /// The regulator's window measure.
    pub measure: lqri_core::Measure,
    /// The last window's vertical `a_w`, m/s² (`None` before the first, or with no signal on z).
    pub aw_mps2: Option<f64>,
    /// VDV since the start, m/s^1.75 (0 before the first window).
    pub vdv_ms175: f64,
}
