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
    #[serde(deserialize_with = "crate::exact::points")]
    pub waypoints: Vec<[f64; 2]>,
    /// Distance, m, within which the last waypoint is reached (and, with no lookahead, any
    /// waypoint, after which the next is taken).
    pub reach_tolerance_m: f64,
    /// Lookahead, m, in `[0, 10]`: the target is the point this far along the path ahead of
    /// the robot's projection on it, and an intermediate waypoint is passed once within this
    /// distance, so the robot goes through corners at speed instead of creeping into each
    /// waypoint (the LQR's demand is proportional to the distance to its target: about
    /// 1.05 m/s per metre of lookahead with the paper's weights). 0: the target is the
    /// waypoint itself (the paper).
    pub lookahead_m: f64,
}

impl Default for TrackingConfig {
    /// A robot's: no waypoint of its own (a robot given no path must not drive off to the
    /// paper's 15 m), and a lookahead.
    fn default() -> Self {
        Self { waypoints: Vec::new(), lookahead_m: 1.0, ..Self::paper() }
    }
}

impl TrackingConfig {
    /// The paper's tracking: 15 m straight to one waypoint, each waypoint the target itself.
    pub fn paper() -> Self {
        Self { waypoints: vec![[15.0, 0.0]], reach_tolerance_m: 0.1, lookahead_m: 0.0 }
    }
}

impl TrackingConfig {
    /// Checks every field; `prefix` is the table the fields sit in.
    pub fn validate(&self, prefix: &str) -> Result<(), ConfigError> {
        validate_waypoints(&self.waypoints, prefix)?;
        if !(self.reach_tolerance_m.is_finite()
            && self.reach_tolerance_m > 0.0
            && self.reach_tolerance_m <= 100.0)
        {
            return Err(ConfigError::new(
                join(prefix, "reach_tolerance_m"),
                self.reach_tolerance_m,
                "a distance above 0 m, at most 100 m",
            ));
        }
        if !(self.lookahead_m.is_finite() && (0.0..=MAX_LOOKAHEAD_M).contains(&self.lookahead_m)) {
            return Err(ConfigError::new(
                join(prefix, "lookahead_m"),
                self.lookahead_m,
                format!("[0, {MAX_LOOKAHEAD_M}] m (0: aim at each waypoint)"),
            ));
        }
        Ok(())
    }
}

/// Largest lookahead, m.
pub const MAX_LOOKAHEAD_M: f64 = 10.0;
/// Most waypoints in one path (a bound on memory, and far more than a mission needs).
pub const MAX_WAYPOINTS: usize = 100_000;
/// Largest waypoint coordinate, m: 1000 km from the odometry origin.
pub const MAX_COORDINATE_M: f64 = 1e6;

fn validate_waypoints(waypoints: &[[f64; 2]], prefix: &str) -> Result<(), ConfigError> {
    if waypoints.len() > MAX_WAYPOINTS {
        return Err(ConfigError::new(
            join(prefix, "waypoints"),
            format!("{} waypoints", waypoints.len()),
            format!("at most {MAX_WAYPOINTS} waypoints"),
        ));
    }
    let bad = |w: &[f64; 2]| !w.iter().all(|v| v.is_finite() && v.abs() <= MAX_COORDINATE_M);
    match waypoints.iter().enumerate().find(|(_, w)| bad(w)) {
        Some((i, w)) => Err(ConfigError::new(
            join(prefix, &format!("waypoints[{i}]")),
            format!("[{}, {}]", crate::error::echo(w[0]), crate::error::echo(w[1])),
            format!("finite coordinates within ±{MAX_COORDINATE_M:e} m"),
        )),
        None => Ok(()),
    }
}

/// Which waypoint is being tracked.
#[derive(Debug, Clone, PartialEq)]
pub struct WaypointTracker {
    waypoints: Vec<[f64; 2]>,
    reach_tolerance_m: f64,
    lookahead_m: f64,
    index: usize,
    /// Where the robot was when the path began: the start of its first segment.
    start: Option<[f64; 2]>,
}

impl WaypointTracker {
    /// A tracker at the first waypoint.
    pub fn new(config: &TrackingConfig) -> Result<Self, ConfigError> {
        config.validate("")?;
        Ok(Self::from_valid(config))
    }

    /// A tracker from settings already validated.
    pub(crate) fn from_valid(config: &TrackingConfig) -> Self {
        Self {
            waypoints: config.waypoints.clone(),
            reach_tolerance_m: config.reach_tolerance_m,
            lookahead_m: config.lookahead_m,
            index: 0,
            start: None,
        }
    }

    /// Replaces the path and starts again at its first waypoint (a new goal). Allocates only
    /// when the new path is longer than any before.
    pub fn set_waypoints(&mut self, waypoints: &[[f64; 2]]) -> Result<(), ConfigError> {
        validate_waypoints(waypoints, "")?;
        self.waypoints.clear();
        self.waypoints.extend_from_slice(waypoints);
        self.index = 0;
        self.start = None;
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

    /// The target after passing every waypoint already reached from `pose`, or `None` when
    /// the path is done: the waypoint itself with no lookahead, else the point
    /// `lookahead_m` along the path ahead of the robot's projection on its segment (never
    /// beyond the last waypoint).
    pub fn advance(&mut self, pose: &Pose2) -> Option<[f64; 2]> {
        let here = [pose.x_m, pose.y_m];
        let start = *self.start.get_or_insert(here);
        while let Some(&w) = self.waypoints.get(self.index) {
            let last = self.index + 1 == self.waypoints.len();
            let pass =
                if last { self.reach_tolerance_m } else { self.reach_tolerance_m.max(self.lookahead_m) };
            if distance(w, here) > pass {
                break;
            }
            self.index += 1;
        }
        let &target = self.waypoints.get(self.index)?;
        if self.lookahead_m == 0.0 {
            return Some(target);
        }
        let from = match self.index.checked_sub(1) {
            Some(i) => self.waypoints.get(i).copied().unwrap_or(start),
            None => start,
        };
        Some(self.carrot(from, here))
    }

    /// The point `lookahead_m` along the path from the projection of `here` on the segment
    /// from `from` to the current waypoint.
    fn carrot(&self, from: [f64; 2], here: [f64; 2]) -> [f64; 2] {
        let mut point = from;
        let mut remaining = self.lookahead_m;
        if let Some(&to) = self.waypoints.get(self.index) {
            let len = distance(from, to);
            if len > 0.0 {
                let u = [(to[0] - from[0]) / len, (to[1] - from[1]) / len];
                let s = ((here[0] - from[0]) * u[0] + (here[1] - from[1]) * u[1]).clamp(0.0, len);
                point = [from[0] + u[0] * s, from[1] + u[1] * s];
            }
        }
        for &next in self.waypoints.iter().skip(self.index) {
            let d = distance(point, next);
            if remaining <= d {
                let f = remaining / d;
                return [point[0] + (next[0] - point[0]) * f, point[1] + (next[1] - point[1]) * f];
            }
            remaining -= d;
            point = next;
        }
        point
    }
}

fn distance(a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] - b[0]).hypot(a[1] - b[1])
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
            lookahead_m: 0.0,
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
    fn the_lookahead_target_slides_along_the_path_and_turns_corners() {
        let mut t = WaypointTracker::new(&TrackingConfig {
            waypoints: vec![[5.0, 0.0], [5.0, 5.0]],
            reach_tolerance_m: 0.1,
            lookahead_m: 1.0,
        })
        .unwrap();
        let at = |x, y| Pose2::new(x, y, 0.0);
        let close = |a: [f64; 2], b: [f64; 2]| distance(a, b) < 1e-12;
        // From the start, 1 m ahead along the first leg; off the path, from the projection.
        assert!(close(t.advance(&at(0.0, 0.0)).unwrap(), [1.0, 0.0]));
        assert!(close(t.advance(&at(2.0, 0.3)).unwrap(), [3.0, 0.0]));
        assert!(close(t.advance(&at(3.5, 0.0)).unwrap(), [4.5, 0.0]));
        assert_eq!(t.index(), 0);
        // Within the lookahead of the corner it is passed; the target is 1 m along the next leg.
        assert!(close(t.advance(&at(4.5, 0.0)).unwrap(), [5.0, 1.0]));
        assert!(close(t.advance(&at(4.9, 0.2)).unwrap(), [5.0, 1.2]));
        assert_eq!(t.index(), 1);
        // The final approach aims at the last waypoint, reached within the tolerance.
        assert!(close(t.advance(&at(5.0, 4.5)).unwrap(), [5.0, 5.0]));
        assert_eq!(t.advance(&at(5.0, 4.95)), None);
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
