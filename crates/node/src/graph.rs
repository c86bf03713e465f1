//! Who takes the node's output, from DDS discovery: a command nobody of its type subscribes
//! to moves no robot (a Twist in front of a Jazzy robot, which takes TwistStamped), and must
//! never be silent. The check is pure; the node's side thread feeds it the readers discovery
//! knows of, and the control loop reads its verdict as one atomic value.

use std::sync::atomic::{AtomicU8, Ordering};

/// What discovery says of the subscribers of the node's output topic.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum OutputMatch {
    /// Not looked at yet.
    #[default]
    Unknown,
    /// At least one subscriber takes the output's type.
    Matched,
    /// Nobody subscribes to the topic.
    NoSubscriber,
    /// Subscribers there take the other command type only (`Twist` against `TwistStamped`).
    OtherType,
}

impl OutputMatch {
    fn code(self) -> u8 {
        match self {
            OutputMatch::Unknown => 0,
            OutputMatch::Matched => 1,
            OutputMatch::NoSubscriber => 2,
            OutputMatch::OtherType => 3,
        }
    }

    fn from_code(code: u8) -> Self {
        match code {
            1 => OutputMatch::Matched,
            2 => OutputMatch::NoSubscriber,
            3 => OutputMatch::OtherType,
            _ => OutputMatch::Unknown,
        }
    }

    /// Whether the output reaches nobody who can take it.
    pub fn is_bad(self) -> bool {
        matches!(self, OutputMatch::NoSubscriber | OutputMatch::OtherType)
    }
}

/// The verdict, shared between the thread that looks and the loop that reads: an atomic, so
/// the control loop neither locks nor waits.
#[derive(Debug, Default)]
pub struct SharedMatch(AtomicU8);

impl SharedMatch {
    /// Sets the verdict.
    pub fn store(&self, m: OutputMatch) {
        self.0.store(m.code(), Ordering::Relaxed);
    }

    /// The verdict.
    pub fn load(&self) -> OutputMatch {
        OutputMatch::from_code(self.0.load(Ordering::Relaxed))
    }
}

/// The DDS name of a ROS 2 topic (`/ns/cmd_vel` → `rt/ns/cmd_vel`) and of a message type
/// (`geometry_msgs/msg/Twist` → `geometry_msgs::msg::dds_::Twist_`), as rmw maps them.
pub fn dds_topic(full_name: &str) -> String {
    format!("rt{full_name}")
}

/// See [`dds_topic`].
pub fn dds_type(ros_type: &str) -> String {
    let mut parts = ros_type.split('/');
    match (parts.next(), parts.next(), parts.next()) {
        (Some(package), Some(kind), Some(name)) => format!("{package}::{kind}::dds_::{name}_"),
        _ => ros_type.to_owned(),
    }
}

/// The verdict on the readers `(DDS topic, DDS type)` discovery knows of, for the output
/// `topic` of type `ours` (both DDS names), with `other` the type a robot might take instead.
pub fn judge<'a>(
    readers: impl IntoIterator<Item = (&'a str, &'a str)>,
    topic: &str,
    ours: &str,
    other: Option<&str>,
) -> OutputMatch {
    let mut other_seen = false;
    let mut any = false;
    for (t, ty) in readers {
        if t != topic {
            continue;
        }
        if ty == ours {
            return OutputMatch::Matched;
        }
        any = true;
        other_seen |= other.is_some_and(|o| o == ty);
    }
    match (any, other_seen) {
        (_, true) => OutputMatch::OtherType,
        // A subscriber of some third type takes nothing either.
        (true, false) | (false, false) => OutputMatch::NoSubscriber,
    }
}

/// How long the output may reach nobody before it is told, s: discovery takes a second or two
/// after the node or the robot starts.
pub const OUTPUT_GRACE_S: f64 = 3.0;

/// The verdicts over time: a bad one is a finding once it has lasted [`OUTPUT_GRACE_S`], told
/// once (again if it turns into the other bad one), and cleared by a match.
#[derive(Debug, Clone, Copy, Default)]
pub struct OutputWatch {
    bad_since_s: Option<f64>,
    told: Option<OutputMatch>,
}

impl OutputWatch {
    /// The verdict `m` at `now_s`: the finding in force, and whether to tell it now.
    pub fn step(&mut self, now_s: f64, m: OutputMatch) -> (Option<OutputMatch>, bool) {
        if !m.is_bad() {
            self.bad_since_s = None;
            if m == OutputMatch::Matched {
                self.told = None;
            }
            return (None, false);
        }
        let since = *self.bad_since_s.get_or_insert(now_s);
        if now_s - since < OUTPUT_GRACE_S {
            return (None, false);
        }
        let tell = self.told != Some(m);
        self.told = Some(m);
        (Some(m), tell)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_are_rmws() {
        assert_eq!(dds_topic("/j100_0042/cmd_vel"), "rt/j100_0042/cmd_vel");
        assert_eq!(dds_type("geometry_msgs/msg/TwistStamped"), "geometry_msgs::msg::dds_::TwistStamped_");
    }

    #[test]
    fn a_robot_of_the_other_type_is_told_apart_from_no_robot() {
        let (topic, twist, stamped) =
            ("rt/j/cmd_vel", "geometry_msgs::msg::dds_::Twist_", "geometry_msgs::msg::dds_::TwistStamped_");
        let judge_of = |readers: &[(&str, &str)]| judge(readers.iter().copied(), topic, twist, Some(stamped));
        assert_eq!(judge_of(&[]), OutputMatch::NoSubscriber);
        assert_eq!(judge_of(&[("rt/j/other", twist)]), OutputMatch::NoSubscriber);
        assert_eq!(judge_of(&[(topic, stamped)]), OutputMatch::OtherType);
        assert_eq!(judge_of(&[(topic, stamped), (topic, twist)]), OutputMatch::Matched);
        assert_eq!(judge_of(&[(topic, "std_msgs::msg::dds_::String_")]), OutputMatch::NoSubscriber);
        let shared = SharedMatch::default();
        assert_eq!(shared.load(), OutputMatch::Unknown);
        shared.store(OutputMatch::OtherType);
        assert_eq!(shared.load(), OutputMatch::OtherType);
    }

    #[test]
    fn a_bad_verdict_is_a_finding_after_the_grace_and_told_once() {
        let mut w = OutputWatch::default();
        assert_eq!(w.step(0.0, OutputMatch::Unknown), (None, false));
        assert_eq!(w.step(0.5, OutputMatch::NoSubscriber), (None, false));
        assert_eq!(w.step(3.4, OutputMatch::NoSubscriber), (None, false));
        assert_eq!(w.step(3.5, OutputMatch::NoSubscriber), (Some(OutputMatch::NoSubscriber), true));
        assert_eq!(w.step(3.6, OutputMatch::NoSubscriber), (Some(OutputMatch::NoSubscriber), false));
        // Worse news is told again; a match clears it.
        assert_eq!(w.step(3.7, OutputMatch::OtherType), (Some(OutputMatch::OtherType), true));
        assert_eq!(w.step(4.0, OutputMatch::Matched), (None, false));
        assert_eq!(w.step(4.1, OutputMatch::NoSubscriber), (None, false));
        assert_eq!(w.step(7.1, OutputMatch::NoSubscriber), (Some(OutputMatch::NoSubscriber), true));
    }
}
