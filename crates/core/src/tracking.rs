//! Waypoint tracking: `u = K(x_des − x)` (paper §3.2; SPEC §4), with `x_des` the waypoint's
//! position and, for heading, the bearing from the vehicle to the waypoint.

use nalgebra::{Matrix2x3, Vector3};
use serde::{Deserialize, Serialize};

use crate::error::{ConfigError, field_path as join};
use crate::model::{Pose2, WheelSpeeds, wrap_angle};

/// The path: waypoints in the odometry frame and when one counts as reached.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TrackingConfig {
    /// Waypoints `[x_m, y_m]` in the odometry frame, visited in order. The default is the
    /// paper's 15 m straight run.
    pub waypoints: Vec<[f64; 2]>,
    /// Distance, m, within which a waypoint is reached and the next is taken.
    pub reach_tolerance_m: f64,
}

impl Default for TrackingConfig {
    fn default() -> Self {
        Self { waypoints: vec![[15.0, 0.0]], reach_tolerance_m: 0.1 }
    }
}

impl TrackingConfig {
    /// Checks every field; `prefix` is the table the fields sit in.
    pub fn validate(&self, prefix: &str) -> Result<(), ConfigError> {
        validate_waypoints(&self.waypoints, prefix)?;
        if !(self.reach_tolerance_m.is_finite() && self.reach_tolerance_m > 0.0) {
            return Err(ConfigError::new(
                join(prefix, "reach_tolerance_m"),
                self.reach_tolerance_m,
                "a finite distance above 0 m",
            ));
        }
        Ok(())
    }
}

fn validate_waypoints(waypoints: &[[f64; 2]], prefix: &str) -> Result<(), ConfigError> {
    match waypoints.iter().position(|w| !w.iter().all(|v| v.is_finite())) {
        Some(i) => Err(ConfigError::new(
            join(prefix, &format!("waypoints[{i}]")),
            format!("{:?}", waypoints[i]),
            "finite coordinates in m",
        )),
        None => Ok(()),
    }
}

/// Which waypoint is being tracked.
#[derive(Debug, Clone, PartialEq)]
pub struct WaypointTracker {
    waypoints: Vec<[f64; 2]>,
    reach_tolerance_m: f64,
    index: usize,
}

impl WaypointTracker {
    /// A tracker at the first waypoint.
    pub fn new(config: &TrackingConfig) -> Result<Self, ConfigError> {
        config.validate("")?;
        Ok(Self {
            waypoints: config.waypoints.clone(),
            reach_tolerance_m: config.reach_tolerance_m,
            index: 0,
        })
    }

    /// Replaces the path and starts again at its first waypoint (a new goal). Allocates only
    /// when the new path is longer than any before.
    pub fn set_waypoints(&mut self, waypoints: &[[f64; 2]]) -> Result<(), ConfigError> {
        validate_waypoints(waypoints, "")?;
        self.waypoints.clear();
        self.waypoints.extend_from_slice(waypoints);
        self.index = 0;
        Ok(())
    }

    /// Index of the waypoint being tracked; equals the number of waypoints once all are reached.
    pub fn index(&self) -> usize {
        self.index
    }

    /// Number of waypoints on the path.
    pub fn len(&self) -> usize {
        self.waypoints.len()
    }

    /// True when the path has no waypoints.
    pub fn is_empty(&self) -> bool {
        self.waypoints.is_empty()
    }

    /// The waypoint being tracked after skipping every one already within the tolerance of
    /// `pose`, or `None` when the path is done.
    pub fn advance(&mut self, pose: &Pose2) -> Option<[f64; 2]> {
        while let Some(&w) = self.waypoints.get(self.index) {
            if (w[0] - pose.x_m).hypot(w[1] - pose.y_m) > self.reach_tolerance_m {
                return Some(w);
            }
            self.index += 1;
        }
        None
    }
}

/// `x_des − x` for waypoint `w`: position error, m, and heading error to the bearing of the
/// waypoint wrapped to `(−π, π]`, rad.
pub fn tracking_error(pose: &Pose2, waypoint: [f64; 2]) -> Vector3<f64> {
    let dx = waypoint[0] - pose.x_m;
    let dy = waypoint[1] - pose.y_m;
    let bearing = dy.atan2(dx);
    Vector3::new(dx, dy, wrap_angle(bearing - pose.theta_rad))
}

/// The tracking law `u = K(x_des − x)`.
pub fn track(k: &Matrix2x3<f64>, pose: &Pose2, waypoint: [f64; 2]) -> WheelSpeeds {
    WheelSpeeds::from_input(k * tracking_error(pose, waypoint))
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    #[test]
    fn advances_through_reached_waypoints() {
        let mut t = WaypointTracker::new(&TrackingConfig {
            waypoints: vec![[0.05, 0.0], [1.0, 0.0], [1.0, 1.0]],
            reach_tolerance_m: 0.1,
        })
        .unwrap();
        let at = |x, y| Pose2::new(x, y, 0.0);
        assert_eq!(t.advance(&at(0.0, 0.0)), Some([1.0, 0.0]));
        assert_eq!(t.index(), 1);
        assert_eq!(t.advance(&at(0.95, 0.0)), Some([1.0, 1.0]));
        assert_eq!(t.advance(&at(1.0, 0.95)), None);
        assert_eq!(t.index(), 3);
        t.set_waypoints(&[[2.0, 2.0]]).unwrap();
        assert_eq!(t.advance(&at(1.0, 0.95)), Some([2.0, 2.0]));
    }

    #[test]
    fn heading_error_wraps() {
        // Waypoint straight behind a robot facing +x: bearing π, error π (not −π).
        let e = tracking_error(&Pose2::new(0.0, 0.0, 0.0), [-1.0, 0.0]);
        assert!((e[2] - PI).abs() < 1e-15);
        // Facing almost −π, waypoint slightly to the left of +π: small error across the cut.
        let e = tracking_error(&Pose2::new(0.0, 0.0, -PI + 0.1), [-1.0, -0.05]);
        assert!(e[2].abs() < 0.2, "{}", e[2]);
    }

    #[test]
    fn rejects_non_finite_waypoints() {
        let c = TrackingConfig { waypoints: vec![[1.0, 0.0], [f64::NAN, 0.0]], ..Default::default() };
        assert_eq!(c.validate("tracking").unwrap_err().field, "tracking.waypoints[1]");
    }
}
