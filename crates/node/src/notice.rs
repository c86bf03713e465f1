//! What the operator should hear of: the task's notices, each a plain value (nothing to
//! allocate on the control path: the log's writer formats them), and their words.

use lqri_core::GravityFault;

use crate::graph::OutputMatch;

/// Something the operator should hear of (on stderr, in the log).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Notice {
    /// The state changed to this.
    State(&'static str),
    /// The IMU's vertical acceleration contradicts `imu.gravity`.
    Gravity(GravityFault),
    /// The IMU's measured rate is more than 5 % off `ratio.fs_hz`.
    Rate {
        /// Measured, Hz.
        measured_hz: f64,
        /// Configured, Hz.
        configured_hz: f64,
    },
    /// A goal replaced the path.
    Goal([f64; 2]),
    /// A goal came before any odometry: it waits for the first, to check its frame.
    GoalPending,
    /// A goal was refused, and counted.
    GoalRefused(GoalRefusal),
    /// Limit mode has had no odometry for 2 s: without the measured speed the anti-windup
    /// keeps the limit from rising.
    NoOdometry,
    /// A speed limit from the other source that is not a finite non-negative number: ignored.
    BadExternalLimit,
    /// The node's clock went back by this many seconds (a simulation reset, a bag played
    /// again): the controller started over.
    ClockBack(f64),
    /// For a few seconds nobody took the output: no subscriber of its type on its topic.
    Output(OutputNotice),
    /// The odometry's frame changed: the path (in the old frame) is dropped, the robot held.
    FrameChanged,
    /// A pose this far from the last, m, farther than the robot can have gone: refused, with
    /// those after it, until the odometry comes back or holds there as a reset.
    PoseJump(f64),
    /// The odometry held its new track after a jump: taken as a reset, the path dropped.
    OdometryReset,
    /// Simulated time has stood longer than the watchdog allows: a stop was published.
    ClockStalled,
    /// IMU messages say they have no linear acceleration (covariance[0] = −1): rejected.
    ImuUnprovided,
    /// The odometry did not follow the commands: the robot holds until a new goal.
    NoProgress(lqri_core::NoProgress),
}

/// What [`Notice::Output`] says: the verdict and the names to tell it with.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct OutputNotice {
    /// No subscriber at all, or subscribers of the other command type only.
    pub verdict: OutputMatch,
    /// The output's field (`ros.topics.cmd_vel`).
    pub field: &'static str,
    /// The type the node publishes.
    pub ours: &'static str,
    /// The other command type, and the setting that picks it (track mode).
    pub other: Option<(&'static str, &'static str)>,
}

impl std::fmt::Display for OutputNotice {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match (self.verdict, self.other) {
            (OutputMatch::OtherType, Some((other, fix))) => write!(
                f,
                "error: the subscribers of {} take {other}, not the {} this node publishes: the robot \
                 ignores every command; set {fix}",
                self.field, self.ours
            ),
            _ => write!(
                f,
                "warning: nobody subscribes to {} with {}: is the robot (or Nav2) listening there?",
                self.field, self.ours
            ),
        }
    }
}

impl Notice {
    /// How many kinds of notice there are: one step can raise each once.
    pub const KINDS: usize = 16;
}

impl std::fmt::Display for Notice {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Notice::State(s) => write!(f, "state: {s}"),
            Notice::Gravity(g) => write!(f, "{}", describe_gravity(g)),
            Notice::Rate { measured_hz, configured_hz } => write!(
                f,
                "warning: the IMU arrives at {measured_hz:.1} Hz but controller.ratio.fs_hz = {configured_hz} Hz: \
                 set it to the IMU's rate"
            ),
            Notice::Goal(g) => write!(f, "goal ({:.2}, {:.2}) m", g[0], g[1]),
            Notice::GoalPending => {
                write!(f, "goal waits for the first odometry message, to check its frame against it")
            }
            Notice::GoalRefused(why) => write!(f, "goal refused: {}", why.as_str()),
            Notice::NoOdometry => write!(
                f,
                "warning: no odometry for 2 s: the limit cannot rise without the robot's measured speed \
                 (check ros.topics.odom)"
            ),
            Notice::BadExternalLimit => write!(
                f,
                "warning: a speed limit on ros.topics.speed_limit_in that is not a finite number of at least 0 was ignored"
            ),
            Notice::ClockBack(s) => write!(
                f,
                "the clock went back by {s:.3} s: the controller starts over (the configured path, the \
                 robot held until fresh IMU and odometry arrive)"
            ),
            Notice::Output(o) => write!(f, "{o}"),
            Notice::FrameChanged => write!(
                f,
                "warning: the odometry's header.frame_id changed: the path, in the old frame, is dropped \
                 and the robot held until a goal in the new frame comes"
            ),
            Notice::PoseJump(m) => write!(
                f,
                "warning: the odometry jumped {} m from its last pose, farther than the robot can go: \
                 its poses are refused (the watchdog stops the robot) until it comes back, or holds \
                 the new track for {} s, which is then taken as an odometry reset",
                lqri_core::error::measured(*m, 2),
                lqri_core::controller::pose_check::RESET_PROBATION_S
            ),
            Notice::ClockStalled => write!(
                f,
                "warning: the clock (use_sim_time) has stood longer than the watchdog allows: a stop is \
                 published (a zero command; in limit mode the stop limit, which stays until the clock \
                 moves again), and the node waits for it"
            ),
            Notice::ImuUnprovided => write!(
                f,
                "error: the IMU's messages say they have no linear acceleration \
                 (linear_acceleration_covariance[0] = -1, sensor_msgs/msg/Imu's \"not provided\"): \
                 they are rejected, and the IMU's timeout stops the robot; check ros.topics.imu"
            ),
            Notice::NoProgress(p) => write!(
                f,
                "warning: the odometry moved {} m and turned {} rad where the commands of the last {} s \
                 went {} m and turned {} rad: it does not follow them (a driver republishing one \
                 pose, or two in turn; a robot blocked): the robot holds until a new goal comes",
                lqri_core::error::measured(p.shown_m, 2),
                lqri_core::error::measured(p.shown_turn_rad, 2),
                lqri_core::error::measured(p.over_s, 1),
                lqri_core::error::measured(p.commanded_m, 2),
                lqri_core::error::measured(p.commanded_turn_rad, 2),
            ),
            Notice::OdometryReset => write!(
                f,
                "warning: the odometry held its new track after a jump: taken as a reset; the path, \
                 in the old odometry, is dropped and the robot held until a new goal comes"
            ),
        }
    }
}

/// Why a goal was refused.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum GoalRefusal {
    /// A coordinate is not finite.
    NotFinite,
    /// Outside ±1e6 m.
    OutOfRange,
    /// In a frame other than the odometry's (a goal in `map` taken as `odom` would send the
    /// robot wherever the two frames differ).
    ForeignFrame,
}

impl GoalRefusal {
    /// The reason in words.
    pub fn as_str(self) -> &'static str {
        match self {
            GoalRefusal::NotFinite => "coordinates must be finite",
            GoalRefusal::OutOfRange => "coordinates must be within ±1e6 m",
            GoalRefusal::ForeignFrame => "its header.frame_id is not the odometry's",
        }
    }
}

/// What the IMU's gravity says and which setting fits.
pub fn describe_gravity(g: &GravityFault) -> String {
    if let Some(h) = g.horizontal {
        return format!(
            "the IMU's mean acceleration on {} is {} m/s², on z {} m/s²: gravity is not on its z axis \
             (is it mounted turned, or its messages in another frame than the robot's? republish them in \
             the robot's frame); the robot is stopped, whichever controller.imu.gravity says (\"{}\")",
            h.axis.as_str(),
            lqri_core::error::measured(h.mean_mps2, 2),
            lqri_core::error::measured(g.mean_z_mps2, 2),
            g.setting.as_str()
        );
    }
    let fix = match g.fits {
        Some(fit) => format!("set controller.imu.gravity = \"{}\"", fit.as_str()),
        None => "neither setting fits: is the IMU's z axis up, and in m/s²?".into(),
    };
    // Two decimals for an acceleration an IMU can give; six figures past that (a 1e308
    // sample printed 309 digits).
    let z = lqri_core::error::measured(g.mean_z_mps2, 2);
    format!(
        "the IMU's mean vertical acceleration is {z} m/s² but controller.imu.gravity = \"{}\": the robot is stopped; {fix}",
        g.setting.as_str()
    )
}

/// The notices of one step: room for one of each kind, so none is ever lost.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Notices([Option<Notice>; Notice::KINDS]);

impl Notices {
    pub(crate) fn push(&mut self, n: Notice) {
        if let Some(slot) = self.0.iter_mut().find(|s| s.is_none()) {
            *slot = Some(n);
        }
    }

    /// The notices, in the order they arose.
    pub fn iter(&self) -> impl Iterator<Item = &Notice> {
        self.0.iter().flatten()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_step_can_tell_every_kind_at_once() {
        let g = GravityFault {
            mean_z_mps2: 0.0,
            setting: lqri_core::Gravity::Included,
            fits: None,
            horizontal: None,
        };
        let out = OutputNotice { verdict: OutputMatch::NoSubscriber, field: "f", ours: "t", other: None };
        let all = [
            Notice::State("tracking"),
            Notice::Gravity(g),
            Notice::Rate { measured_hz: 1.0, configured_hz: 2.0 },
            Notice::Goal([0.0, 0.0]),
            Notice::GoalPending,
            Notice::GoalRefused(GoalRefusal::NotFinite),
            Notice::NoOdometry,
            Notice::BadExternalLimit,
            Notice::ClockBack(1.0),
            Notice::Output(out),
            Notice::FrameChanged,
            Notice::PoseJump(3.0),
            Notice::OdometryReset,
            Notice::ClockStalled,
            Notice::ImuUnprovided,
            Notice::NoProgress(lqri_core::NoProgress {
                commanded_m: 2.0,
                shown_m: 0.0,
                commanded_turn_rad: 0.0,
                shown_turn_rad: 0.0,
                over_s: 2.0,
            }),
        ];
        assert_eq!(all.len(), Notice::KINDS);
        let mut n = Notices::default();
        for k in all {
            n.push(k);
        }
        assert_eq!(n.iter().count(), Notice::KINDS);
    }

    #[test]
    fn an_absurd_gravity_reading_prints_short() {
        let g = GravityFault {
            mean_z_mps2: 1e308,
            setting: lqri_core::Gravity::Included,
            fits: None,
            horizontal: None,
        };
        let text = describe_gravity(&g);
        assert!(text.contains("is 1e308 m/s²"), "{text}");
        let g = GravityFault { mean_z_mps2: 0.123, ..g };
        assert!(describe_gravity(&g).contains("is 0.12 m/s²"));
    }

    #[test]
    fn gravity_on_a_horizontal_axis_is_named_and_no_setting_advised() {
        let h = lqri_core::HorizontalGravity { axis: lqri_core::HorizontalAxis::X, mean_mps2: 9.818 };
        let g = GravityFault {
            mean_z_mps2: 0.06,
            setting: lqri_core::Gravity::Removed,
            fits: None,
            horizontal: Some(h),
        };
        let text = describe_gravity(&g);
        assert!(text.contains("on x is 9.82 m/s², on z 0.06 m/s²: gravity is not on its z axis"), "{text}");
        assert!(!text.contains("set controller.imu.gravity"), "{text}");
    }
}
