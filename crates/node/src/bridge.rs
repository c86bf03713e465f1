//! Between ROS 2 messages and the controller core: pure conversions, no I/O.

use lqri_core::{DriveState, Pose2, Status, StopReason, Twist2};
use lqri_msgs::{Header, Imu, Odometry, SpeedLimit, Time, Twist, TwistStamped, Vector3};

/// Maps a sender's stamps onto the node's clock. The core needs one clock for samples and
/// ticks (the watchdog compares them); the stamps keep the samples' true spacing, which the
/// arrival times blur. The offset follows the least delayed messages: it drops at once to a
/// smaller `arrival − stamp` and creeps up towards a larger one by 1 % a message (so a
/// sender's clock that drifts is followed within about a hundred messages); it is re-learnt
/// when the sender's clock jumps by more than [`StampMapper::JUMP_S`]. A mapped time is never
/// later than the arrival.
#[derive(Debug, Clone, Copy, Default)]
pub struct StampMapper {
    offset_s: Option<f64>,
    /// The last stamp taken and the time it was mapped to.
    last: Option<(f64, f64)>,
}

impl StampMapper {
    /// A stamp this far from its arrival (after the offset) means the sender's clock jumped.
    pub const JUMP_S: f64 = 1.0;

    /// The node-clock time of a message stamped `stamp_s` that arrived at `arrival_s`. A
    /// zero or non-finite stamp (a sender that does not stamp) gives the arrival time. A stamp
    /// that does not advance (repeated, or a step back of less than [`StampMapper::JUMP_S`])
    /// gives the time the last one was mapped to, so that the controller rejects it as not
    /// new: a sender that keeps republishing one message is not fresh data.
    pub fn map(&mut self, stamp_s: f64, arrival_s: f64) -> f64 {
        if !(stamp_s.is_finite() && stamp_s > 0.0) {
            return arrival_s;
        }
        if let Some((last_stamp, last_mapped)) = self.last
            && stamp_s <= last_stamp
            && last_stamp - stamp_s <= Self::JUMP_S
        {
            return last_mapped;
        }
        let lag = arrival_s - stamp_s;
        let offset = match self.offset_s {
            Some(o) if (lag - o).abs() <= Self::JUMP_S => {
                if lag < o {
                    lag
                } else {
                    o + 0.01 * (lag - o)
                }
            }
            _ => lag,
        };
        self.offset_s = Some(offset);
        let mapped = (stamp_s + offset).min(arrival_s);
        self.last = Some((stamp_s, mapped));
        mapped
    }
}

/// `[a_x, a_y, a_z]` of an Imu message, m/s².
pub fn imu_acceleration(imu: &Imu) -> [f64; 3] {
    let a = imu.linear_acceleration;
    [a.x, a.y, a.z]
}

/// The planar pose of an odometry message: position and yaw from the quaternion.
pub fn pose_of(odom: &Odometry) -> Pose2 {
    let p = odom.pose.pose.position;
    let q = odom.pose.pose.orientation;
    Pose2::new(p.x, p.y, yaw_of(q.x, q.y, q.z, q.w))
}

/// The yaw of the quaternion `(x, y, z, w)`, rad, from its homogeneous form: the same for any
/// scale of it, so a driver that sends a quaternion not quite of unit length turns the robot
/// as it means to (the unit-length form `1 − 2(y² + z²)` read a quaternion scaled by 0.1 as
/// a heading ever off, and the robot spun in place). A quaternion that is no rotation (zero,
/// or not finite, or overflowing) gives NaN, and the pose is rejected.
pub fn yaw_of(x: f64, y: f64, z: f64, w: f64) -> f64 {
    let norm2 = x * x + y * y + z * z + w * w;
    if !(norm2.is_finite() && norm2 > 1e-12) {
        return f64::NAN;
    }
    (2.0 * (w * z + x * y)).atan2(w * w + x * x - y * y - z * z)
}

/// A body twist as a message.
pub fn twist_of(twist: &Twist2) -> Twist {
    Twist {
        linear: Vector3 { x: twist.linear_mps, y: 0.0, z: 0.0 },
        angular: Vector3 { x: 0.0, y: 0.0, z: twist.angular_radps },
    }
}

/// A body twist as a `TwistStamped` in `frame_id`.
pub fn twist_stamped_of(twist: &Twist2, stamp: Time, frame_id: &str) -> TwistStamped {
    TwistStamped { header: Header { stamp, frame_id: frame_id.to_owned() }, twist: twist_of(twist) }
}

/// An IMU message as the task takes it.
pub fn imu_in(imu: &Imu) -> crate::task::ImuMsg {
    crate::task::ImuMsg { stamp_s: imu.header.stamp.seconds(), accel_mps2: imu_acceleration(imu) }
}

/// An odometry message as the task takes it.
pub fn odom_in(odom: &Odometry) -> crate::task::OdomMsg {
    crate::task::OdomMsg {
        stamp_s: odom.header.stamp.seconds(),
        pose: pose_of(odom),
        speed_mps: odom.twist.twist.linear.x,
    }
}

/// An absolute speed limit for Nav2.
pub fn speed_limit_of(limit_mps: f64, stamp: Time) -> SpeedLimit {
    SpeedLimit {
        header: Header { stamp, frame_id: String::new() },
        percentage: false,
        speed_limit: limit_mps,
    }
}

/// What the status message says of a state (static text: nothing to allocate per tick).
pub fn state_text(state: DriveState) -> &'static str {
    match state {
        DriveState::Tracking => "tracking",
        DriveState::Arrived => "arrived",
        DriveState::Stopped(StopReason::NoPose) => "stopped: no-pose",
        DriveState::Stopped(StopReason::PoseStale) => "stopped: pose-stale",
        DriveState::Stopped(StopReason::ImuStale) => "stopped: imu-stale",
        DriveState::Stopped(StopReason::BadTime) => "stopped: bad-time",
        DriveState::Stopped(StopReason::NumericalFault) => "stopped: numerical-fault",
        DriveState::Stopped(StopReason::ImuGravity) => "stopped: imu-gravity",
        DriveState::Stopped(StopReason::ImuFrozen) => "stopped: imu-frozen",
    }
}

/// The status message.
pub fn status_of(
    status: &Status,
    state: &str,
    stamp: Time,
    surface: &str,
    warning: &str,
) -> lqri_msgs::Status {
    lqri_msgs::Status {
        header: Header { stamp, frame_id: String::new() },
        ratio: status.last_ratio.unwrap_or(f64::NAN),
        v_max: status.v_max_mps,
        mode: status.mode.as_str().into(),
        state: state.to_owned(),
        surface: surface.to_owned(),
        rejected_imu_samples: status.counts.rejected_imu,
        rejected_poses: status.counts.rejected_pose,
        discarded_windows: status.counts.discarded_windows,
        warning: warning.to_owned(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stamps_keep_their_spacing_on_the_node_clock() {
        let mut m = StampMapper::default();
        // Sender clock 1000 s ahead; arrivals delayed by 1–3 ms of jitter.
        let arrivals = [0.003, 0.011, 0.021, 0.032, 0.041];
        let mapped: Vec<f64> =
            arrivals.iter().enumerate().map(|(i, a)| m.map(1000.0 + 0.01 * i as f64, *a)).collect();
        // After the least delayed message (the 2nd, 1 ms) the spacing stays within 1 % of
        // the jitter of 10 ms.
        for pair in mapped[1..].windows(2) {
            assert!((pair[1] - pair[0] - 0.01).abs() < 1e-4, "{mapped:?}");
        }
        assert!(mapped.iter().zip(&arrivals).all(|(t, a)| t <= a));
        // A clock jump re-learns the offset; an unstamped message keeps its arrival time.
        assert!((m.map(5.0, 0.05) - 0.05).abs() < 1e-12);
        assert_eq!(m.map(0.0, 0.06), 0.06);
    }

    #[test]
    fn a_message_republished_with_the_same_stamp_never_looks_new() {
        // A sender stuck on one message: its mapped time must not advance, or the watchdog
        // would take it for fresh data (the offset's re-learning once made it so every 1.4 s).
        let mut m = StampMapper::default();
        let first = m.map(100.0, 0.0);
        for k in 1..1000 {
            assert_eq!(m.map(100.0, k as f64 * 0.02), first, "message {k}");
        }
        // A small step back is not new either; a clock reset (a jump back over 1 s) is.
        assert_eq!(m.map(99.5, 20.0), first);
        assert_eq!(m.map(50.0, 20.02), 20.02);
    }

    #[test]
    fn state_text_names_the_stop_reason_as_the_core_does() {
        for reason in StopReason::ALL {
            assert_eq!(state_text(DriveState::Stopped(reason)), format!("stopped: {}", reason.as_str()));
        }
    }

    #[test]
    fn the_yaw_does_not_depend_on_the_quaternions_scale_and_a_non_rotation_is_refused() {
        let yaw: f64 = -2.0;
        let (z, w) = ((yaw / 2.0).sin(), (yaw / 2.0).cos());
        for scale in [1.0, 0.1, 7.0, 1e-5] {
            assert!((yaw_of(0.0, 0.0, scale * z, scale * w) - yaw).abs() < 1e-12, "scale {scale}");
        }
        assert!(yaw_of(0.0, 0.0, 0.0, 0.0).is_nan());
        assert!(yaw_of(1e308, 1e308, 1e308, 1e308).is_nan());
        assert!(yaw_of(f64::NAN, 0.0, 0.0, 1.0).is_nan());
    }

    #[test]
    fn yaw_from_a_quaternion() {
        let mut o = Odometry::default();
        let yaw: f64 = 2.5;
        o.pose.pose.orientation.z = (yaw / 2.0).sin();
        o.pose.pose.orientation.w = (yaw / 2.0).cos();
        o.pose.pose.position.x = 3.0;
        let p = pose_of(&o);
        assert!((p.theta_rad - yaw).abs() < 1e-12 && p.x_m == 3.0);
    }
}
