//! A stand-in for Nav2 in limit mode: it drives to its goal and obeys
//! `nav2_msgs/SpeedLimit` as one of Nav2's controllers does. In both, a limit of 0
//! (`NO_SPEED_LIMIT`) restores the base speed and the last limit holds until another arrives.
//! - Regulated Pure Pursuit (`RegulatedPurePursuitController::setSpeedLimit` in
//!   navigation2's `nav2_regulated_pure_pursuit_controller`; MPPI scales its constraints
//!   alike): an absolute limit *replaces* the desired speed, even above the base.
//! - DWB (`KinematicsHandler::setSpeedLimit` in `dwb_plugins/kinematic_parameters.cpp`): an
//!   absolute limit below the base speed becomes the top speed; one at or above it is
//!   ignored, and the previous limit stays.

use lqri_core::{Pose2, Twist2};

use lqri_core::model::wrap_angle;

use crate::plan::Nav2Kind;

/// The simulated Nav2.
#[derive(Debug, Clone, PartialEq)]
pub struct Nav2 {
    /// Where it drives, m.
    pub goal: [f64; 2],
    kind: Nav2Kind,
    base_mps: f64,
    desired_mps: f64,
    max_mps: f64,
    limit_mps: Option<f64>,
    reached: bool,
}

impl Nav2 {
    /// Nav2 with its base speed `base_mps` on a robot whose top speed is `max_mps`.
    pub fn new(kind: Nav2Kind, goal: [f64; 2], base_mps: f64, max_mps: f64) -> Self {
        Self { goal, kind, base_mps, desired_mps: base_mps, max_mps, limit_mps: None, reached: false }
    }

    /// A `SpeedLimit` with `percentage = false` arrived.
    pub fn set_speed_limit(&mut self, limit_mps: f64) {
        if limit_mps == 0.0 {
            self.desired_mps = self.base_mps;
        } else if self.kind == Nav2Kind::Rpp || limit_mps < self.base_mps {
            self.desired_mps = limit_mps;
        } else {
            // DWB: at or above the base speed, ignored.
            return;
        }
        self.limit_mps = Some(limit_mps);
    }

    /// The speed it drives at when nothing else slows it, m/s.
    pub fn desired_mps(&self) -> f64 {
        self.desired_mps
    }

    /// The last limit it took, m/s.
    pub fn speed_limit_mps(&self) -> Option<f64> {
        self.limit_mps
    }

    /// True once the goal was reached (within 0.15 m).
    pub fn reached(&self) -> bool {
        self.reached
    }

    /// The command for the robot at `pose`: turn towards the goal, drive at the desired
    /// speed (slower when facing away, and on the last half metre).
    pub fn twist(&mut self, pose: &Pose2) -> Twist2 {
        let d = (self.goal[0] - pose.x_m).hypot(self.goal[1] - pose.y_m);
        if d < 0.15 {
            self.reached = true;
        }
        if self.reached {
            return Twist2::default();
        }
        let e = heading_error(pose, self.goal);
        let speed = self.desired_mps.clamp(0.0, self.max_mps) * e.cos().max(0.0) * (d / 0.5).clamp(0.1, 1.0);
        Twist2 { linear_mps: speed, angular_radps: (2.0 * e).clamp(-1.5, 1.5) }
    }
}

/// The heading error from `from` to the point `to`, rad.
fn heading_error(from: &Pose2, to: [f64; 2]) -> f64 {
    wrap_angle((to[1] - from.y_m).atan2(to[0] - from.x_m) - from.theta_rad)
}
