//! Between ROS 2 messages and the controller core: pure conversions, no I/O.

use lqri_core::comfort::classes;
use lqri_core::{Measure, Pose2, Status, Twist2};
use lqri_msgs::{Header, Imu, Odometry, SpeedLimit, Time, Twist, TwistStamped, Vector3};

use crate::task::Felt;

/// `[a_x, a_y, a_z]` of an Imu message, m/s²; NaN (no data) where the driver says it gives
/// none ([`no_acceleration`]).
pub fn imu_acceleration(imu: &Imu) -> [f64; 3] {
    if no_acceleration(imu) {
        return [f64::NAN; 3];
    }
    let a = imu.linear_acceleration;
    [a.x, a.y, a.z]
}

/// The driver says the message has no linear acceleration: sensor_msgs/msg/Imu, "If you have
/// no estimate for one of the data elements ... please set element 0 of the associated
/// covariance matrix to -1 ... and disregard the associated estimate." Its numbers (zeros, as
/// often as not) were taken as a reading.
pub fn no_acceleration(imu: &Imu) -> bool {
    imu.linear_acceleration_covariance[0] == -1.0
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

/// The status message: `ratio` is `r` only when `r` is the measure (with `a_w` as the
/// measure, the controller's last measure is `a_w`, which has its own field).
pub fn status_of(
    status: &Status,
    state: &str,
    stamp: Time,
    surface: &str,
    warning: &str,
    felt: &Felt,
) -> lqri_msgs::Status {
    let ratio = if felt.measure == Measure::Ratio { status.last_ratio } else { None };
    lqri_msgs::Status {
        header: Header { stamp, frame_id: String::new() },
        ratio: ratio.unwrap_or(f64::NAN),
        v_max: status.v_max_mps,
        mode: status.mode.as_str().into(),
        state: state.to_owned(),
        surface: surface.to_owned(),
        rejected_imu_samples: status.counts.rejected_imu,
        rejected_poses: status.counts.rejected_pose,
        discarded_windows: status.counts.discarded_windows,
        warning: warning.to_owned(),
        a_w_mps2: felt.aw_mps2.unwrap_or(f64::NAN),
        vdv_ms175: felt.vdv_ms175,
        comfort_class: felt.aw_mps2.and_then(classes::reaction).unwrap_or_default(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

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
    fn an_acceleration_flagged_not_provided_is_no_data() {
        let mut imu = Imu::default();
        imu.linear_acceleration.z = 9.81;
        assert_eq!(imu_acceleration(&imu), [0.0, 0.0, 9.81]);
        // Covariance unknown (all zeros) is a reading; -1 in element 0 is none.
        imu.linear_acceleration_covariance[0] = -1.0;
        assert!(imu_acceleration(&imu).iter().all(|a| a.is_nan()));
        assert!(imu_in(&imu).accel_mps2[2].is_nan());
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

    #[test]
    fn the_status_message_gives_r_only_when_it_is_the_measure_and_what_a_person_feels_always() {
        let status = Status {
            mode: lqri_core::Mode::ClosedLoop,
            state: lqri_core::DriveState::Tracking,
            last_ratio: Some(0.42),
            v_max_mps: 0.5,
            at_floor: false,
            waypoint_index: 0,
            counts: lqri_core::controller::Counts::default(),
        };
        let stamp = Time::default();
        let felt = Felt { measure: Measure::Ratio, aw_mps2: Some(0.42), vdv_ms175: 1.5 };
        let m = status_of(&status, "tracking", stamp, "", "", &felt);
        assert_eq!((m.ratio, m.a_w_mps2, m.vdv_ms175), (0.42, 0.42, 1.5));
        assert_eq!(m.comfort_class, "a little uncomfortable");
        // With a_w as the measure the controller's last measure is a_w, not r.
        let felt = Felt { measure: Measure::Iso2631, aw_mps2: Some(1.2), vdv_ms175: 2.0 };
        let m = status_of(&Status { last_ratio: Some(1.2), ..status }, "tracking", stamp, "", "", &felt);
        assert!(m.ratio.is_nan());
        assert_eq!((m.a_w_mps2, m.comfort_class.as_str()), (1.2, "uncomfortable"));
        // Before the first window.
        let felt = Felt { measure: Measure::Ratio, aw_mps2: None, vdv_ms175: 0.0 };
        let m = status_of(&Status { last_ratio: None, ..status }, "tracking", stamp, "", "", &felt);
        assert!(m.ratio.is_nan() && m.a_w_mps2.is_nan());
        assert_eq!((m.vdv_ms175, m.comfort_class.as_str()), (0.0, ""));
    }
}
