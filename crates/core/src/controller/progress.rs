//! Whether the odometry follows the commands. A pose that stands while the robot is told to
//! drive (a driver that republishes one message, or two cached ones in turn, with fresh
//! stamps and a twist of zero) passes every check of a single pose: it is finite, fresh and
//! no jump. Over a stretch of driving, though, the poses must move near as far as the
//! commands would have: the commanded twist, dead-reckoned, gives where the robot should have
//! got to, and the poses' own net displacement must be at least a quarter of that. A robot
//! that moves makes it whatever its wheels slip (wheel odometry counts the wheels' turns);
//! one that is blocked is better stopped.
//!
//! Net displacements, not progress along the pose's heading: a pose that turned its heading
//! to step back "sideways" showed 74 % progress while it never left a 0.4 m span, and the
//! robot drove 10.5 m blind. A stretch whose commands go nowhere (a goal behind the robot,
//! forwards then back) is not judged, so a lagging robot is not stopped for it.

use crate::model::Pose2;

/// The least driving time judged at once, s: a wheel controller's lag (tenths of a second)
/// many times over.
pub const PROGRESS_WINDOW_S: f64 = 2.0;

/// The least commanded path, and the least commanded displacement, judged, m: at a crawl a
/// centimetre of noise would be a large share. A slow robot is judged over a longer stretch
/// (up to [`PROGRESS_MAX_S`]) until its commands make this much: at the 0.1 m/s floor a
/// frozen odometry used to never be judged.
pub const PROGRESS_MIN_M: f64 = 0.4;

/// How straight the commands of a stretch must be to judge it: their net displacement over
/// their path.
pub const PROGRESS_MIN_STRAIGHT: f64 = 0.75;

/// The least commanded turn judged when the commands are not straight, rad.
pub const PROGRESS_MIN_TURN_RAD: f64 = 1.0;

/// The longest stretch of driving looked back over, s.
pub const PROGRESS_MAX_S: f64 = 8.0;

/// The least share of the commanded displacement the poses must show: a robot accelerating
/// from rest behind a lagging wheel controller shows more than half.
pub const PROGRESS_MIN_FRACTION: f64 = 0.25;

/// Why the odometry is taken as not following: what it showed of what was commanded.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NoProgress {
    /// How far the commands, dead-reckoned, would have taken the robot, m.
    pub commanded_m: f64,
    /// How far the poses moved over the same stretch the way the commands went, m (negative:
    /// the other way).
    pub shown_m: f64,
    /// How far the commands turned the robot over the stretch, rad.
    pub commanded_turn_rad: f64,
    /// How far the poses' heading turned, rad.
    pub shown_turn_rad: f64,
    /// Driving time of the stretch, s.
    pub over_s: f64,
}

/// Driving is summed a tenth of a second at a time, and the stretch judged at each tenth.
const SLOT_S: f64 = 0.1;
const SLOTS: usize = 86;

/// How late the poses may follow the commands, in slots (0, 0.2 and 0.5 s): a robot is behind
/// only if it is at each. A first-order lag of 0.5 s, or a dead time of 0.6 s, was stopped at a
/// goal behind it when the poses were held to the commands at once; held to them 0.5 s late,
/// a robot that follows at once was.
const LAGS_SLOTS: [usize; 3] = [0, 2, 5];

/// A tenth of a second of driving: the commanded motion in the frame of its start, and the
/// pose then.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
struct Slot {
    began_s: f64,
    driven_s: f64,
    path_m: f64,
    moved_m: [f64; 2],
    turned_rad: f64,
    /// The turn the poses showed, rad (their headings' steps, summed).
    shown_turn_rad: f64,
    pose: Option<Pose2>,
}

/// The commands and poses over the last [`PROGRESS_MAX_S`] of driving. Ticks that do not
/// drive (a stop, a hold) add nothing and clear nothing: stops of 0.6 s in every 1.6 s used
/// to clear the stretch each time, and a frozen odometry was never judged.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ProgressWatch {
    slot: Option<Slot>,
    /// Closed slots: a ring, `next` the one to write, `filled` of them in use.
    closed: [Slot; SLOTS],
    filled: usize,
    next: usize,
    last_pose: Option<Pose2>,
}

impl Default for ProgressWatch {
    fn default() -> Self {
        Self { slot: None, closed: [Slot::default(); SLOTS], filled: 0, next: 0, last_pose: None }
    }
}

impl ProgressWatch {
    /// A pose taken.
    pub fn pose(&mut self, pose: Pose2) {
        if let (Some(last), Some(slot)) = (self.last_pose, self.slot.as_mut()) {
            let d = pose.theta_rad - last.theta_rad;
            slot.shown_turn_rad += d.sin().atan2(d.cos());
        }
        self.last_pose = Some(pose);
    }

    /// At `t_s`, the twist (`linear_mps`, `angular_radps`) was commanded for the `step_s`
    /// before. Each tenth of a second, the stretch back to [`PROGRESS_WINDOW_S`] of driving
    /// and [`PROGRESS_MIN_M`] of commanded path is judged.
    pub fn driven(
        &mut self,
        t_s: f64,
        linear_mps: f64,
        angular_radps: f64,
        step_s: f64,
    ) -> Option<NoProgress> {
        let pose = self.last_pose;
        let slot = self.slot.get_or_insert(Slot { began_s: t_s, pose, ..Slot::default() });
        let (sin, cos) = slot.turned_rad.sin_cos();
        slot.moved_m[0] += linear_mps * step_s * cos;
        slot.moved_m[1] += linear_mps * step_s * sin;
        slot.turned_rad += angular_radps * step_s;
        slot.path_m += linear_mps.abs() * step_s;
        slot.driven_s += step_s;
        if t_s - slot.began_s < SLOT_S - 1e-9 {
            return None;
        }
        let closed = self.slot.replace(Slot { began_s: t_s, pose, ..Slot::default() })?;
        if let Some(place) = self.closed.get_mut(self.next) {
            *place = closed;
        }
        self.next = (self.next + 1) % SLOTS;
        self.filled = (self.filled + 1).min(SLOTS);
        self.judge()
    }

    /// The newest slots back to the stretch judged: the commanded displacement composed in
    /// the frame of now (its length is the same in any frame), against the poses' own.
    fn judge(&self) -> Option<NoProgress> {
        // A robot's wheels follow tenths of a second late, or at once: behind at every lag.
        let mut verdict = None;
        for lag in LAGS_SLOTS {
            verdict = Some(self.judge_at(lag)?);
        }
        verdict
    }

    /// The commands up to `lag` slots before now against the poses up to now: what they
    /// showed, if they fell behind.
    fn judge_at(&self, lag: usize) -> Option<NoProgress> {
        let (mut commanded, mut turned) = ([0.0f64; 2], 0.0f64);
        let (mut path_m, mut over_s) = (0.0, 0.0);
        for back in 1 + lag..=self.filled {
            let slot = self.closed.get((self.next + SLOTS - back) % SLOTS)?;
            turned += slot.turned_rad;
            let (sin, cos) = (-turned).sin_cos();
            commanded[0] += cos * slot.moved_m[0] - sin * slot.moved_m[1];
            commanded[1] += sin * slot.moved_m[0] + cos * slot.moved_m[1];
            (path_m, over_s) = (path_m + slot.path_m, over_s + slot.driven_s);
            if over_s < PROGRESS_WINDOW_S - 1e-9
                || (path_m < PROGRESS_MIN_M && turned.abs() < PROGRESS_MIN_TURN_RAD)
            {
                continue;
            }
            // The poses from the lag after the commands' first slot began: that slot's
            // commands showed then.
            let poses = (1..=back - lag).filter_map(|b| self.closed.get((self.next + SLOTS - b) % SLOTS));
            let shown_turn: f64 = poses.map(|s| s.shown_turn_rad).sum();
            let from = self.closed.get((self.next + SLOTS - (back - lag)) % SLOTS)?.pose?;
            let to = self.last_pose?;
            let commanded_m = commanded[0].hypot(commanded[1]);
            let (dx, dy) = (to.x_m - from.x_m, to.y_m - from.y_m);
            let (behind, shown_m) =
                if commanded_m >= PROGRESS_MIN_M && commanded_m >= PROGRESS_MIN_STRAIGHT * path_m {
                    // The commanded displacement in the world: from its end's frame to its
                    // start's (the turn between), then by the heading the odometry had then.
                    let (sin, cos) = (turned + from.theta_rad).sin_cos();
                    let toward =
                        [cos * commanded[0] - sin * commanded[1], sin * commanded[0] + cos * commanded[1]];
                    let shown_m = (dx * toward[0] + dy * toward[1]) / commanded_m;
                    (shown_m < PROGRESS_MIN_FRACTION * commanded_m, shown_m)
                } else if turned.abs() >= PROGRESS_MIN_TURN_RAD {
                    // Commands that turn (a frozen heading that the tracker keeps steering at
                    // circled the robot blind): the poses must turn with them.
                    let shown = shown_turn * turned.signum();
                    (shown < PROGRESS_MIN_FRACTION * turned.abs(), dx.hypot(dy))
                } else {
                    // Commands that turn back on themselves (a goal behind): not judged, as a
                    // robot a few tenths late is then near where it started, honestly.
                    return None;
                };
            let verdict = NoProgress {
                commanded_m,
                shown_m,
                commanded_turn_rad: turned,
                shown_turn_rad: shown_turn,
                over_s,
            };
            return behind.then_some(verdict);
        }
        None
    }

    /// A new stretch: after a hold that a new path ends, or an odometry reset.
    pub fn clear(&mut self) {
        (self.slot, self.filled) = (None, 0);
    }

    /// The odometry began again (a reset): the last pose is no base for a displacement.
    pub fn forget_pose(&mut self) {
        self.last_pose = None;
        self.clear();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Ticks at 100 Hz commanding `twist(t)` for `seconds`, a pose every other tick from
    /// `pose_at`; the times at which it was judged stuck.
    fn drive(
        twist: impl Fn(f64) -> (f64, f64),
        seconds: f64,
        pose_at: impl Fn(f64) -> Pose2,
    ) -> Vec<(f64, NoProgress)> {
        let mut watch = ProgressWatch::default();
        let mut verdicts = Vec::new();
        for k in 0..(seconds * 100.0) as u32 {
            let t = f64::from(k) * 0.01;
            if k % 2 == 0 {
                watch.pose(pose_at(t));
            }
            let (v, w) = twist(t);
            verdicts.extend(watch.driven(t, v, w, 0.01).map(|n| (t, n)));
        }
        verdicts
    }

    fn ahead(v: f64) -> impl Fn(f64) -> (f64, f64) {
        move |_| (v, 0.0)
    }

    #[test]
    fn a_robot_that_follows_passes() {
        // 0.3 s behind at 1 m/s; in a circle of 2 m; backwards; 0.5 s behind, told to turn back.
        assert!(drive(ahead(1.0), 10.0, |t| Pose2::new((t - 0.3).max(0.0), 0.0, 0.0)).is_empty());
        let circle = |t: f64| Pose2::new(2.0 * (t / 2.0).sin(), 2.0 - 2.0 * (t / 2.0).cos(), t / 2.0);
        assert!(drive(|_| (1.0, 0.5), 10.0, circle).is_empty());
        assert!(drive(ahead(-0.5), 10.0, |t| Pose2::new(-0.5 * t, 0.0, 0.0)).is_empty());
        let back = |t: f64| if t < 3.0 { 1.0 } else { -1.0 };
        let lagging = |t: f64| {
            let x = |t: f64| if t < 3.0 { t } else { 6.0 - t };
            Pose2::new(x((t - 0.5).max(0.0)), 0.0, 0.0)
        };
        assert!(drive(|t| (back(t), 0.0), 8.0, lagging).is_empty());
        // From rest at 1 m/s², 0.5 s late.
        let accel = |t: f64| (t.min(1.0), 0.0);
        let late =
            |t: f64| Pose2::new(0.5 * (t - 0.5).clamp(0.0, 1.0).powi(2) + (t - 1.5).max(0.0), 0.0, 0.0);
        assert!(drive(accel, 6.0, late).is_empty());
    }

    #[test]
    fn poses_that_go_nowhere_are_caught() {
        // Frozen: at the first stretch of 2 s, the lag (0.5 s) after it.
        let frozen = drive(ahead(1.0), 2.7, |_| Pose2::new(3.0, 1.0, 0.5));
        let (t, n) = frozen.first().copied().expect("caught");
        assert!(t < 2.55 && n.shown_m == 0.0 && (n.commanded_m - 2.0).abs() < 0.02, "{t} {n:?}");
        // Two poses in turn 0.2 m apart; forwards then back within 0.4 m, the heading turned
        // to make the way back "sideways" (it showed 74 % progress along the heading).
        let pair = |t: f64| Pose2::new(if (t * 50.0).round() as i64 % 2 == 0 { 0.0 } else { 0.2 }, 0.0, 0.0);
        assert!(!drive(ahead(1.0), 2.7, pair).is_empty());
        let sly = |t: f64| {
            let phase = t % 0.8;
            let x = if phase < 0.4 { phase } else { 0.8 - phase };
            Pose2::new(x, 0.0, if phase < 0.4 { 0.0 } else { std::f64::consts::FRAC_PI_2 })
        };
        assert!(!drive(ahead(1.0), 2.7, sly).is_empty());
        // Going backwards when told forwards.
        assert!(!drive(ahead(1.0), 2.7, |t| Pose2::new(-t, 0.0, 0.0)).is_empty());
        // Told to circle (the tracker steering at a heading that never changes, which circled
        // the robot blind), or to turn in place, with the poses frozen; turning in place as
        // told passes.
        assert!(!drive(|_| (0.45, 2.5), 2.7, |_| Pose2::default()).is_empty());
        assert!(!drive(|_| (0.0, 1.0), 2.7, |_| Pose2::default()).is_empty());
        let spin = |t: f64| Pose2::new(0.0, 0.0, (t - 0.2).max(0.0).sin().atan2((t - 0.2).max(0.0).cos()));
        assert!(drive(|_| (0.0, 1.0), 10.0, spin).is_empty());
    }

    #[test]
    fn a_slow_robot_is_judged_over_a_longer_stretch_and_a_crawl_not_at_all() {
        // At the 0.1 m/s floor: 0.4 m commanded after 4 s, and the lag.
        let floor = drive(ahead(0.1), 6.0, |_| Pose2::default());
        assert!(floor.first().is_some_and(|(t, _)| (4.4..4.7).contains(t)), "{floor:?}");
        // Below 0.4 m in 8 s: never.
        assert!(drive(ahead(0.04), 12.0, |_| Pose2::default()).is_empty());
    }

    #[test]
    fn stops_between_stretches_of_driving_do_not_hide_a_freeze() {
        // 1 s driving, 0.6 s stopped (no tick drives then), frozen throughout: stretches used
        // to start over at each stop and none was ever judged.
        let mut watch = ProgressWatch::default();
        let mut caught = None;
        for k in 0..2000u32 {
            let t = f64::from(k) * 0.01;
            watch.pose(Pose2::default());
            if t % 1.6 < 1.0 && watch.driven(t, 1.0, 0.0, 0.01).is_some() {
                caught = caught.or(Some(t));
            }
        }
        assert!(caught.is_some_and(|t| t < 4.5), "{caught:?}");
    }
}
