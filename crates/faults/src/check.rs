//! The invariants' bookkeeping: what failed, and how long each silence took to stop the robot.

use serde::Serialize;

use lqri_core::{DriveState, Status};

use crate::plan::{Fault, FaultKind, RunMode, RunPlan, Size};

/// An invariant that did not hold.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Violation {
    /// When, s.
    pub t_s: f64,
    /// Which invariant.
    pub invariant: &'static str,
    /// The numbers.
    pub detail: String,
}

/// What the run checks as it goes.
#[derive(Default)]
pub(crate) struct Checker {
    /// The first 20 violations.
    pub(crate) violations: Vec<Violation>,
    /// Every violation.
    pub(crate) count: u64,
}

impl Checker {
    pub(crate) fn fail(&mut self, t_s: f64, invariant: &'static str, detail: String) {
        self.count += 1;
        if self.violations.len() < 20 {
            self.violations.push(Violation { t_s, invariant, detail });
        }
    }
}

/// One silence fault's stop delay.
pub(crate) struct SilenceWatch {
    pub(crate) fault: Fault,
    since_s: Option<f64>,
    pub(crate) delay_s: Option<f64>,
}

impl SilenceWatch {
    pub(crate) fn new(fault: Fault) -> Self {
        Self { fault, since_s: None, delay_s: None }
    }

    /// At tick `t_s`, with the sensor's last good message at `last_good_s` and the robot
    /// stopped since `stopped_since_s` (if it is): the delay is from the last good message
    /// to the stop, which may have come before the silence (another fault stopped it).
    pub(crate) fn observe(&mut self, t_s: f64, last_good_s: f64, stopped_since_s: Option<f64>) {
        if t_s < self.fault.t_s || self.delay_s.is_some() {
            return;
        }
        let since = *self.since_s.get_or_insert(last_good_s);
        if let Some(stop) = stopped_since_s
            && since.is_finite()
            && t_s < self.fault.t_s + self.fault.duration_s
        {
            self.delay_s = Some((stop - since).max(0.0));
        }
    }
}

/// The invariants of the hostile-sensor kinds that a silence check does not cover: a frame
/// change holds the robot until a goal in the new frame comes; a saturated accelerometer
/// brings the limit down within two windows; an unstamped IMU still completes its windows;
/// an IMU too slow for its windows stops the robot.
pub(crate) struct HostileWatch {
    frame_change_s: Option<f64>,
    saturated_from_s: Option<f64>,
    v_max_at_saturation: Option<f64>,
    saturation_checked: bool,
    unstamped: bool,
    /// The IMU is slower than the configured rate by more than the share of samples a window
    /// may miss: no window completes, and the robot must stop for it.
    slow_imu: bool,
    /// Track mode: the odometry frozen from (or from the last goal in it, which re-arms a
    /// hold), until.
    frozen_odometry: Option<(f64, f64)>,
    /// The distance commanded over the last 2 s, tick by tick (t, m).
    commanded: std::collections::VecDeque<(f64, f64)>,
}

/// Commanded speeds up to this are a hold, m/s (the quality bar's 0.01 m/s).
const HOLD_MPS: f64 = 0.01;

/// From when an IMU slower than a window allows has the robot stopped, s into the run.
const SLOW_IMU_STOPPED_S: f64 = 4.0;

impl HostileWatch {
    pub(crate) fn new(plan: &RunPlan) -> Self {
        let start = |kind| plan.faults.iter().find(|f| f.kind == kind).map(|f| f.t_s);
        let saturated_from_s = start(FaultKind::SaturatedImu);
        // Another fault of the IMU's (a silence, a frozen or rejected reading, a rate the
        // windows do not fit) may keep the saturated windows from the regulator: the check is
        // of saturation alone.
        let other_imu_fault = plan.faults.iter().any(|f| {
            f.kind.changes_imu() && saturated_from_s.is_some_and(|at| f.kind.whole_run() || f.t_s < at + 2.1)
        });
        Self {
            // A change the node cannot see (the odometry silent then) is not checked.
            frame_change_s: start(FaultKind::FrameChange).filter(|&at| {
                plan.mode == RunMode::Track
                    && !plan.faults.iter().any(|f| {
                        f.kind == FaultKind::OdomSilence && f.t_s < at + 1.0 && f.t_s + f.duration_s > at
                    })
            }),
            saturated_from_s: saturated_from_s.filter(|_| !other_imu_fault),
            v_max_at_saturation: None,
            saturation_checked: false,
            unstamped: start(FaultKind::UnstampedImu).is_some(),
            slow_imu: plan
                .faults
                .iter()
                .any(|f| matches!(f.size, Size::RateFactor(k) if k < 1.0 - lqri_core::grid::MISSING_SHARE)),
            frozen_odometry: plan
                .faults
                .iter()
                .find(|f| f.kind == FaultKind::FrozenOdometry && plan.mode == RunMode::Track)
                .map(|f| (f.t_s, f.t_s + f.duration_s)),
            commanded: Default::default(),
        }
    }

    /// A goal was sent at `t_s`: one in the new frame ends the hold.
    pub(crate) fn goal_sent(&mut self, t_s: f64) {
        if self.frame_change_s.is_some_and(|at| t_s >= at) {
            self.frame_change_s = None;
        }
        if let Some((from, until)) = self.frozen_odometry.as_mut()
            && (*from..*until).contains(&t_s)
        {
            *from = t_s;
        }
    }

    /// At tick `t_s`: the command's speed and the status.
    pub(crate) fn observe(&mut self, t_s: f64, cmd_mps: f64, status: &Status, check: &mut Checker) {
        // The first odometry in the new frame comes within a period (20 ms); the goal in it
        // 1 s after the change.
        if let Some(at) = self.frame_change_s
            && t_s > at + 0.05
            && t_s < at + 1.0
            && cmd_mps > HOLD_MPS
        {
            check.fail(
                t_s,
                "frame-change-holds",
                format!("|v| {cmd_mps} m/s {:.2} s after the change", t_s - at),
            );
        }
        self.frozen_holds(t_s, cmd_mps, check);
        // Three windows dropped in a row (the first ends 1 s after the first sample) stop the
        // closed loop; Nav2 and the rate limits may take a few ticks more.
        if self.slow_imu && t_s > SLOW_IMU_STOPPED_S && cmd_mps > HOLD_MPS {
            check.fail(t_s, "slow-imu-stops", format!("|v| {cmd_mps} m/s with no window completing"));
        }
        if let Some(at) = self.saturated_from_s {
            if t_s >= at && self.v_max_at_saturation.is_none() {
                self.v_max_at_saturation = Some(status.v_max_mps);
            }
            // A window ends within 1 s of the start, the next, all saturated, within 2 s.
            if let Some(before) = self.v_max_at_saturation
                && t_s >= at + 2.0 + 0.05
                && !self.saturation_checked
            {
                self.saturation_checked = true;
                let lowered = status.v_max_mps < before - 1e-9 || status.at_floor;
                if !lowered && !matches!(status.state, DriveState::Stopped(_)) {
                    check.fail(
                        t_s,
                        "saturation-lowers-the-limit",
                        format!("V_max {} m/s, {before} m/s when the IMU saturated", status.v_max_mps),
                    );
                }
            }
        }
    }

    /// With the odometry frozen, once the progress window (2 s, judged each 0.1 s) is all of
    /// the freeze (and the 0.5 s the poses may lag, and two slots for the window's own
    /// alignment), the robot is held if it
    /// was told to drive 0.4 m or more over that window: checked as 0.8 m over the last 2 s,
    /// for a window that may end a slot earlier and begin one earlier at up to 2 m/s.
    fn frozen_holds(&mut self, t_s: f64, cmd_mps: f64, check: &mut Checker) {
        let Some((from, until)) = self.frozen_odometry else { return };
        self.commanded.push_back((t_s, cmd_mps * crate::run::TICK_S));
        while self.commanded.front().is_some_and(|(t, _)| *t < t_s - 2.0) {
            self.commanded.pop_front();
        }
        let told_m: f64 = self.commanded.iter().map(|(_, d)| d).sum();
        if t_s > from + 2.8 && t_s < until && cmd_mps > HOLD_MPS && told_m > 0.8 {
            check.fail(
                t_s,
                "frozen-odometry-holds",
                format!("|v| {cmd_mps} m/s {:.2} s into the freeze, {told_m:.2} m told in 2 s", t_s - from),
            );
        }
    }

    /// At the end of a run of `simulated_s` with windows of `window_s`: an unstamped IMU
    /// completed nearly every window (all but the first few and 20 % more).
    pub(crate) fn finish(&self, simulated_s: f64, window_s: f64, status: &Status, check: &mut Checker) {
        let expected = simulated_s / window_s;
        let completed = status.counts.completed_windows as f64;
        if self.unstamped && !self.slow_imu && completed < 0.8 * expected - 3.0 {
            check.fail(
                simulated_s,
                "unstamped-windows-complete",
                format!("{completed} of about {expected:.0} windows completed"),
            );
        }
    }
}
