//! What comes into a step, into the controller: the IMU's samples on the node's clock, the
//! odometry (jumps, resets, frozen drivers, a change of frame), goals, live settings, and
//! the command once there is nothing to drive.

use lqri_core::controller::PoseVerdict;
use lqri_core::{DriveState, Twist2};

use super::{GoalMsg, IDLE_ZERO_S, ImuMsg, Inputs, NodeTask, OdomMsg};
use crate::notice::{GoalRefusal, Notice, Notices, OutputNotice};

/// A frame's name as tf2 compares it: one leading `/` dropped (tf2's `stripSlash`), so
/// `/odom` is `odom`, and `//odom` is not (goals and the odometry's own frame alike).
fn frame_key(frame: &str) -> &str {
    frame.strip_prefix('/').unwrap_or(frame)
}

/// A twist this fast with the pose not moved at all is a frozen odometry driver, m/s.
const FROZEN_POSE_MPS: f64 = 0.05;

impl NodeTask {
    /// The command to publish, if any: nothing once there has been nothing to drive for
    /// [`IDLE_ZERO_S`]. A robot held by a fault mid-path gets zeros for as long as the fault
    /// lasts (it must stay stopped, and its input stay the mux's); so does every shutdown.
    pub(super) fn idle_command(
        &mut self,
        now_s: f64,
        cmd: &lqri_core::Command,
        shutdown: bool,
    ) -> Option<Twist2> {
        // Arrived stays idle until a new path comes, whatever holds the robot after it.
        self.path_done |= cmd.status.state == DriveState::Arrived;
        let idle = self.path_done || !self.has_path;
        if !idle {
            self.idle_since_s = None;
        } else if self.idle_since_s.is_none_or(|t| now_s < t) {
            self.idle_since_s = Some(now_s);
        }
        let quiet = self.idle_since_s.is_some_and(|t| now_s - t > IDLE_ZERO_S) && !shutdown;
        (!quiet).then_some(cmd.twist)
    }

    /// IMU messages into the controller: stamped ones on the node's clock, unstamped ones laid
    /// out at the IMU's period.
    pub(super) fn intake_imu(&mut self, now_s: f64, imu: &[ImuMsg]) {
        let unstamped = imu.iter().filter(|m| m.stamp_s == 0.0).count();
        let mut k = 0;
        for m in imu {
            let t = if m.stamp_s != 0.0 {
                self.imu_map.map(m.stamp_s, now_s)
            } else {
                k += 1;
                self.imu_unstamped.time(now_s, k - 1, unstamped)
            };
            self.controller.push_imu(t, m.accel_mps2);
            self.rate.push(t);
            self.imu_messages += 1;
        }
    }

    /// Odometry messages into the controller, on the node's clock. A jump is told once until
    /// a pose is taken again; a reset drops the path, as a change of frame does.
    pub(super) fn intake_odom(&mut self, now_s: f64, odom: &[OdomMsg], notices: &mut Notices) {
        for m in odom {
            let mut t = self.odom_map.map(m.stamp_s, now_s);
            // A pose repeated bit for bit while its twist says the robot moves is a frozen
            // driver, not a robot: no data (a driver republishing one message with stamp 0
            // drove the robot 4.8 m while its odometry stood at 0.05 m).
            if self.last_pose.is_some_and(|p| p == m.pose) && m.speed_mps.abs() > FROZEN_POSE_MPS {
                t = f64::NAN;
            }
            self.last_pose = Some(m.pose);
            match self.controller.update_pose(t, m.pose) {
                PoseVerdict::Taken(_) => {
                    self.controller.update_speed(t, m.speed_mps);
                    self.jump_told = false;
                }
                PoseVerdict::Jump(m) if !self.jump_told => {
                    notices.push(Notice::PoseJump(m));
                    self.jump_told = true;
                }
                PoseVerdict::Reset => {
                    self.has_path = false;
                    self.jump_told = false;
                    notices.push(Notice::OdometryReset);
                }
                PoseVerdict::Jump(_) | PoseVerdict::Rejected => {}
            }
            self.odom_messages += 1;
            self.last_odom_s = Some(now_s);
        }
    }

    /// The odometry's frame as its latest message says it.
    pub(super) fn intake_frame(&mut self, frame: &str, notices: &mut Notices) {
        if frame_key(frame) != frame_key(&self.odom_frame) {
            // A path is points in the odometry's frame: in another one (odom → map) it would
            // send the robot wherever the two frames differ. It is dropped, the robot held
            // until a goal in the new frame comes.
            if !self.odom_frame.is_empty() && self.has_path {
                let _ = self.controller.set_waypoints(&[]);
                self.has_path = false;
                notices.push(Notice::FrameChanged);
            }
            // Only when it changes: no allocation on the steady path.
            frame.clone_into(&mut self.odom_frame);
        }
    }

    /// New live settings, and the output's verdict, taken at the start of a step.
    pub(super) fn intake_settings(&mut self, now_s: f64, inputs: &Inputs<'_>, notices: &mut Notices) {
        if let Some(live) = &inputs.live {
            self.retune(live);
        }
        let (finding, tell) = self.output.step(now_s, inputs.output);
        self.output_finding = finding;
        if let (Some(verdict), true) = (finding, tell) {
            notices.push(Notice::Output(OutputNotice { verdict, ..self.output_names }));
        }
    }

    /// A goal that came: held until the first odometry (its frame is checked against the
    /// odometry's), then taken or refused.
    pub(super) fn intake_goal(&mut self, goal: Option<GoalMsg<'_>>, notices: &mut Notices) {
        match goal {
            Some(goal) if self.odom_messages == 0 => {
                // Rare: a goal's frame is kept (allocated) only until odometry comes.
                self.pending_goal = Some((goal.xy, goal.frame_id.to_owned()));
                notices.push(Notice::GoalPending);
            }
            Some(goal) => {
                // A newer goal wins over one held for the odometry.
                self.pending_goal = None;
                self.goal(goal, notices);
            }
            None if self.odom_messages > 0 => {
                if let Some((xy, frame)) = self.pending_goal.take() {
                    self.goal(GoalMsg { xy, frame_id: &frame }, notices);
                }
            }
            None => {}
        }
    }

    /// Limit mode: another source's speed limit (Nav2's speed filter), in Nav2's reading.
    pub(super) fn intake_external_limit(&mut self, inputs: &Inputs<'_>, notices: &mut Notices) {
        if let Some(m) = inputs.external_limit {
            // A limit that is not a finite non-negative number is ignored and told.
            match m.speed_mps(self.nav2_base_mps) {
                Some(limit) => self.external_mps = limit,
                None => notices.push(Notice::BadExternalLimit),
            }
        }
    }

    /// A goal taken, or refused and counted.
    pub(super) fn goal(&mut self, goal: GoalMsg<'_>, notices: &mut Notices) {
        match self.take_goal(&goal) {
            Ok(()) => {
                self.has_path = true;
                self.path_done = false;
                notices.push(Notice::Goal(goal.xy));
            }
            Err(why) => {
                self.goals_refused += 1;
                notices.push(Notice::GoalRefused(why));
            }
        }
    }

    /// A goal's frame checked against the odometry's (leading `/` aside, as tf2 ignores it),
    /// then the goal set as the one waypoint.
    fn take_goal(&mut self, goal: &GoalMsg<'_>) -> Result<(), GoalRefusal> {
        let [x, y] = goal.xy;
        if !(x.is_finite() && y.is_finite()) {
            return Err(GoalRefusal::NotFinite);
        }
        if frame_key(goal.frame_id) != frame_key(&self.odom_frame) {
            // Kept for the notice's text (a refusal is rare: a copy then is no cost).
            goal.frame_id.clone_into(&mut self.refused_frame);
            return Err(GoalRefusal::ForeignFrame);
        }
        self.controller.set_waypoints(&[goal.xy]).map_err(|_| GoalRefusal::OutOfRange)
    }
}
