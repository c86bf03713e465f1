//! One run: the simulator's robot, the faults between it and the node task, the task, and
//! (in limit mode) a simulated Nav2 that obeys the published limit with Nav2's semantics.
//! The invariants are checked on every tick.

use lqri_core::{ControllerConfig, Gravity, Twist2, WheelSpeeds};
use lqri_node::task::{GoalMsg, Inputs, NodeTask, Notice, Outputs};
use lqri_node::{NodeConfig, NodeMode};
use lqri_sim::Scenario;
use lqri_sim::robot::{Odometry, Robot};
use lqri_sim::scenario::{SurfaceRef, TerrainSegment, VehicleRef};
use lqri_sim::vehicle::VehicleParams;
use serde::Serialize;

use crate::channel::{OdomLink, Sensors, fault};
pub use crate::check::Violation;
use crate::check::{Checker, HostileWatch, SilenceWatch};
use crate::error::RunError;
use crate::nav2::Nav2;
use crate::plan::{Fault, FaultKind, RunMode, RunPlan, Size, Vehicle};

/// The node's tick, s.
pub const TICK_S: f64 = 0.01;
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

/// Time a run is allowed to recover from each fault, s.
const RECOVERY_S: f64 = 10.0;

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
    let configured_for_removed = plan
        .faults
        .iter()
        .any(|f| f.kind == FaultKind::GravityRemoved && f.size == Size::NodeConfigured(true));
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

/// A run set up: the robot on its terrain, the node task, Nav2, and the numbers the checks
/// hold them to.
struct Setup {
    robot: Robot,
    task: NodeTask,
    nav2: Nav2,
    config: NodeConfig,
    time_limit_s: f64,
}

fn setup(plan: &RunPlan) -> Result<Setup, RunError> {
    let mut vehicle = VehicleParams::preset(plan.vehicle.preset())?;
    let nominal_rate_hz = vehicle.imu.rate_hz;
    if let Some(Fault { size: Size::RateFactor(factor), .. }) = fault(plan, FaultKind::ImuRateOff) {
        vehicle.imu.rate_hz = nominal_rate_hz * factor;
    }
    if fault(plan, FaultKind::GravityRemoved).is_some() {
        vehicle.imu.gravity = Gravity::Removed;
    }
    let config = node_config(plan, &vehicle, nominal_rate_hz);
    let distance_m = plan.goal[0].hypot(plan.goal[1]);
    // The whole way at the floor speed; once more after a pose reset (the odometry then says
    // the robot is back at its start, so it drives the whole way again); and each fault's
    // length, with time to recover from it (a frozen IMU holds the robot until a window of
    // live data has come).
    let reset_s = fault(plan, FaultKind::PoseReset).map_or(0.0, |f| f.t_s);
    let faults_s: f64 =
        plan.faults.iter().filter(|f| !f.kind.whole_run()).map(|f| f.duration_s + RECOVERY_S).sum();
    let time_limit_s =
        (distance_m / config.controller.regulator.v_min_mps + 20.0).min(200.0) + reset_s + faults_s;
    let mut scenario = Scenario::paper("fault-run", &[], lqri_core::Mode::ClosedLoop, 4.0, plan.seed);
    scenario.vehicle = VehicleRef::Params(Box::new(vehicle.clone()));
    scenario.terrain = plan
        .terrain
        .iter()
        .map(|(from_m, s)| TerrainSegment { from_m: *from_m, surface: SurfaceRef::Preset((*s).into()) })
        .collect();
    scenario.controller.tracking.waypoints = vec![plan.goal, [-plan.goal[0], -plan.goal[1]]];
    scenario.controller.ratio.fs_hz = vehicle.imu.rate_hz;
    let resolved = scenario.resolve()?;
    let robot = Robot::new(&resolved)?;
    let task = NodeTask::new(&config)?;
    let nav2 = Nav2::new(plan.nav2, plan.goal, plan.nav2_speed_mps, vehicle.max_speed_mps);
    Ok(Setup { robot, task, nav2, config, time_limit_s })
}

/// What one tick's checks see.
struct TickView<'a> {
    t: f64,
    out: &'a Outputs,
    truth: &'a Odometry,
    imu_silent: bool,
    odom_silent: bool,
    last_imu_s: f64,
    last_odom_s: f64,
    stopped_from: Option<f64>,
}

/// Track mode: the command within `V_max`, a silence stopping the robot; the wheels for the
/// command and the speed commanded.
fn track_tick(
    v: &TickView,
    robot: &Robot,
    watches: &mut [SilenceWatch],
    check: &mut Checker,
) -> (WheelSpeeds, f64) {
    let (t, out) = (v.t, v.out);
    let twist = out.command.unwrap_or_default();
    if twist.linear_mps.abs() > out.status.v_max_mps + EPS {
        check.fail(
            t,
            "command-within-v-max",
            format!("|v| {} > V_max {}", twist.linear_mps.abs(), out.status.v_max_mps),
        );
    }
    let stopped = twist == Twist2::default() && out.state.starts_with("stopped");
    for (name, silent, since) in
        [("IMU", v.imu_silent, v.last_imu_s), ("odometry", v.odom_silent, v.last_odom_s)]
    {
        if silent && twist != Twist2::default() {
            check.fail(
                t,
                "silence-stops-the-robot",
                format!("no good {name} for {:.3} s, command {twist:?}", t - since),
            );
        }
    }
    for w in watches {
        let since = if w.fault.kind == FaultKind::ImuSilence { v.last_imu_s } else { v.last_odom_s };
        w.observe(t, since, stopped.then_some(v.stopped_from.unwrap_or(t)));
    }
    (robot.wheels_for(twist.linear_mps, twist.angular_radps), twist.linear_mps.abs())
}

/// Limit mode: every published limit finite and above the stop limit, a silence holding Nav2
/// at the stop limit, Nav2 within `V_max`; the wheels for Nav2's command and its speed.
fn limit_tick(
    v: &TickView,
    robot: &Robot,
    nav2: &mut Nav2,
    stop_limit: f64,
    watches: &mut [SilenceWatch],
    check: &mut Checker,
) -> (WheelSpeeds, f64) {
    let (t, out) = (v.t, v.out);
    if let Some(limit) = out.speed_limit_mps {
        if !(limit.is_finite() && limit >= stop_limit - EPS) {
            check.fail(t, "limit-finite-and-above-stop", format!("published {limit}"));
        }
        nav2.set_speed_limit(limit);
    }
    if v.imu_silent && nav2.speed_limit_mps() != Some(stop_limit) {
        check.fail(
            t,
            "silence-stops-the-robot",
            format!("no good IMU for {:.3} s, limit {:?}", t - v.last_imu_s, nav2.speed_limit_mps()),
        );
    }
    let stopped = nav2.speed_limit_mps() == Some(stop_limit);
    for w in watches {
        w.observe(t, v.last_imu_s, stopped.then_some(v.stopped_from.unwrap_or(t)));
    }
    let twist = nav2.twist(&v.truth.pose);
    if nav2.speed_limit_mps().is_some() && twist.linear_mps > out.status.v_max_mps.max(stop_limit) + EPS {
        check.fail(
            t,
            "nav2-within-v-max",
            format!("Nav2 drives {} > V_max {}", twist.linear_mps, out.status.v_max_mps),
        );
    }
    (robot.wheels_for(twist.linear_mps, twist.angular_radps), twist.linear_mps.abs())
}

/// The node's step at `t` with this tick's messages, goals in the odometry's frame; the
/// operator sends the goal again (`resend`) once the node says it took an odometry reset.
fn node_step(
    task: &mut NodeTask,
    sensors: &Sensors,
    plan: &RunPlan,
    t: f64,
    goal: Option<[f64; 2]>,
    resend: &mut Option<[f64; 2]>,
    hostile: &mut HostileWatch,
) -> Outputs {
    let frame = OdomLink::frame(plan, t);
    let inputs = Inputs {
        imu: &sensors.imu,
        odom: &sensors.odom,
        odom_frame: (!sensors.odom.is_empty()).then_some(frame),
        goal: goal.or(resend.take()).map(|xy| GoalMsg { xy, frame_id: frame }),
        ..Inputs::default()
    };
    if inputs.goal.is_some() {
        hostile.goal_sent(t);
    }
    let out = task.step(t, &inputs);
    if out.notices.iter().any(|n| *n == Notice::OdometryReset) && plan.mode == RunMode::Track {
        *resend = Some(sensors.goal_in_odometry(plan));
    }
    out
}

/// Runs `plan`; `keep_ticks` keeps every tick for the CSV.
pub fn run(plan: &RunPlan, keep_ticks: bool) -> Result<RunOutcome, RunError> {
    let Setup { mut robot, mut task, mut nav2, config, time_limit_s } = setup(plan)?;
    let stop_limit = config.ros.stop_limit_mps;
    let v_lim = config.controller.regulator.v_lim_mps;
    let (imu_timeout, pose_timeout) =
        (config.controller.watchdog.imu_timeout_s, config.controller.watchdog.pose_timeout_s);
    let mut sensors = Sensors::new(config.controller.imu.range_mps2);
    let mut hostile = HostileWatch::new(plan);
    // A goal the operator sends again: after the node said the odometry was reset.
    let mut resend: Option<[f64; 2]> = None;
    let mut last_status = None;
    let mut check = Checker::default();
    let mut ticks = Vec::new();
    let mut wheels = WheelSpeeds::ZERO;
    let (mut reached_at, mut final_state) = (None, "");
    let mut stopped_from: Option<f64> = None;
    let mut watches = silence_watches(plan, imu_timeout, pose_timeout);
    let steps = (time_limit_s / TICK_S).ceil() as u64;
    for k in 0..=steps {
        let t = k as f64 * TICK_S;
        // The sensors through their faults; Nav2 sees the true pose.
        let (truth, goal) = sensors.sense(plan, t, &mut robot, wheels, &mut nav2);
        let (last_imu_s, last_odom_s) = (sensors.last_imu_s, sensors.last_odom_s);
        let out = node_step(&mut task, &sensors, plan, t, goal, &mut resend, &mut hostile);
        let status = out.status;
        last_status = Some(status);
        final_state = out.state;
        if status.v_max_mps > v_lim + EPS || !status.v_max_mps.is_finite() {
            check.fail(t, "v-max-within-v-lim", format!("V_max {} > V_lim {v_lim}", status.v_max_mps));
        }
        let stopped_now = match plan.mode {
            RunMode::Track => out.command == Some(Twist2::default()) && out.state.starts_with("stopped"),
            RunMode::Limit => out.speed_limit_mps.or(nav2.speed_limit_mps()) == Some(stop_limit),
        };
        stopped_from = if stopped_now { stopped_from.or(Some(t)) } else { None };
        let view = TickView {
            t,
            out: &out,
            truth: &truth,
            imu_silent: t - last_imu_s > imu_timeout + TICK_S + EPS,
            odom_silent: t - last_odom_s > pose_timeout + TICK_S + EPS,
            last_imu_s,
            last_odom_s,
            stopped_from,
        };
        let cmd_speed;
        (wheels, cmd_speed) = match plan.mode {
            RunMode::Track => track_tick(&view, &robot, &mut watches, &mut check),
            RunMode::Limit => limit_tick(&view, &robot, &mut nav2, stop_limit, &mut watches, &mut check),
        };
        hostile.observe(t, cmd_speed, &status, &mut check);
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
        if reached_at.is_none() && arrived(plan.mode, &status, &nav2) {
            reached_at = Some(t);
        }
        if reached_at.is_some_and(|r| t >= r + 1.0) {
            break;
        }
    }
    if let Some(status) = &last_status {
        hostile.finish(robot.time_s(), config.controller.ratio.window_s, status, &mut check);
    }
    let reached = reached_at.is_some();
    end_check(reached, final_state, time_limit_s, &mut check);
    Ok(outcome(plan, (reached, final_state), check, &watches, robot.time_s(), ticks))
}

/// The goal reached: the node says so in track mode, Nav2 in limit mode.
fn arrived(mode: RunMode, status: &lqri_core::Status, nav2: &Nav2) -> bool {
    match mode {
        RunMode::Track => status.state == lqri_core::DriveState::Arrived,
        RunMode::Limit => nav2.reached(),
    }
}

/// A run ends at its goal or stopped and saying why: anything else is a violation.
fn end_check(reached: bool, final_state: &str, time_limit_s: f64, check: &mut Checker) {
    if !reached && !final_state.starts_with("stopped") {
        let detail = format!("ended in state {final_state:?} without reaching the goal");
        check.fail(time_limit_s, "reached-or-stopped", detail);
    }
}

/// For each silence longer than its timeout, a watch: the last good message before it, then
/// the delay to the first stopped tick.
fn silence_watches(plan: &RunPlan, imu_timeout_s: f64, pose_timeout_s: f64) -> Vec<SilenceWatch> {
    plan.faults
        .iter()
        .filter(|f| match f.kind {
            FaultKind::ImuSilence => f.duration_s > imu_timeout_s,
            FaultKind::OdomSilence => f.duration_s > pose_timeout_s && plan.mode == RunMode::Track,
            _ => false,
        })
        .map(|f| SilenceWatch::new(*f))
        .collect()
}

/// How the run ended: whether it reached its goal and its final state, what the checks found.
fn outcome(
    plan: &RunPlan,
    (reached, final_state): (bool, &'static str),
    check: Checker,
    watches: &[SilenceWatch],
    simulated_s: f64,
    ticks: Vec<Tick>,
) -> RunOutcome {
    let max_stop_delay_s = watches
        .iter()
        .filter_map(|w| w.delay_s)
        .fold(None, |m: Option<f64>, d| Some(m.map_or(d, |m| m.max(d))));
    RunOutcome {
        plan: plan.clone(),
        reached,
        final_state,
        violations: check.violations,
        violation_count: check.count,
        max_stop_delay_s,
        simulated_s,
        ticks,
    }
}
