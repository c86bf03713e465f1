//! The message structs, fields in ROS 2 IDL order (CDR has no field names: order is layout).
//! They mirror the message definitions one for one; their likeness to each other (and to the
//! Python peer's in `scripts/dds_peer.py`) is the messages', not logic written twice.

use serde::{Deserialize, Serialize};
use serde_big_array::BigArray;

/// `builtin_interfaces/msg/Time`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct Time {
    /// Seconds.
    pub sec: i32,
    /// Nanoseconds within the second, `0..1e9`.
    pub nanosec: u32,
}

impl Time {
    /// The stamp of `t_s` seconds (floored to the nanosecond; negative times saturate at 0,
    /// times past 2038 at `i32::MAX`).
    pub fn from_seconds(t_s: f64) -> Self {
        if !(t_s.is_finite() && t_s > 0.0) {
            return Self::default();
        }
        let whole = t_s.floor();
        if whole >= f64::from(i32::MAX) {
            return Self { sec: i32::MAX, nanosec: 999_999_999 };
        }
        let nanosec = (((t_s - whole) * 1e9) as u32).min(999_999_999);
        Self { sec: whole as i32, nanosec }
    }

    /// The stamp in seconds, or NaN when `nanosec` is outside `[0, 1e9)`, the range
    /// `builtin_interfaces/msg/Time` defines: such a stamp is no time, and a reader rejects
    /// (and counts) it as it does any non-finite stamp.
    pub fn seconds(self) -> f64 {
        if self.nanosec >= 1_000_000_000 {
            return f64::NAN;
        }
        f64::from(self.sec) + f64::from(self.nanosec) * 1e-9
    }
}

/// `std_msgs/msg/Header`.
#[derive(Debug, Clone, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct Header {
    /// Time stamp.
    pub stamp: Time,
    /// Frame the data is in.
    pub frame_id: String,
}

/// `geometry_msgs/msg/Vector3`.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[allow(missing_docs)]
pub struct Vector3 {
    pub x: f64,
    pub y: f64,
    pub z: f64,
}

/// `geometry_msgs/msg/Point`.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[allow(missing_docs)]
pub struct Point {
    pub x: f64,
    pub y: f64,
    pub z: f64,
}

/// `geometry_msgs/msg/Quaternion`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[allow(missing_docs)]
pub struct Quaternion {
    pub x: f64,
    pub y: f64,
    pub z: f64,
    pub w: f64,
}

impl Default for Quaternion {
    /// The identity rotation (ROS's default, `w = 1`).
    fn default() -> Self {
        Self { x: 0.0, y: 0.0, z: 0.0, w: 1.0 }
    }
}

impl Quaternion {
    /// A rotation of `yaw_rad` about z.
    pub fn from_yaw(yaw_rad: f64) -> Self {
        let (s, c) = (0.5 * yaw_rad).sin_cos();
        Self { x: 0.0, y: 0.0, z: s, w: c }
    }

    /// The yaw, rad, of this rotation (z-y-x convention).
    pub fn yaw(&self) -> f64 {
        (2.0 * (self.w * self.z + self.x * self.y)).atan2(1.0 - 2.0 * (self.y * self.y + self.z * self.z))
    }
}

/// `geometry_msgs/msg/Pose`.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[allow(missing_docs)]
pub struct Pose {
    pub position: Point,
    pub orientation: Quaternion,
}

/// `geometry_msgs/msg/PoseWithCovariance`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PoseWithCovariance {
    /// The pose.
    pub pose: Pose,
    /// Row-major 6×6 covariance of (x, y, z, rotation about x, y, z).
    #[serde(with = "BigArray")]
    pub covariance: [f64; 36],
}

impl Default for PoseWithCovariance {
    fn default() -> Self {
        Self { pose: Pose::default(), covariance: [0.0; 36] }
    }
}

/// `geometry_msgs/msg/Twist`.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Twist {
    /// Linear velocity, m/s.
    pub linear: Vector3,
    /// Angular velocity, rad/s.
    pub angular: Vector3,
}

/// `geometry_msgs/msg/TwistWithCovariance`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TwistWithCovariance {
    /// The twist.
    pub twist: Twist,
    /// Row-major 6×6 covariance.
    #[serde(with = "BigArray")]
    pub covariance: [f64; 36],
}

impl Default for TwistWithCovariance {
    fn default() -> Self {
        Self { twist: Twist::default(), covariance: [0.0; 36] }
    }
}

/// `geometry_msgs/msg/TwistStamped`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[allow(missing_docs)]
pub struct TwistStamped {
    pub header: Header,
    pub twist: Twist,
}

/// `geometry_msgs/msg/PoseStamped`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[allow(missing_docs)]
pub struct PoseStamped {
    pub header: Header,
    pub pose: Pose,
}

/// `sensor_msgs/msg/Imu`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Imu {
    /// Stamp and frame.
    pub header: Header,
    /// Orientation estimate.
    pub orientation: Quaternion,
    /// Its covariance; element 0 = −1 when there is no estimate.
    pub orientation_covariance: [f64; 9],
    /// Angular velocity, rad/s.
    pub angular_velocity: Vector3,
    /// Its covariance.
    pub angular_velocity_covariance: [f64; 9],
    /// Linear acceleration, m/s², gravity included.
    pub linear_acceleration: Vector3,
    /// Its covariance.
    pub linear_acceleration_covariance: [f64; 9],
}

/// `nav_msgs/msg/Odometry`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Odometry {
    /// Stamp and the pose's frame (e.g. `odom`).
    pub header: Header,
    /// Frame of the twist (e.g. `base_link`).
    pub child_frame_id: String,
    /// Pose in `header.frame_id`.
    pub pose: PoseWithCovariance,
    /// Velocity in `child_frame_id`.
    pub twist: TwistWithCovariance,
}

/// `nav2_msgs/msg/SpeedLimit`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct SpeedLimit {
    /// Stamp.
    pub header: Header,
    /// `speed_limit` is a percentage of the maximum speed (else absolute, m/s).
    pub percentage: bool,
    /// The limit; 0 means no limit in Nav2.
    pub speed_limit: f64,
}

/// `lqri_msgs/msg/Status`: the controller's state (defined in the repository's
/// `ros/lqri_msgs/msg/Status.msg`).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Status {
    /// Stamp.
    pub header: Header,
    /// `r` of the last completed window; NaN before the first, and when `a_w` is the measure.
    pub ratio: f64,
    /// Speed limit `V_max`, m/s.
    pub v_max: f64,
    /// `closed-loop` or `open-loop`.
    pub mode: String,
    /// `tracking`, `tracking: at floor`, `arrived`, `limiting`, `limiting: at floor`, or
    /// `stopped: <reason>` (`ros/lqri_msgs/msg/Status.msg` lists them).
    pub state: String,
    /// Surface under the robot when simulated; empty on a robot.
    pub surface: String,
    /// IMU samples rejected.
    pub rejected_imu_samples: u64,
    /// Poses rejected.
    pub rejected_poses: u64,
    /// Windows discarded.
    pub discarded_windows: u64,
    /// A finding that stands, in a few words (empty: none): the output reaching nobody.
    pub warning: String,
    /// The last window's vertical `a_w` (ISO 2631-1, Wk), or with `ratio.aw_axes =
    /// "vector-sum"` its total over three axes, m/s²; NaN before the first, after a window the
    /// IMU's checks refused, or with no signal on z.
    pub a_w_mps2: f64,
    /// The vibration dose value since the start, m/s^1.75 (0 before the first window).
    pub vdv_ms175: f64,
    /// Annex C's reaction to the last `a_w`; empty whenever `a_w_mps2` is NaN.
    pub comfort_class: String,
}

/// `std_msgs/msg/Float64`: one number, for `ros2 topic echo` and plotting tools.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Float64 {
    /// The value.
    pub data: f64,
}

/// `rosgraph_msgs/msg/Clock`: simulated time, on `/clock`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct Clock {
    /// The time.
    pub clock: Time,
}

/// `diagnostic_msgs/msg/KeyValue`.
#[derive(Debug, Clone, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct KeyValue {
    /// What the value is.
    pub key: String,
    /// The value, as text.
    pub value: String,
}

/// `diagnostic_msgs/msg/DiagnosticStatus`.
#[derive(Debug, Clone, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct DiagnosticStatus {
    /// [`DiagnosticStatus::OK`], `WARN`, `ERROR` or `STALE`.
    pub level: u8,
    /// `node: task`, as diagnostic_updater names a status.
    pub name: String,
    /// One line on the state.
    pub message: String,
    /// The hardware the status is about (empty: none).
    pub hardware_id: String,
    /// The numbers behind the message.
    pub values: Vec<KeyValue>,
}

impl DiagnosticStatus {
    /// All is well.
    pub const OK: u8 = 0;
    /// Working, with something to look at.
    pub const WARN: u8 = 1;
    /// Not working.
    pub const ERROR: u8 = 2;
    /// No recent data.
    pub const STALE: u8 = 3;
}

/// `diagnostic_msgs/msg/DiagnosticArray`, on `/diagnostics`.
#[derive(Debug, Clone, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct DiagnosticArray {
    /// Stamp.
    pub header: Header,
    /// One status per task.
    pub status: Vec<DiagnosticStatus>,
}
