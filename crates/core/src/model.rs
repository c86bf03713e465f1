//! Differential-drive kinematics (paper eq. 2) and its linearisations (eq. 3).
//!
//! State `x = [x_m, y_m, θ_rad]` in the odometry frame; input `u = [v_L, v_R]` in m/s
//! (left wheel first, as in eq. 3; SPEC §1).

use nalgebra::{Matrix3, Matrix3x2, Vector2, Vector3};

use crate::error::ModelError;

/// A planar pose in the odometry frame.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Pose2 {
    /// Position along the odometry frame's x axis, m.
    pub x_m: f64,
    /// Position along the odometry frame's y axis, m.
    pub y_m: f64,
    /// Heading, rad, counter-clockwise from the x axis.
    pub theta_rad: f64,
}

impl Pose2 {
    /// A pose from its coordinates.
    pub const fn new(x_m: f64, y_m: f64, theta_rad: f64) -> Self {
        Self { x_m, y_m, theta_rad }
    }

    /// The pose as the model's state vector `[x, y, θ]`.
    pub fn to_state(self) -> Vector3<f64> {
        Vector3::new(self.x_m, self.y_m, self.theta_rad)
    }

    /// True when every coordinate is finite.
    pub fn is_finite(&self) -> bool {
        self.x_m.is_finite() && self.y_m.is_finite() && self.theta_rad.is_finite()
    }
}

/// Wheel (track) speeds, m/s, positive forwards.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct WheelSpeeds {
    /// Left wheel speed, m/s.
    pub left_mps: f64,
    /// Right wheel speed, m/s.
    pub right_mps: f64,
}

impl WheelSpeeds {
    /// Both wheels stopped.
    pub const ZERO: Self = Self { left_mps: 0.0, right_mps: 0.0 };

    /// The input vector `u = [v_L, v_R]`.
    pub fn to_input(self) -> Vector2<f64> {
        Vector2::new(self.left_mps, self.right_mps)
    }

    /// Wheel speeds from the input vector `u = [v_L, v_R]`.
    pub fn from_input(u: Vector2<f64>) -> Self {
        Self { left_mps: u.x, right_mps: u.y }
    }

    /// Speed of the body centre, `|v_L + v_R| / 2`, m/s: `V_cmd` of eq. 7, which equals
    /// `√(ẋ² + ẏ²)` under eq. 2.
    pub fn body_speed_mps(self) -> f64 {
        (0.5 * (self.left_mps + self.right_mps)).abs()
    }
}

/// Body velocity as ROS `geometry_msgs/Twist` carries it (SPEC §1).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Twist2 {
    /// Forward speed (`linear.x`), m/s.
    pub linear_mps: f64,
    /// Yaw rate (`angular.z`), rad/s, counter-clockwise positive.
    pub angular_radps: f64,
}

/// A differential (or skid) drive without slip, eq. 2.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DiffDrive {
    track_width_m: f64,
}

impl DiffDrive {
    /// A vehicle with track width `w`, m; must be finite and positive.
    pub const fn new(track_width_m: f64) -> Result<Self, ModelError> {
        if track_width_m.is_finite() && track_width_m > 0.0 {
            Ok(Self { track_width_m })
        } else {
            Err(ModelError::TrackWidth(track_width_m))
        }
    }

    /// Track width `w`, m.
    pub fn track_width_m(&self) -> f64 {
        self.track_width_m
    }

    /// `ẋ = f(x, u)` of eq. 2: `[m/s, m/s, rad/s]`.
    pub fn state_derivative(&self, theta_rad: f64, wheels: WheelSpeeds) -> Vector3<f64> {
        let v = 0.5 * (wheels.left_mps + wheels.right_mps);
        Vector3::new(
            v * theta_rad.cos(),
            v * theta_rad.sin(),
            (wheels.right_mps - wheels.left_mps) / self.track_width_m,
        )
    }

    /// The twist equivalent to wheel speeds: `linear = (v_L+v_R)/2`, `angular = (v_R−v_L)/w`.
    pub fn twist(&self, wheels: WheelSpeeds) -> Twist2 {
        Twist2 {
            linear_mps: 0.5 * (wheels.left_mps + wheels.right_mps),
            angular_radps: (wheels.right_mps - wheels.left_mps) / self.track_width_m,
        }
    }

    /// Wheel speeds that realise a twist (the inverse of [`DiffDrive::twist`]).
    pub fn wheels(&self, twist: Twist2) -> WheelSpeeds {
        let half_turn = 0.5 * twist.angular_radps * self.track_width_m;
        WheelSpeeds { left_mps: twist.linear_mps - half_turn, right_mps: twist.linear_mps + half_turn }
    }

    /// Eq. 3: the model with the heading frozen at `θ0`. `A_c = 0` and
    /// `B_c = [[½cosθ0, ½cosθ0], [½sinθ0, ½sinθ0], [−1/w, 1/w]]`.
    pub fn frozen_heading(&self, theta0_rad: f64) -> (Matrix3<f64>, Matrix3x2<f64>) {
        (Matrix3::zeros(), self.input_matrix(theta0_rad))
    }

    /// The Jacobian of eq. 2 about heading `θ0` and forward speed `v0` (m/s):
    /// `A_c = ∂f/∂x` has `−v0·sinθ0` and `v0·cosθ0` in its heading column; `B_c` as in eq. 3.
    /// With `v0 = 0` this is [`DiffDrive::frozen_heading`].
    pub fn jacobian(&self, theta0_rad: f64, v0_mps: f64) -> (Matrix3<f64>, Matrix3x2<f64>) {
        #[rustfmt::skip]
        let a = Matrix3::new(
            0.0, 0.0, -v0_mps * theta0_rad.sin(),
            0.0, 0.0, v0_mps * theta0_rad.cos(),
            0.0, 0.0, 0.0,
        );
        (a, self.input_matrix(theta0_rad))
    }

    fn input_matrix(&self, theta0_rad: f64) -> Matrix3x2<f64> {
        let (s, c) = theta0_rad.sin_cos();
        let w = self.track_width_m;
        Matrix3x2::new(0.5 * c, 0.5 * c, 0.5 * s, 0.5 * s, -1.0 / w, 1.0 / w)
    }
}

/// Wraps an angle to `(−π, π]`, rad.
pub fn wrap_angle(angle_rad: f64) -> f64 {
    use std::f64::consts::{PI, TAU};
    let wrapped = angle_rad.rem_euclid(TAU); // [0, 2π)
    if wrapped > PI { wrapped - TAU } else { wrapped }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    #[test]
    fn twist_and_wheels_are_inverse() {
        let m = DiffDrive::new(0.4).unwrap();
        let w = WheelSpeeds { left_mps: 0.3, right_mps: 1.1 };
        let t = m.twist(w);
        assert!((t.linear_mps - 0.7).abs() < 1e-15);
        assert!((t.angular_radps - 2.0).abs() < 1e-15);
        let back = m.wheels(t);
        assert!((back.left_mps - 0.3).abs() < 1e-15 && (back.right_mps - 1.1).abs() < 1e-15);
    }

    #[test]
    fn rejects_bad_track_width() {
        for w in [0.0, -0.4, f64::NAN, f64::INFINITY] {
            assert!(DiffDrive::new(w).is_err());
        }
    }

    #[test]
    fn wrap_is_half_open() {
        assert_eq!(wrap_angle(PI), PI);
        assert!((wrap_angle(-PI) - PI).abs() < 1e-15);
        assert!((wrap_angle(3.0 * PI / 2.0) + PI / 2.0).abs() < 1e-12);
        assert!((wrap_angle(-7.0) - (-7.0 + 2.0 * PI)).abs() < 1e-12);
        assert_eq!(wrap_angle(0.0), 0.0);
    }

    #[test]
    fn derivative_matches_eq2() {
        let m = DiffDrive::new(0.5).unwrap();
        let d = m.state_derivative(0.3, WheelSpeeds { left_mps: 1.0, right_mps: 2.0 });
        assert!((d[0] - 1.5 * 0.3f64.cos()).abs() < 1e-15);
        assert!((d[1] - 1.5 * 0.3f64.sin()).abs() < 1e-15);
        assert!((d[2] - 2.0).abs() < 1e-15);
    }
}
