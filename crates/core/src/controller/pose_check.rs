//! Which odometry poses the controller takes: finite, within the bound of a coordinate, not
//! stamped before the last, and not a jump no robot makes. The odometry frame is continuous
//! (REP 105: "the pose of a mobile platform in the odom frame ... is guaranteed to be
//! continuous"); a pose that leaps from the last is a fault, or a reset of the odometry,
//! which keeps going from where it leapt to. A jump is refused; a new track that stays
//! consistent for [`RESET_PROBATION_S`] is taken as a reset, which the caller must hear of
//! (a path in the old odometry is meaningless in the new one).

use crate::model::Pose2;
use crate::tracking::MAX_COORDINATE_M;

/// Distance a pose may move beyond what `2·V_lim` covers in the time from the last one, m:
/// odometry noise and an EKF's corrections, which are centimetres, with room to spare.
pub const JUMP_SLACK_M: f64 = 0.5;

/// The longest time between two poses that widens the allowance, s: past it (the watchdog's
/// 0.5 s) the robot has been stopped and cannot have gone farther. Without the cap a 3 s
/// silence allowed 12.5 m, and an odometry restarted from its origin 4.7 m away was taken as
/// motion, the old goal driven in the new odometry.
pub const MAX_GAP_S: f64 = 0.5;

/// How long a new track after a jump must stay consistent to be taken as an odometry reset,
/// s: longer than the watchdog's default pose timeout (0.5 s), so the robot has stopped
/// before the new track is taken; short enough that a reset costs a pause, not the mission.
pub const RESET_PROBATION_S: f64 = 1.0;

/// How often a pose taken is kept for the check over longer spans, s, and how many are kept
/// (1.6 s of them). A jump split into steps each within the allowance of one message (2 m in
/// 4 to 20 steps at 50 Hz) was never a jump: from a pose a few tenths of a second before, the
/// whole of it is beyond what the robot covers.
pub const HISTORY_PERIOD_S: f64 = 0.1;
const HISTORY_LEN: usize = 16;

/// A pose kept for the check over longer spans.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Kept {
    t_s: f64,
    pose: Pose2,
    /// `V_lim` at the time, m/s.
    v_lim_mps: f64,
    /// The sine and cosine of its heading, computed once: 16 poses kept, checked at every
    /// pose taken.
    sin_cos: (f64, f64),
    /// The most the heading has turned from this pose's since, either way, rad.
    turned_rad: f64,
}

/// What became of a pose.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PoseVerdict {
    /// Taken, with the speed it implies from the last pose (if time passed between them).
    Taken(Option<f64>),
    /// Refused: not finite, beyond the bound, or stamped before the last.
    Rejected,
    /// Refused: this far from the last pose taken, m, farther than the robot can have gone.
    Jump(f64),
    /// Taken as the first pose of a reset odometry, after a consistent new track.
    Reset,
}

impl PoseVerdict {
    /// The pose is now the controller's (taken, or the first of a reset odometry).
    pub fn taken(self) -> bool {
        matches!(self, PoseVerdict::Taken(_) | PoseVerdict::Reset)
    }
}

/// Heading a pose may turn beyond what the wheels' fastest turn covers, rad (0.5 rad, 29°:
/// an IMU-fused heading's corrections, with room).
pub const YAW_SLACK_RAD: f64 = 0.5;

/// The last pose taken, and the track a jump may be starting.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PoseTrack {
    /// The robot's track width, m, for the fastest it can turn (`None`: headings unchecked).
    track_width_m: Option<f64>,
    last: Option<(f64, Pose2)>,
    /// Poses taken, one per [`HISTORY_PERIOD_S`]: a ring, `next` the slot to write.
    history: [Option<Kept>; HISTORY_LEN],
    next: usize,
    /// Since a jump: the last pose of the new track and when the track began.
    candidate: Option<(f64, Pose2, f64)>,
}

impl Default for PoseTrack {
    fn default() -> Self {
        Self { track_width_m: None, last: None, history: [None; HISTORY_LEN], next: 0, candidate: None }
    }
}

impl PoseTrack {
    /// A track that checks headings too, for a robot of `track_width_m`: it turns at most
    /// `2·V_lim/w` (one wheel at `V_lim` forward, the other back). A heading that jumps
    /// 90° or 180° in one message was taken, and the robot turned with it.
    pub fn with_track_width(track_width_m: f64) -> Self {
        Self { track_width_m: Some(track_width_m), ..Self::default() }
    }

    /// The last pose taken, with its stamp.
    pub fn last(&self) -> Option<(f64, Pose2)> {
        self.last
    }

    /// Judges `pose` at `t_s` with `v_lim_mps` the fastest the robot drives: a non-finite
    /// pose or stamp, a position beyond ±[`MAX_COORDINATE_M`] (1000 km from the odometry's
    /// origin, where no goal can be either) or a stamp before the last is rejected; one
    /// farther from the last than `2·V_lim` covers, plus [`JUMP_SLACK_M`], is a jump.
    pub fn intake(&mut self, t_s: f64, pose: Pose2, v_lim_mps: f64) -> PoseVerdict {
        let stale = self.last.is_some_and(|(last, _)| t_s < last);
        let absurd = pose.x_m.abs() > MAX_COORDINATE_M || pose.y_m.abs() > MAX_COORDINATE_M;
        if !t_s.is_finite() || !pose.is_finite() || absurd || stale {
            return PoseVerdict::Rejected;
        }
        let track = self.track_width_m;
        let reach = |from_t: f64, from: Pose2| {
            let dt = (t_s - from_t).clamp(0.0, MAX_GAP_S);
            distance(pose, from) <= JUMP_SLACK_M + 2.0 * v_lim_mps * dt
                && track.is_none_or(|w| turn(pose, from) <= YAW_SLACK_RAD + 2.0 * (2.0 * v_lim_mps / w) * dt)
        };
        let Some((last_t, last)) = self.last else {
            self.take(t_s, pose, v_lim_mps);
            return PoseVerdict::Taken(None);
        };
        // A pose that follows the track a jump began, and is nearer it than the old one, is
        // that track's: the allowance from the last pose taken grows with the time since, and
        // a jump of 0.7 to 2 m used to be taken back as ordinary motion within 0.4 s.
        if let Some((cand_t, cand, since)) = self.candidate
            && t_s >= cand_t
            && reach(cand_t, cand)
            && distance(pose, cand) < distance(pose, last)
        {
            if t_s - since >= RESET_PROBATION_S {
                self.candidate = None;
                self.history = [None; HISTORY_LEN];
                self.take(t_s, pose, v_lim_mps);
                return PoseVerdict::Reset;
            }
            self.candidate = Some((t_s, pose, since));
            return PoseVerdict::Jump(distance(pose, last));
        }
        if reach(last_t, last) && self.within_history(t_s, pose, v_lim_mps) {
            self.candidate = None;
            let speed = self.speed_since_kept(t_s, pose);
            self.take(t_s, pose, v_lim_mps);
            return PoseVerdict::Taken(speed);
        }
        self.candidate = Some((t_s, pose, t_s));
        PoseVerdict::Jump(distance(pose, last))
    }
}

impl PoseTrack {
    /// `pose` is the last taken, and kept in the history if the newest kept is a period old.
    fn take(&mut self, t_s: f64, pose: Pose2, v_lim_mps: f64) {
        self.last = Some((t_s, pose));
        for kept in self.history.iter_mut().flatten() {
            kept.turned_rad = kept.turned_rad.max(turn(pose, kept.pose));
        }
        let newest = self.history.get((self.next + HISTORY_LEN - 1) % HISTORY_LEN).copied().flatten();
        if newest.is_none_or(|k| t_s - k.t_s >= HISTORY_PERIOD_S)
            && let Some(slot) = self.history.get_mut(self.next)
        {
            *slot = Some(Kept { t_s, pose, v_lim_mps, sin_cos: pose.theta_rad.sin_cos(), turned_rad: 0.0 });
            self.next = (self.next + 1) % HISTORY_LEN;
        }
    }

    /// The speed from the newest pose kept at least [`HISTORY_PERIOD_S`] before `t_s`, m/s
    /// (`None` before there is one). Not over one message's step: stamps squeezed together
    /// (a burst delivered at once, mapped onto the node's clock) made 5 mm in 2 ms a speed of
    /// 2.5 m/s, which loosened the anti-windup bound and held the window as a start or stop.
    fn speed_since_kept(&self, t_s: f64, pose: Pose2) -> Option<f64> {
        let base = self
            .history
            .iter()
            .flatten()
            .filter(|k| t_s - k.t_s >= HISTORY_PERIOD_S - 1e-9)
            .max_by(|a, b| a.t_s.total_cmp(&b.t_s))?;
        Some(distance(pose, base.pose) / (t_s - base.t_s))
    }

    /// `pose` at `t_s` is within `2·V_lim·dt` of every pose kept, plus [`JUMP_SLACK_M`], with
    /// the larger `V_lim` of then and now. With headings checked (a differential drive, which
    /// cannot move sideways), its offset across a kept pose's heading is also at most that
    /// path's length times the sine of the most the heading turned since, plus the slack:
    /// a 2 m jump sideways in 20 steps at 5 m/s was within `2·V_lim` (4 m/s), not across it.
    fn within_history(&self, t_s: f64, pose: Pose2, v_lim_mps: f64) -> bool {
        let sideways = self.track_width_m.is_some();
        self.history.iter().flatten().all(|k| {
            let path_m = 2.0 * v_lim_mps.max(k.v_lim_mps) * (t_s - k.t_s).max(0.0);
            let (sin, cos) = k.sin_cos;
            let across_m = ((pose.y_m - k.pose.y_m) * cos - (pose.x_m - k.pose.x_m) * sin).abs();
            // The sine only when the offset is beyond the slack: rarely, so the check costs
            // no transcendental per kept pose on a straight drive.
            let across_ok = || {
                let turned = k.turned_rad.max(turn(pose, k.pose)).min(std::f64::consts::FRAC_PI_2);
                across_m <= JUMP_SLACK_M || across_m <= JUMP_SLACK_M + path_m * turned.sin()
            };
            distance(pose, k.pose) <= JUMP_SLACK_M + path_m && (!sideways || across_ok())
        })
    }
}

/// The angle between two poses' headings, rad, in [0, π]: wrapped only when beyond π (a
/// heading difference is nearly always within it, and `atan2(sin, cos)` per kept pose was
/// most of a tick).
fn turn(a: Pose2, b: Pose2) -> f64 {
    let d = (a.theta_rad - b.theta_rad).abs();
    if d <= std::f64::consts::PI { d } else { crate::model::wrap_angle(d).abs() }
}

/// The distance between two poses' positions, m (coordinates are within
/// ±[`MAX_COORDINATE_M`], so the squares cannot overflow: no `hypot` needed).
fn distance(a: Pose2, b: Pose2) -> f64 {
    let (dx, dy) = (a.x_m - b.x_m, a.y_m - b.y_m);
    (dx * dx + dy * dy).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::FRAC_PI_2;

    fn at(x_m: f64) -> Pose2 {
        Pose2::new(x_m, 0.0, 0.0)
    }

    #[test]
    fn a_robot_driving_at_its_top_speed_is_taken_with_its_speed() {
        let mut track = PoseTrack::default();
        assert_eq!(track.intake(0.0, at(0.0), 1.0), PoseVerdict::Taken(None));
        for k in 1..100 {
            let t = f64::from(k) * 0.02;
            let verdict = track.intake(t, at(t), 1.0);
            // A speed once a pose kept is a tenth of a second old.
            if k < 5 {
                assert_eq!(verdict, PoseVerdict::Taken(None), "at {t}");
                continue;
            }
            let PoseVerdict::Taken(Some(v)) = verdict else { panic!("{verdict:?} at {t}") };
            assert!((v - 1.0).abs() < 1e-9);
        }
    }

    #[test]
    fn squeezed_stamps_make_no_speed_spike() {
        // 0.5 m/s at 50 Hz, delivered in pairs whose stamps are 2 ms apart (a burst mapped onto
        // the node's clock): over one step, 1 cm in 2 ms read 5 m/s.
        let mut track = PoseTrack::with_track_width(0.5);
        let mut speeds = Vec::new();
        for k in 0..200 {
            let pair_t = f64::from(k / 2) * 0.04;
            let t = pair_t + if k % 2 == 1 { 0.002 } else { 0.0 };
            let x = 0.5 * f64::from(k) * 0.02;
            match track.intake(t, at(x), 1.0) {
                PoseVerdict::Taken(Some(v)) => speeds.push(v),
                PoseVerdict::Taken(None) => {}
                other => panic!("{other:?} at {t}"),
            }
        }
        let peak = speeds.iter().copied().fold(0.0, f64::max);
        let low = speeds.iter().copied().fold(f64::INFINITY, f64::min);
        assert!(speeds.len() > 150 && peak < 0.7 && low > 0.35, "{low}–{peak} over {}", speeds.len());
    }

    #[test]
    fn a_jump_is_refused_and_a_lone_one_never_becomes_a_reset() {
        let mut track = PoseTrack::default();
        track.intake(0.0, at(0.0), 1.0);
        // 10 m in 20 ms at V_lim 1 m/s: refused. The old track goes on and is taken.
        assert_eq!(track.intake(0.02, at(10.0), 1.0), PoseVerdict::Jump(10.0));
        assert!(matches!(track.intake(0.04, at(0.04), 1.0), PoseVerdict::Taken(_)));
        // Alternating between the two for 5 s never makes the jump a reset.
        for k in 3..250 {
            let t = f64::from(k) * 0.02;
            let x = if k % 2 == 0 { 0.04 } else { 10.0 };
            assert_ne!(track.intake(t, at(x), 1.0), PoseVerdict::Reset, "at {t}");
        }
    }

    #[test]
    fn a_new_track_that_holds_for_the_probation_is_a_reset() {
        let mut track = PoseTrack::default();
        track.intake(0.0, at(5.0), 1.0);
        let mut reset_at = None;
        for k in 1..100 {
            let t = f64::from(k) * 0.02;
            // The odometry is reset to 0 and the robot stands there.
            if track.intake(t, at(0.0), 1.0) == PoseVerdict::Reset {
                reset_at = Some(t);
                break;
            }
        }
        let t = reset_at.expect("taken as a reset");
        assert!((t - 0.02 - RESET_PROBATION_S).abs() < 0.021, "{t}");
        assert_eq!(track.last(), Some((t, at(0.0))));
    }

    #[test]
    fn a_small_jump_that_goes_on_from_where_it_leapt_is_never_taken_back_as_motion() {
        // 0.7 m to 2 m at 50 Hz, V_lim 2 m/s, the robot driving on at 0.5 m/s: the jumped
        // track used to be taken as ordinary motion once the allowance from the last pose
        // taken had grown past the jump (within 0.4 s), and the robot never stopped.
        for jump in [0.7, 1.0, 2.0, -2.0] {
            let mut track = PoseTrack::default();
            for k in 0..50 {
                let t = f64::from(k) * 0.02;
                assert!(track.intake(t, at(0.5 * t), 2.0).taken());
            }
            let mut verdicts = Vec::new();
            for k in 50..150 {
                let t = f64::from(k) * 0.02;
                verdicts.push((t, track.intake(t, at(0.5 * t + jump), 2.0)));
            }
            let first_taken = verdicts.iter().find(|(_, v)| v.taken()).expect("a reset in the end");
            assert_eq!(first_taken.1, PoseVerdict::Reset, "jump {jump}: {first_taken:?}");
            assert!(first_taken.0 >= 1.0 + RESET_PROBATION_S - 1e-9, "jump {jump}: {first_taken:?}");
        }
    }

    #[test]
    fn an_odometry_restarted_after_a_silence_is_a_jump_then_a_reset() {
        // Driving at 1 m/s to x = 5.7, 3 s of silence, then the odometry starts again from its
        // origin: taken as motion before (the allowance had grown to 12.5 m).
        let mut track = PoseTrack::default();
        for k in 0..285 {
            let t = f64::from(k) * 0.02;
            track.intake(t, at(t), 2.0);
        }
        let restart = 5.7 + 3.0;
        assert!(matches!(track.intake(restart, at(0.0), 2.0), PoseVerdict::Jump(d) if d > 5.0));
        let reset = (1..100)
            .map(|k| restart + f64::from(k) * 0.02)
            .find(|&t| track.intake(t, at(0.0), 2.0) == PoseVerdict::Reset);
        assert!(reset.is_some_and(|t| t - restart >= RESET_PROBATION_S - 1e-9), "{reset:?}");
    }

    #[test]
    fn a_jump_split_into_steps_is_a_jump_then_a_reset() {
        // 2 m sideways in 4, 8 or 20 steps at 50 Hz, each step within one message's allowance
        // (0.5 m + 2·V_lim·20 ms), the robot driving on at 0.5 m/s: with V_lim 1 m/s by the
        // distance alone; with V_lim 2 m/s (20 steps is 5 m/s, within 2·V_lim) by the offset
        // across the heading, which a differential drive cannot make.
        let tracks = [(PoseTrack::default(), 1.0), (PoseTrack::with_track_width(0.5634), 2.0)];
        for (steps, (fresh, v_lim)) in [4, 8, 20].into_iter().flat_map(|n| tracks.map(|t| (n, t))) {
            let mut track = fresh;
            for k in 0..50 {
                let t = f64::from(k) * 0.02;
                assert!(track.intake(t, at(0.5 * t), v_lim).taken());
            }
            let mut verdicts = Vec::new();
            for k in 50..200 {
                let t = f64::from(k) * 0.02;
                let y = 2.0 * (f64::from(k - 49) / f64::from(steps)).min(1.0);
                verdicts.push((k, track.intake(t, Pose2::new(0.5 * t, y, 0.0), v_lim)));
            }
            let jumped = verdicts.iter().find(|(_, v)| matches!(v, PoseVerdict::Jump(_)));
            assert!(jumped.is_some_and(|(k, _)| k - 49 <= steps), "{steps} steps, {v_lim}: {jumped:?}");
            let first_taken = verdicts.iter().skip_while(|(_, v)| v.taken()).find(|(_, v)| v.taken());
            assert!(matches!(first_taken, Some((_, PoseVerdict::Reset))), "{steps}: {first_taken:?}");
        }
    }

    #[test]
    fn a_robot_turning_hard_or_changing_lanes_is_taken() {
        let mut track = PoseTrack::with_track_width(0.5634);
        for k in 0..500 {
            let t = f64::from(k) * 0.02;
            assert!(track.intake(t, Pose2::new(t.sin(), 1.0 - t.cos(), t), 1.0).taken(), "circle at {t}");
        }
        // 2 m to the side in 2 s at 1 m/s ahead (1.86 m/s at the steepest), and back.
        let mut track = PoseTrack::with_track_width(0.5634);
        for k in 0..400 {
            let t = f64::from(k) * 0.02;
            let (y, dy) = (1.0 - (FRAC_PI_2 * t).cos(), FRAC_PI_2 * (FRAC_PI_2 * t).sin());
            assert!(track.intake(t, Pose2::new(t, y, dy.atan2(1.0)), 2.0).taken(), "lane change at {t}");
        }
        // Sliding sideways at 0.2 m/s on a slope for 5 s while driving at 0.5 m/s.
        let mut track = PoseTrack::with_track_width(0.5634);
        for k in 0..250 {
            let t = f64::from(k) * 0.02;
            assert!(track.intake(t, Pose2::new(0.5 * t, 0.2 * t, 0.0), 1.0).taken(), "slide at {t}");
        }
    }

    #[test]
    fn a_heading_that_jumps_is_a_jump() {
        // A J100's width, V_lim 2 m/s: at most 14.2 rad/s, 0.28 rad in 20 ms plus 0.5.
        for turn in [std::f64::consts::FRAC_PI_2, std::f64::consts::PI, -std::f64::consts::PI] {
            let mut track = PoseTrack::with_track_width(0.5634);
            for k in 0..50 {
                let t = f64::from(k) * 0.02;
                assert!(track.intake(t, Pose2::new(0.5 * t, 0.0, 0.0), 2.0).taken());
            }
            let v = track.intake(1.0, Pose2::new(0.5, 0.0, turn), 2.0);
            assert!(matches!(v, PoseVerdict::Jump(_)), "{turn}: {v:?}");
        }
        // Turning in place at 3 rad/s, and across ±π, is taken.
        let mut track = PoseTrack::with_track_width(0.5634);
        for k in 0..200 {
            let t = f64::from(k) * 0.02;
            let theta =
                (3.0 * t + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU) - std::f64::consts::PI;
            assert!(track.intake(t, Pose2::new(0.0, 0.0, theta), 2.0).taken(), "at {t}");
        }
    }

    #[test]
    fn absurd_stale_and_non_finite_poses_are_refused() {
        let mut track = PoseTrack::default();
        assert_eq!(track.intake(0.0, at(1e300), 1.0), PoseVerdict::Rejected);
        assert_eq!(track.intake(0.0, at(f64::NAN), 1.0), PoseVerdict::Rejected);
        assert_eq!(track.intake(f64::INFINITY, at(0.0), 1.0), PoseVerdict::Rejected);
        track.intake(1.0, at(0.0), 1.0);
        assert_eq!(track.intake(0.5, at(0.0), 1.0), PoseVerdict::Rejected);
    }
}
