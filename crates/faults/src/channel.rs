//! The faults between the robot's sensors and the node: what the IMU and the odometry send,
//! as the plan's faults change it, and the goal a user sends mid-run.

use lqri_core::{Pose2, WheelSpeeds};
use lqri_node::task::{ImuMsg, OdomMsg};
use lqri_sim::ImuRecord;
use lqri_sim::robot::{Odometry, Robot};

use crate::nav2::Nav2;
use crate::plan::{Fault, FaultKind, RunMode, RunPlan, Size};
use crate::run::TICK_S;

/// The odometry's period, s (50 Hz).
const ODOM_PERIOD_S: f64 = 0.02;
/// The senders' clocks run this far ahead of the node's, s.
const SENDER_OFFSET_S: f64 = 1000.0;

/// The plan's fault of `kind`, if it has one.
pub(crate) fn fault(plan: &RunPlan, kind: FaultKind) -> Option<&Fault> {
    plan.faults.iter().find(|f| f.kind == kind)
}

/// True while the plan's fault of `kind` acts at `t_s`.
pub(crate) fn active(plan: &RunPlan, kind: FaultKind, t_s: f64) -> bool {
    fault(plan, kind).is_some_and(|f| f.active(t_s))
}

/// The IMU driver and the link to the node, with the state its faults keep.
#[derive(Default)]
pub(crate) struct ImuLink {
    frozen: Option<ImuMsg>,
    stuck: Option<[f64; 3]>,
    last_stamp_sent: f64,
    /// The accelerometer's range, m/s² (the node's `imu.range_mps2`).
    range_mps2: f64,
    /// Samples sent: the sign of a saturated or absurd reading alternates with it.
    sent: u64,
}

impl ImuLink {
    pub(crate) fn new(range_mps2: f64) -> Self {
        Self { last_stamp_sent: f64::NEG_INFINITY, range_mps2, ..Self::default() }
    }

    /// `accel` as the saturated or absurd IMU faults change it.
    fn out_of_range(&mut self, plan: &RunPlan, t: f64, mut accel: [f64; 3]) -> [f64; 3] {
        self.sent += 1;
        let sign = if self.sent % 2 == 0 { 1.0 } else { -1.0 };
        if active(plan, FaultKind::SaturatedImu, t) {
            accel[2] = sign * self.range_mps2;
        }
        if let Some(f) = fault(plan, FaultKind::AbsurdImu).filter(|f| f.active(t)) {
            accel[2] = sign * if f.size == Size::Extreme(true) { 1e300 } else { 1e6 };
        }
        accel
    }

    /// Puts in `out` what reaches the node at tick `t` of the robot's `samples`; true when a
    /// new good message is among them (finite values, a stamp after the last one sent).
    pub(crate) fn send(
        &mut self,
        plan: &RunPlan,
        t: f64,
        samples: &[ImuRecord],
        out: &mut Vec<ImuMsg>,
    ) -> bool {
        let jump_s = [(FaultKind::StampJumpBack, -1.0), (FaultKind::StampJumpForward, 1.0)]
            .iter()
            .filter_map(|(kind, sign)| match fault(plan, *kind).filter(|f| t >= f.t_s)?.size {
                Size::JumpS(s) => Some(sign * s),
                _ => None,
            })
            .sum::<f64>();
        if !active(plan, FaultKind::ImuSilence, t) {
            for s in samples {
                let mut accel = s.accel_mps2;
                if active(plan, FaultKind::StuckValues, t) {
                    accel = *self.stuck.get_or_insert(accel);
                } else {
                    self.stuck = None;
                }
                if active(plan, FaultKind::NonFiniteBurst, t) {
                    let bad = if fault(plan, FaultKind::NonFiniteBurst)
                        .is_some_and(|f| f.size == Size::Extreme(true))
                    {
                        f64::INFINITY
                    } else {
                        f64::NAN
                    };
                    accel[2] = bad;
                }
                accel = self.out_of_range(plan, t, accel);
                // An unstamped driver sends 0: the node takes the arrival time.
                let stamp_s = if active(plan, FaultKind::UnstampedImu, t) {
                    0.0
                } else {
                    s.t_s + SENDER_OFFSET_S + jump_s
                };
                let mut msg = ImuMsg { stamp_s, accel_mps2: accel };
                if active(plan, FaultKind::FrozenImu, t) {
                    msg = *self.frozen.get_or_insert(msg);
                } else {
                    self.frozen = None;
                }
                out.push(msg);
                if active(plan, FaultKind::DuplicateMessages, t) {
                    out.push(msg);
                }
            }
        }
        if active(plan, FaultKind::OutOfOrder, t) {
            for pair in out.chunks_exact_mut(2) {
                pair.swap(0, 1);
            }
        }
        let mut new_message = false;
        let range = self.range_mps2;
        let good = |m: &ImuMsg| m.accel_mps2.iter().all(|a| a.is_finite() && a.abs() <= range);
        for m in out.iter() {
            // An unstamped message is new by its arrival.
            if good(m) && (m.stamp_s > self.last_stamp_sent || m.stamp_s == 0.0) {
                new_message = true;
            }
            if m.stamp_s > self.last_stamp_sent {
                self.last_stamp_sent = m.stamp_s;
            }
        }
        // A clock that jumps back makes later stamps look old: its messages count as new.
        if fault(plan, FaultKind::StampJumpBack).is_some_and(|f| t >= f.t_s) && out.iter().any(good) {
            new_message = true;
        }
        new_message
    }
}

/// The odometry at 50 Hz, with its slip and reset errors.
pub(crate) struct OdomLink {
    next_s: f64,
    error_m: [f64; 2],
    /// The messages of the last 2 s, newest last (what a replaying driver has cached).
    history: std::collections::VecDeque<OdomMsg>,
    /// The two messages replayed in turn, once the replay began.
    replay: Option<[OdomMsg; 2]>,
    replayed: u64,
    /// The pose a frozen driver republishes.
    frozen: Option<Pose2>,
}

impl OdomLink {
    pub(crate) fn new() -> Self {
        Self {
            next_s: 0.0,
            error_m: [0.0; 2],
            history: Default::default(),
            replay: None,
            replayed: 0,
            frozen: None,
        }
    }

    /// The odometry's frame at `t`.
    pub(crate) fn frame(plan: &RunPlan, t: f64) -> &'static str {
        if fault(plan, FaultKind::FrameChange).is_some_and(|f| t >= f.t_s) { "map" } else { "odom" }
    }

    /// `goal` in the odometry the node reads (its slip and reset errors added).
    pub(crate) fn in_odometry(&self, goal: [f64; 2]) -> [f64; 2] {
        [goal[0] + self.error_m[0], goal[1] + self.error_m[1]]
    }

    /// Puts in `out` the odometry that reaches the node at tick `t`, of the robot's `truth`;
    /// true when a good message was sent (an absurd or replayed one is none).
    pub(crate) fn send(&mut self, plan: &RunPlan, t: f64, truth: &Odometry, out: &mut Vec<OdomMsg>) -> bool {
        let slip = match fault(plan, FaultKind::WheelSlip).filter(|f| f.active(t)) {
            Some(Fault { size: Size::SlipShare(share), .. }) => *share,
            _ => 0.0,
        };
        if slip > 0.0 {
            let extra = slip * truth.speed_mps * TICK_S;
            self.error_m[0] += extra * truth.pose.theta_rad.cos();
            self.error_m[1] += extra * truth.pose.theta_rad.sin();
        }
        if let Some(Fault { size: Size::OffsetM(m), .. }) =
            fault(plan, FaultKind::PoseReset).filter(|f| t >= f.t_s && t - TICK_S < f.t_s)
        {
            self.error_m[0] += m;
            self.error_m[1] -= 0.5 * m;
        }
        if t + 1e-9 < self.next_s {
            return false;
        }
        self.next_s += ODOM_PERIOD_S;
        if active(plan, FaultKind::OdomSilence, t) {
            return false;
        }
        let p = truth.pose;
        let msg = OdomMsg {
            stamp_s: truth.t_s + SENDER_OFFSET_S,
            pose: Pose2::new(p.x_m + self.error_m[0], p.y_m + self.error_m[1], p.theta_rad),
            speed_mps: truth.speed_mps * if slip > 0.0 { 1.0 + slip } else { 1.0 },
        };
        if active(plan, FaultKind::ReplayedPair, t) {
            let oldest = self.history.front().copied().unwrap_or(msg);
            let newest = self.history.back().copied().unwrap_or(msg);
            let pair = *self.replay.get_or_insert([newest, oldest]);
            self.replayed += 1;
            out.push(if self.replayed % 2 == 0 { pair[0] } else { pair[1] });
            return false;
        }
        self.replay = None;
        if active(plan, FaultKind::FrozenOdometry, t) {
            let pose = *self.frozen.get_or_insert(msg.pose);
            out.push(OdomMsg { pose, speed_mps: 0.0, ..msg });
            return true;
        }
        self.frozen = None;
        if let Some(f) = fault(plan, FaultKind::AbsurdPose).filter(|f| f.active(t)) {
            let far = if f.size == Size::Extreme(true) { 1e300 } else { 1e7 };
            out.push(OdomMsg { pose: Pose2::new(far, -far, p.theta_rad), ..msg });
            return false;
        }
        self.history.push_back(msg);
        while self.history.front().is_some_and(|m| msg.stamp_s - m.stamp_s > 2.0 + 1e-9) {
            self.history.pop_front();
        }
        out.push(msg);
        true
    }

    /// The goal-behind fault, once: 4 m behind the robot, sent to the node (track mode, in
    /// the odometry's frame) or to Nav2 (limit mode).
    pub(crate) fn goal_behind(&self, plan: &RunPlan, truth: &Odometry, nav2: &mut Nav2) -> Option<[f64; 2]> {
        let p = truth.pose;
        let behind = [p.x_m - 4.0 * p.theta_rad.cos(), p.y_m - 4.0 * p.theta_rad.sin()];
        match plan.mode {
            RunMode::Track => Some(self.in_odometry(behind)),
            RunMode::Limit => {
                nav2.goal = behind;
                None
            }
        }
    }
}

/// Both links, the messages of the current tick, and when each last delivered a good one.
pub(crate) struct Sensors {
    imu_link: ImuLink,
    odom_link: OdomLink,
    samples: Vec<ImuRecord>,
    /// The IMU messages of this tick.
    pub(crate) imu: Vec<ImuMsg>,
    /// The odometry messages of this tick.
    pub(crate) odom: Vec<OdomMsg>,
    /// When the node last got a good IMU message, s.
    pub(crate) last_imu_s: f64,
    /// When the node last got odometry, s.
    pub(crate) last_odom_s: f64,
    goal_sent: bool,
}

impl Sensors {
    pub(crate) fn new(range_mps2: f64) -> Self {
        Self {
            imu_link: ImuLink::new(range_mps2),
            odom_link: OdomLink::new(),
            samples: Vec::with_capacity(64),
            imu: Vec::with_capacity(64),
            odom: Vec::with_capacity(4),
            last_imu_s: f64::NEG_INFINITY,
            last_odom_s: f64::NEG_INFINITY,
            goal_sent: false,
        }
    }

    /// Advances the robot to tick `t` with `wheels`, and fills this tick's messages; returns
    /// the true odometry (what Nav2 sees) and a goal sent to the node, if one is.
    pub(crate) fn sense(
        &mut self,
        plan: &RunPlan,
        t: f64,
        robot: &mut Robot,
        wheels: WheelSpeeds,
        nav2: &mut Nav2,
    ) -> (Odometry, Option<[f64; 2]>) {
        self.samples.clear();
        robot.advance(t, wheels, &mut self.samples);
        self.imu.clear();
        self.odom.clear();
        if self.imu_link.send(plan, t, &self.samples, &mut self.imu) {
            self.last_imu_s = t;
        }
        let truth = robot.odometry();
        if self.odom_link.send(plan, t, &truth, &mut self.odom) {
            self.last_odom_s = t;
        }
        let mut goal = None;
        if fault(plan, FaultKind::GoalBehind).is_some_and(|f| t >= f.t_s) && !self.goal_sent {
            self.goal_sent = true;
            goal = self.odom_link.goal_behind(plan, &truth, nav2);
        }
        // The operator sends the goal again in the new frame once the node said it held.
        let once_at =
            |kind, at: fn(&Fault) -> f64| fault(plan, kind).is_some_and(|f| t >= at(f) && t - TICK_S < at(f));
        // And once a frozen odometry moves again (the node held the robot and said why).
        let resend = once_at(FaultKind::FrameChange, |f| f.t_s + 1.0)
            || (plan.mode == RunMode::Track && once_at(FaultKind::FrozenOdometry, |f| f.t_s + f.duration_s));
        if active(plan, FaultKind::GoalFlood, t) || resend {
            goal = Some(self.odom_link.in_odometry(plan.goal));
        }
        (truth, goal)
    }

    /// The plan's goal in the odometry the node reads now (after a reset, say).
    pub(crate) fn goal_in_odometry(&self, plan: &RunPlan) -> [f64; 2] {
        self.odom_link.in_odometry(plan.goal)
    }
}
