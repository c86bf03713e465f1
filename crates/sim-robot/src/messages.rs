//! The simulator's outputs as ROS 2 messages: one conversion, used by the live stand-in robot
//! and by the MCAP files of simulated runs.

use lqri_core::Pose2;
use lqri_msgs::{Header, Imu, Odometry, Quaternion, Time, Vector3};
use lqri_sim::ImuRecord;

/// `sensor_msgs/msg/Imu` of one simulated sample, in `imu_link`, with no orientation
/// estimate (REP 145: `orientation_covariance[0] = -1`).
pub fn imu_message(stamp: Time, sample: &ImuRecord) -> Imu {
    let [gx, gy, gz] = sample.gyro_radps;
    let [ax, ay, az] = sample.accel_mps2;
    let mut imu = Imu {
        header: Header { stamp, frame_id: "imu_link".into() },
        angular_velocity: Vector3 { x: gx, y: gy, z: gz },
        linear_acceleration: Vector3 { x: ax, y: ay, z: az },
        ..Imu::default()
    };
    imu.orientation_covariance[0] = -1.0;
    imu
}

/// `nav_msgs/msg/Odometry` of the simulated pose and body twist, `odom` to `base_link`.
pub fn odometry_message(stamp: Time, pose: Pose2, speed_mps: f64, yaw_rate_radps: f64) -> Odometry {
    let mut odom = Odometry {
        header: Header { stamp, frame_id: "odom".into() },
        child_frame_id: "base_link".into(),
        ..Odometry::default()
    };
    odom.pose.pose.position.x = pose.x_m;
    odom.pose.pose.position.y = pose.y_m;
    odom.pose.pose.orientation = Quaternion::from_yaw(pose.theta_rad);
    odom.twist.twist.linear.x = speed_mps;
    odom.twist.twist.angular.z = yaw_rate_radps;
    odom
}
