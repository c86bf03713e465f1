//! One run: the simulator's robot, the faults between it and the node task, the task, and
//! (in limit mode) a simulated Nav2 that obeys the published limit with Nav2's semantics.
//! The invariants are checked on every tick.

use lqri_core::{ControllerConfig, Gravity, Pose2, Twist2, WheelSpeeds};
use lqri_node::task::{ImuMsg, Inputs, NodeTask, OdomMsg};
use lqri_node::{NodeConfig, NodeMode};
use lqri_sim::robot::Robot;
use lqri_sim::scenario::{SurfaceRef, TerrainSegment, VehicleRef};
use lqri_sim::vehicle::VehicleParams;
use lqri_sim::{ImuRecord, Scenario};
use serde::Serialize;

use crate::nav2::Nav2;
use crate::plan::{Fault, FaultKind, RunMode, RunPlan, Vehicle};

/// The node's tick, s.
pub const TICK_S: f64 = 0.01;
/// The odometry's period, s (50 Hz).
const ODOM_PERIOD_S: f64 = 0.02;
/// The IMU sender's clock runs this far ahead of the node's, s.
const SENDER_OFFSET_S: f64 = 1000.0;
/// Slack of the speed comparisons, m/s.
const EPS: f64 = 1e-9;

/// One tick as the per-run CSV has it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Tick {
    /// Time, s.
    pub t_s: f64,
    /// Commanded forward speed (track mode) or the speed Nav2 commands (limit mode), m/s.
    pub cmd_speed_mps: f64,
    /// The node's `V_max`, m/s.
    pub v_max_mps: f64,
    /// The limit Nav2 holds (limit mode), m/s.
    pub speed_limit_mps: Option<f64>,
    /// The node's state.
    pub state: &'static str,
    /// The robot's true speed, m/s.
    pub speed_mps: f64,
}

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

/// How a run ended.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RunOutcome {
    /// The plan.
    pub plan: RunPlan,
    /// The goal was reached.
    pub reached: bool,
    /// The node's state at the end.
    pub final_state: &'static str,
    /// Every invariant that failed (at most 20 kept per run; `violation_count` has all).
    pub violations: Vec<Violation>,
    /// How many ticks broke an invariant.
    pub violation_count: u64,
    /// Longest time from a sensor's last good message to a stopped robot, over the silences
    /// that lasted past the timeout, s.
    pub max_stop_delay_s: Option<f64>,
    /// Simulated time, s.
    pub simulated_s: f64,
    /// Every tick (kept on request).
    #[serde(skip)]
    pub ticks: Vec<Tick>,
}

/// The node configuration a run's robot gets: the robot defaults, its IMU rate and track,
/// and an `r0` in the range its IMU measures (the Jackal's is the paper's; the Husky's r is
/// 20 times smaller: SPEC §12).
pub fn node_config(plan: &RunPlan, vehicle: &VehicleParams, nominal_rate_hz: f64) -> NodeConfig {
    let mut controller = ControllerConfig::default();
    controller.ratio.fs_hz = nominal_rate_hz;
    controller.vehicle.track_width_m = vehicle.track_width_m;
    controller.tracking.waypoints = vec![plan.goal];
    controller.regulator.v_lim_mps = vehicle.max_speed_mps.max(controller.regulator.v0_mps);
    if plan.vehicle == Vehicle::Husky {
        controller.regulator.r0 = 0.005;
        controller.regulator.ki = 10.0;
        controller.regulator.v0_mps = 0.5;
    }
    let configured_for_removed =
        plan.faults.iter().any(|f| f.kind == FaultKind::GravityRemoved && f.size > 0.5);
    if configured_for_removed {
        controller.imu.gravity = Gravity::Removed;
    }
    let mut config = NodeConfig { controller, ..NodeConfig::default() };
    config.ros.nav2_max_speed_mps = plan.nav2_speed_mps;
    config.ros.mode = match plan.mode {
        RunMode::Track => NodeMode::Track,
        RunMode::Limit => NodeMode::Limit,
    };
    config
}

fn fault(plan: &RunPlan, kind: FaultKind) -> Option<&Fault> {
    plan.faults.iter().find(|f| f.kind == kind)
}

fn active(plan: &RunPlan, kind: FaultKind, t_s: f64) -> bool {
    fault(plan, kind).is_some_and(|f| f.active(t_s))
}

/// What the run checks as it goes.
struct Checker {
    violations: Vec<Violation>,
    count: u64,
    max_delay_s: Option<f64>,
}

impl Checker {
    fn fail(&mut self, t_s: f64, invariant: &'static str, detail: String) {
        self.count += 1;
        if self.violations.len() < 20 {
            self.violations.push(Violation { t_s, invariant, detail });
        }
    }
}

/// Runs `plan`; `keep_ticks` keeps every tick for the CSV.
pub fn run(plan: &RunPlan, keep_ticks: bool) -> Result<RunOutcome, String> {
    let mut vehicle = VehicleParams::preset(plan.vehicle.preset()).map_err(|e| e.to_string())?;
    let nominal_rate_hz = vehicle.imu.rate_hz;
    if let Some(f) = fault(plan, FaultKind::ImuRateOff) {
        vehicle.imu.rate_hz = nominal_rate_hz * f.size;
    }
    if fault(plan, FaultKind::GravityRemoved).is_some() {
        vehicle.imu.gravity = Gravity::Removed;
    }
    let config = node_config(plan, &vehicle, nominal_rate_hz);
    let distance_m = plan.goal[0].hypot(plan.goal[1]);
    let time_limit_s = (distance_m / config.controller.regulator.v_min_mps + 20.0).min(200.0);
    let mut scenario = Scenario::paper("fault-run", &[], lqri_core::Mode::ClosedLoop, 4.0, plan.seed);
    scenario.vehicle = VehicleRef::Params(Box::new(vehicle.clone()));
    scenario.terrain = plan
        .terrain
        .iter()
        .map(|(from_m, s)| TerrainSegment { from_m: *from_m, surface: SurfaceRef::Preset((*s).into()) })
        .collect();
    scenario.controller.tracking.waypoints = vec![plan.goal, [-plan.goal[0], -plan.goal[1]]];
    scenario.controller.ratio.fs_hz = vehicle.imu.rate_hz;
    let resolved = scenario.resolve().map_err(|e| e.to_string())?;
    let mut robot = Robot::new(&resolved).map_err(|e| e.to_string())?;
    let mut task = NodeTask::new(&config).map_err(|e| e.to_string())?;
    let stop_limit = config.ros.stop_limit_mps;
    let v_lim = config.controller.regulator.v_lim_mps;
    let (imu_timeout, pose_timeout) =
        (config.controller.watchdog.imu_timeout_s, config.controller.watchdog.pose_timeout_s);
    let mut nav2 = Nav2::new(plan.nav2, plan.goal, plan.nav2_speed_mps, vehicle.max_speed_mps);
    let mut frozen: Option<ImuMsg> = None;
    let mut stuck: Option<[f64; 3]> = None;
    let mut last_stamp_sent = f64::NEG_INFINITY;

    let mut check = Checker { violations: vec![], count: 0, max_delay_s: None };
    let mut ticks = Vec::new();
    let mut samples: Vec<ImuRecord> = Vec::with_capacity(64);
    let (mut imu, mut odom) = (Vec::<ImuMsg>::with_capacity(64), Vec::<OdomMsg>::with_capacity(4));
    let mut wheels = WheelSpeeds::ZERO;
    let (mut last_imu_s, mut last_odom_s) = (f64::NEG_INFINITY, f64::NEG_INFINITY);
    let mut next_odom_s = 0.0;
    let mut odom_error = [0.0_f64; 2];
    let mut goal_sent = false;
    let (mut reached_at, mut final_state) = (None, "");
    // For each silence longer than its timeout: the last good message before it, then the
    // delay to the first stopped tick.
    let mut stopped_from: Option<f64> = None;
    let mut watches: Vec<SilenceWatch> = plan
        .faults
        .iter()
        .filter(|f| match f.kind {
            FaultKind::ImuSilence => f.duration_s > imu_timeout,
            FaultKind::OdomSilence => f.duration_s > pose_timeout && plan.mode == RunMode::Track,
            _ => false,
        })
        .map(|f| SilenceWatch { fault: *f, since_s: None, delay_s: None })
        .collect();
    let steps = (time_limit_s / TICK_S).ceil() as u64;
    for k in 0..=steps {
        let t = k as f64 * TICK_S;
        samples.clear();
        robot.advance(t, wheels, &mut samples);
        imu.clear();
        odom.clear();
        // IMU: the sender's stamps, and the faults between it and the node.
        let jump_s = [(FaultKind::StampJumpBack, -1.0), (FaultKind::StampJumpForward, 1.0)]
            .iter()
            .filter_map(|(kind, sign)| fault(plan, *kind).filter(|f| t >= f.t_s).map(|f| sign * f.size))
            .sum::<f64>();
        if !active(plan, FaultKind::ImuSilence, t) {
            for s in &samples {
                let mut accel = s.accel_mps2;
                if active(plan, FaultKind::StuckValues, t) {
                    accel = *stuck.get_or_insert(accel);
                } else {
                    stuck = None;
                }
                if active(plan, FaultKind::NonFiniteBurst, t) {
                    let bad = if fault(plan, FaultKind::NonFiniteBurst).is_some_and(|f| f.size > 0.5) {
                        f64::INFINITY
                    } else {
                        f64::NAN
                    };
                    accel[2] = bad;
                }
                let mut msg = ImuMsg { stamp_s: s.t_s + SENDER_OFFSET_S + jump_s, accel_mps2: accel };
                if active(plan, FaultKind::FrozenImu, t) {
                    msg = *frozen.get_or_insert(msg);
                } else {
                    frozen = None;
                }
                imu.push(msg);
                if active(plan, FaultKind::DuplicateMessages, t) {
                    imu.push(msg);
                }
            }
        }
        if active(plan, FaultKind::OutOfOrder, t) {
            for pair in imu.chunks_exact_mut(2) {
                pair.swap(0, 1);
            }
        }
        // A new good message: finite values and a stamp after the last one sent.
        let mut new_message = false;
        for m in &imu {
            if m.accel_mps2.iter().all(|a| a.is_finite()) && m.stamp_s > last_stamp_sent {
                new_message = true;
            }
            if m.stamp_s > last_stamp_sent {
                last_stamp_sent = m.stamp_s;
            }
        }
        // A clock that jumps back makes later stamps look old: its messages count as new.
        if fault(plan, FaultKind::StampJumpBack).is_some_and(|f| t >= f.t_s)
            && imu.iter().any(|m| m.accel_mps2.iter().all(|a| a.is_finite()))
        {
            new_message = true;
        }
        if new_message {
            last_imu_s = t;
        }
        // Odometry at 50 Hz, with its own faults; Nav2 sees the true pose.
        let truth = robot.odometry();
        let slipping = active(plan, FaultKind::WheelSlip, t);
        if slipping {
            let extra = 0.3 * truth.speed_mps * TICK_S;
            odom_error[0] += extra * truth.pose.theta_rad.cos();
            odom_error[1] += extra * truth.pose.theta_rad.sin();
        }
        if let Some(f) = fault(plan, FaultKind::PoseReset).filter(|f| t >= f.t_s && t - TICK_S < f.t_s) {
            odom_error[0] += f.size;
            odom_error[1] -= 0.5 * f.size;
        }
        if t + 1e-9 >= next_odom_s {
            next_odom_s += ODOM_PERIOD_S;
            if !active(plan, FaultKind::OdomSilence, t) {
                let p = truth.pose;
                odom.push(OdomMsg {
                    stamp_s: truth.t_s + SENDER_OFFSET_S,
                    pose: Pose2::new(p.x_m + odom_error[0], p.y_m + odom_error[1], p.theta_rad),
                    speed_mps: truth.speed_mps * if slipping { 1.3 } else { 1.0 },
                });
                last_odom_s = t;
            }
        }
        let mut goal = None;
        if fault(plan, FaultKind::GoalBehind).is_some_and(|f| t >= f.t_s) && !goal_sent {
            goal_sent = true;
            let p = truth.pose;
            let behind = [p.x_m - 4.0 * p.theta_rad.cos(), p.y_m - 4.0 * p.theta_rad.sin()];
            match plan.mode {
                RunMode::Track => goal = Some([behind[0] + odom_error[0], behind[1] + odom_error[1]]),
                RunMode::Limit => nav2.goal = behind,
            }
        }
        let out = task.step(t, &Inputs { imu: &imu, odom: &odom, goal, shutdown: false });
        let status = out.status;
        final_state = out.state;
        if status.v_max_mps > v_lim + EPS || !status.v_max_mps.is_finite() {
            check.fail(t, "v-max-within-v-lim", format!("V_max {} > V_lim {v_lim}", status.v_max_mps));
        }
        let imu_silent = t - last_imu_s > imu_timeout + TICK_S + EPS;
        let stopped_now = match plan.mode {
            RunMode::Track => out.command == Some(Twist2::default()) && out.state.starts_with("stopped"),
            RunMode::Limit => out.speed_limit_mps.or(nav2.speed_limit_mps()) == Some(stop_limit),
        };
        stopped_from = if stopped_now { stopped_from.or(Some(t)) } else { None };
        let odom_silent = t - last_odom_s > pose_timeout + TICK_S + EPS;
        let cmd_speed = match plan.mode {
            RunMode::Track => {
                let twist = out.command.unwrap_or_default();
                if twist.linear_mps.abs() > status.v_max_mps + EPS {
                    check.fail(
                        t,
                        "command-within-v-max",
                        format!("|v| {} > V_max {}", twist.linear_mps.abs(), status.v_max_mps),
                    );
                }
                let stopped = twist == Twist2::default() && out.state.starts_with("stopped");
                for (name, silent, since) in
                    [("IMU", imu_silent, last_imu_s), ("odometry", odom_silent, last_odom_s)]
                {
                    if silent && twist != Twist2::default() {
                        check.fail(
                            t,
                            "silence-stops-the-robot",
                            format!("no good {name} for {:.3} s, command {twist:?}", t - since),
                        );
                    }
                }
                for w in &mut watches {
                    let since = if w.fault.kind == FaultKind::ImuSilence { last_imu_s } else { last_odom_s };
                    w.observe(t, since, stopped.then_some(stopped_from.unwrap_or(t)));
                }
                wheels = robot.wheels_for(twist.linear_mps, twist.angular_radps);
                twist.linear_mps.abs()
            }
            RunMode::Limit => {
                if let Some(limit) = out.speed_limit_mps {
                    if !(limit.is_finite() && limit >= stop_limit - EPS) {
                        check.fail(t, "limit-finite-and-above-stop", format!("published {limit}"));
                    }
                    nav2.set_speed_limit(limit);
                }
                if imu_silent && nav2.speed_limit_mps() != Some(stop_limit) {
                    check.fail(
                        t,
                        "silence-stops-the-robot",
                        format!(
                            "no good IMU for {:.3} s, limit {:?}",
                            t - last_imu_s,
                            nav2.speed_limit_mps()
                        ),
                    );
                }
                let stopped = nav2.speed_limit_mps() == Some(stop_limit);
                for w in &mut watches {
                    w.observe(t, last_imu_s, stopped.then_some(stopped_from.unwrap_or(t)));
                }
                let twist = nav2.twist(&truth.pose);
                if nav2.speed_limit_mps().is_some()
                    && twist.linear_mps > status.v_max_mps.max(stop_limit) + EPS
                {
                    check.fail(
                        t,
                        "nav2-within-v-max",
                        format!("Nav2 drives {} > V_max {}", twist.linear_mps, status.v_max_mps),
                    );
                }
                wheels = robot.wheels_for(twist.linear_mps, twist.angular_radps);
                twist.linear_mps.abs()
            }
        };
        if keep_ticks {
            ticks.push(Tick {
                t_s: t,
                cmd_speed_mps: cmd_speed,
                v_max_mps: status.v_max_mps,
                speed_limit_mps: (plan.mode == RunMode::Limit).then(|| nav2.speed_limit_mps()).flatten(),
                state: out.state,
                speed_mps: truth.speed_mps,
            });
        }
        let arrived = match plan.mode {
            RunMode::Track => status.state == lqri_core::DriveState::Arrived,
            RunMode::Limit => nav2.reached(),
        };
        if arrived && reached_at.is_none() {
            reached_at = Some(t);
        }
        if reached_at.is_some_and(|r| t >= r + 1.0) {
            break;
        }
    }
    let reached = reached_at.is_some();
    if !reached && !final_state.starts_with("stopped") {
        check.fail(
            time_limit_s,
            "reached-or-stopped",
            format!("ended in state {final_state:?} without reaching the goal"),
        );
    }
    check.max_delay_s = watches
        .iter()
        .filter_map(|w| w.delay_s)
        .fold(None, |m: Option<f64>, d| Some(m.map_or(d, |m| m.max(d))));
    Ok(RunOutcome {
        plan: plan.clone(),
        reached,
        final_state,
        violations: check.violations,
        violation_count: check.count,
        max_stop_delay_s: check.max_delay_s,
        simulated_s: robot.time_s(),
        ticks,
    })
}

/// One silence fault's stop delay.
struct SilenceWatch {
    fault: Fault,
    since_s: Option<f64>,
    delay_s: Option<f64>,
}

impl SilenceWatch {
    /// At tick `t_s`, with the sensor's last good message at `last_good_s` and the robot
    /// stopped since `stopped_since_s` (if it is): the delay is from the last good message
    /// to the stop, which may have come before the silence (another fault stopped it).
    fn observe(&mut self, t_s: f64, last_good_s: f64, stopped_since_s: Option<f64>) {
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
