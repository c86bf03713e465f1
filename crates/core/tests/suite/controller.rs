//! The composed LQR-I controller: invariants on arbitrary input, rejection of bad samples,
//! the watchdog, and closed-loop behaviour on a kinematic plant with speed-dependent vibration.
// A test file: clippy.toml lets tests unwrap and index, and this marks its helpers as tests
// too (clippy counts only `#[test]` functions and `cfg(test)` items: rust-clippy#13981).
#![cfg(test)]

use lqri_core::config::{ControllerConfig, Mode};
use lqri_core::controller::{DriveState, LqriController, StopReason};
use lqri_core::model::{Pose2, WheelSpeeds};
use lqri_core::ratio::WindowEnd;
use lqri_testing::assert_close;
use proptest::prelude::*;
use std::f64::consts::TAU;

const G: f64 = 9.81;

/// A kinematic robot (eq. 2, Euler at 1 kHz) whose IMU reads gravity plus a 15 Hz vibration
/// of amplitude `vib_per_mps`·speed and a little noise, sampled at 60 Hz; the controller
/// ticks at 100 Hz.
struct Plant {
    pose: Pose2,
    speed_mps: f64,
    vib_per_mps: f64,
}

struct Run {
    reached_at_s: Option<f64>,
    ratios: Vec<(f64, f64)>,
    max_cmd_over_vmax: f64,
    mean_speed_mps: f64,
}

fn drive(config: &ControllerConfig, vib_per_mps: f64, t_end_s: f64) -> Run {
    let mut ctl = LqriController::new(&config.validate().unwrap());
    let mut plant = Plant { pose: Pose2::default(), speed_mps: 0.0, vib_per_mps };
    let mut wheels = WheelSpeeds::ZERO;
    let mut run = Run { reached_at_s: None, ratios: vec![], max_cmd_over_vmax: 0.0, mean_speed_mps: 0.0 };
    let (mut dist, mut moving_s) = (0.0, 0.0);
    for ms in 0..(t_end_s * 1000.0) as u64 {
        let t = ms as f64 / 1000.0;
        if ms % 10 == 0 {
            ctl.update_pose(t, plant.pose);
            let cmd = ctl.tick(t);
            wheels = cmd.wheels;
            run.max_cmd_over_vmax = run.max_cmd_over_vmax.max(wheels.body_speed_mps() - cmd.status.v_max_mps);
            if cmd.status.state == DriveState::Arrived && run.reached_at_s.is_none() {
                run.reached_at_s = Some(t);
            }
        }
        // IMU at 60 Hz: sample k at k/60 s.
        if (ms * 60) % 1000 < 60 {
            // Plus a little sensor noise: a real IMU is never bit-for-bit constant.
            let vib =
                plant.vib_per_mps * plant.speed_mps * (TAU * 15.0 * t).sin() + 0.01 * (ms as f64 * 0.7).sin();
            if let Some(WindowEnd::Ratio(r)) = ctl.push_imu(t, [0.0, 0.0, G + vib]) {
                run.ratios.push((t, r));
            }
        }
        let d = ctl.model().state_derivative(plant.pose.theta_rad, wheels);
        plant.pose.x_m += d[0] * 1e-3;
        plant.pose.y_m += d[1] * 1e-3;
        plant.pose.theta_rad += d[2] * 1e-3;
        plant.speed_mps = wheels.body_speed_mps();
        if run.reached_at_s.is_none() {
            dist += plant.speed_mps * 1e-3;
            moving_s += 1e-3;
        }
    }
    run.mean_speed_mps = dist / moving_s;
    run
}

#[test]
fn closed_loop_holds_r_near_r0_and_arrives() {
    // Amplitude 8 m/s² per m/s: r = r0 = 0.1 at about 0.82 m/s (gravity's DC in the window).
    let run = drive(&ControllerConfig::paper(), 8.0, 40.0);
    let reached = run.reached_at_s.expect("reaches the waypoint");
    let settled: Vec<f64> =
        run.ratios.iter().filter(|(t, _)| *t > 8.0 && *t < reached - 3.0).map(|(_, r)| *r).collect();
    assert!(settled.len() >= 5, "{} settled windows", settled.len());
    let mean = settled.iter().sum::<f64>() / settled.len() as f64;
    assert_close!(mean, 0.1, 0.03, "mean r after settling {mean}");
    assert!(run.mean_speed_mps < 1.0 && run.mean_speed_mps > 0.6, "mean speed {}", run.mean_speed_mps);
    assert!(run.max_cmd_over_vmax <= 1e-12);
}

#[test]
fn open_loop_follows_v0() {
    let config = ControllerConfig { mode: Mode::OpenLoop, ..ControllerConfig::paper() };
    let run = drive(&config, 8.0, 30.0);
    let reached = run.reached_at_s.expect("reaches the waypoint");
    // 15 m at 1 m/s, slowing only in the last few decimetres.
    assert!((15.0..17.5).contains(&reached), "reached at {reached} s");
    // r is above r0 in every window while cruising at 1 m/s.
    assert!(run.ratios.iter().filter(|(t, _)| *t > 2.0 && *t < 14.0).all(|(_, r)| *r > 0.1));
}

#[test]
fn watchdog_stops_without_fresh_data() {
    let mut ctl = LqriController::new(&ControllerConfig::paper().validate().unwrap());
    assert_eq!(ctl.tick(0.0).status.state, DriveState::Stopped(StopReason::NoPose));
    ctl.update_pose(0.0, Pose2::default());
    assert_eq!(ctl.tick(0.0).status.state, DriveState::Stopped(StopReason::ImuStale));
    ctl.push_imu(0.0, [0.0, 0.0, G]);
    let cmd = ctl.tick(0.01);
    assert_eq!(cmd.status.state, DriveState::Tracking);
    assert!(cmd.wheels.body_speed_mps() > 0.9);
    let cmd = ctl.tick(0.6);
    assert_eq!(cmd.status.state, DriveState::Stopped(StopReason::PoseStale));
    assert_eq!(cmd.wheels, WheelSpeeds::ZERO);
    ctl.update_pose(0.6, Pose2::default());
    assert_eq!(ctl.tick(0.6).status.state, DriveState::Stopped(StopReason::ImuStale));
    ctl.push_imu(0.6, [0.0, 0.0, G]);
    assert_eq!(ctl.tick(0.61).status.state, DriveState::Tracking);
}

#[test]
fn bad_samples_are_rejected_counted_and_never_reach_the_command() {
    let mut ctl = LqriController::new(&ControllerConfig::paper().validate().unwrap());
    assert!(ctl.update_pose(0.0, Pose2::default()).taken());
    assert!(!ctl.update_pose(0.01, Pose2::new(f64::NAN, 0.0, 0.0)).taken());
    assert!(!ctl.update_pose(f64::INFINITY, Pose2::default()).taken());
    // A full window with one NaN: discarded, V_max holds at V0.
    let mut ends = vec![];
    for k in 0..60 {
        let az = if k == 10 { f64::NAN } else { G + 5.0 * (TAU * 15.0 * k as f64 / 60.0).sin() };
        ends.extend(ctl.push_imu(k as f64 / 60.0, [0.0, 0.0, az]));
    }
    assert_eq!(ends, vec![WindowEnd::Discarded]);
    // Duplicate and backwards stamps are rejected without consuming a slot.
    ctl.push_imu(59.0 / 60.0, [0.0, 0.0, G]);
    ctl.push_imu(0.5, [0.0, 0.0, G]);
    let cmd = ctl.tick(1.0);
    assert_eq!(cmd.status.v_max_mps, 1.0);
    assert_eq!(cmd.status.last_ratio, None);
    let c = cmd.status.counts;
    assert_eq!((c.rejected_pose, c.rejected_imu, c.discarded_windows, c.completed_windows), (2, 3, 1, 0));
    assert!(cmd.wheels.left_mps.is_finite() && cmd.wheels.right_mps.is_finite());
}

#[test]
fn imu_gap_restarts_the_window() {
    let mut ctl = LqriController::new(&ControllerConfig::paper().validate().unwrap());
    for k in 0..30 {
        assert_eq!(ctl.push_imu(k as f64 / 60.0, [0.0, 0.0, G]), None);
    }
    // A 0.1 s gap: the 30-sample partial window is dropped; 60 more complete a new one.
    let mut ends = vec![];
    for k in 0..60 {
        ends.extend(ctl.push_imu(0.6 + k as f64 / 60.0, [0.0, 0.0, G]));
    }
    assert!(matches!(ends[..], [WindowEnd::Ratio(_)]), "{ends:?}");
    let c = ctl.counts();
    assert_eq!((c.imu_gaps, c.discarded_windows, c.completed_windows), (1, 1, 1));
}

#[test]
fn reaches_several_waypoints_in_turn() {
    for mut config in [ControllerConfig::paper(), ControllerConfig::default()] {
        config.tracking.waypoints = vec![[2.0, 0.0], [2.0, 2.0], [0.0, 2.0]];
        config.lqr.relinearize_period_s = 0.0;
        let run = drive(&config, 0.0, 40.0);
        assert!(run.reached_at_s.is_some());
    }
}

#[derive(Debug, Clone)]
enum Input {
    Imu(f64, [f64; 3]),
    Pose(f64, Pose2),
    Tick(f64),
}

fn wild() -> impl Strategy<Value = f64> {
    prop_oneof![
        8 => -1e3..1e3f64,
        1 => Just(f64::NAN),
        1 => Just(f64::INFINITY),
        1 => Just(f64::NEG_INFINITY),
        1 => -1e300..1e300f64,
    ]
}

fn input() -> impl Strategy<Value = Input> {
    let dt = 0.0..0.05f64;
    prop_oneof![
        (dt.clone(), [wild(), wild(), wild()]).prop_map(|(dt, a)| Input::Imu(dt, a)),
        (dt.clone(), wild(), wild(), wild()).prop_map(|(dt, x, y, t)| Input::Pose(dt, Pose2::new(x, y, t))),
        dt.prop_map(Input::Tick),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, rng_seed: proptest::test_runner::RngSeed::Fixed(99), ..ProptestConfig::default() })]

    /// Whatever arrives, every command is finite and its speed ≤ V_max ≤ V_lim.
    #[test]
    fn commands_are_finite_and_bounded(inputs in proptest::collection::vec(input(), 1..400), open in any::<bool>(), ki in 0.1..50.0f64, paper in any::<bool>()) {
        let mut config = if paper { ControllerConfig::paper() } else { ControllerConfig::default() };
        config.regulator.ki = ki;
        if open { config.mode = Mode::OpenLoop; }
        let mut ctl = LqriController::new(&config.validate().unwrap());
        let mut t = 0.0;
        for i in inputs {
            match i {
                Input::Imu(dt, a) => { t += dt; ctl.push_imu(t, a); }
                Input::Pose(dt, p) => { t += dt; ctl.update_pose(t, p); }
                Input::Tick(dt) => {
                    t += dt;
                    let c = ctl.tick(t);
                    let s = c.status;
                    prop_assert!(c.wheels.left_mps.is_finite() && c.wheels.right_mps.is_finite());
                    prop_assert!(c.twist.linear_mps.is_finite() && c.twist.angular_radps.is_finite());
                    prop_assert!(c.wheels.body_speed_mps() <= s.v_max_mps * (1.0 + 1e-12));
                    prop_assert!((0.0..=2.0).contains(&s.v_max_mps));
                    if let Some(r) = s.last_ratio { prop_assert!((0.0..=1.0).contains(&r)); }
                }
            }
        }
    }
}

#[test]
fn a_controller_restarted_with_live_settings_starts_at_their_v0() {
    let config = lqri_core::ControllerConfig::default();
    let mut tuned = config.clone();
    tuned.regulator.v0_mps = 0.7;
    tuned.regulator.r0 = 0.05;
    let live = lqri_core::LiveConfig::of(&tuned.validate().unwrap());
    let ctl = lqri_core::LqriController::restarted(&config.validate().unwrap(), &live);
    assert_eq!(ctl.v_max_mps(), 0.7);
    assert_eq!(ctl.target_limit_mps(), 0.7);
}

#[test]
fn absurd_but_finite_poses_are_rejected_and_the_watchdog_stops_the_robot() {
    // A driver sending (1e300, -1e300): finite, and no robot's. It used to be driven on (up to
    // 1.87 m/s, reversing).
    let mut config = lqri_core::ControllerConfig::default();
    config.tracking.waypoints = vec![[10.0, 0.0]];
    let mut ctl = LqriController::new(&config.validate().unwrap());
    let mut moving_at = None;
    for k in 0..300u32 {
        let t = f64::from(k) * 0.01;
        if k % 2 == 0 {
            ctl.push_imu(t, [0.0, 0.0, 9.81 + (t * 90.0).sin()]);
        }
        let pose =
            if k < 100 { Pose2::new(0.01 * f64::from(k), 0.0, 0.0) } else { Pose2::new(1e300, -1e300, 0.0) };
        ctl.update_pose(t, pose);
        // An absurd measured speed is not the robot's either.
        ctl.update_speed(t, if k < 100 { 0.5 } else { 1e6 });
        let cmd = ctl.tick(t);
        if k >= 100 && cmd.twist.linear_mps.abs() > 1e-9 {
            moving_at = Some(t);
        }
    }
    let counts = ctl.counts();
    assert_eq!(counts.rejected_pose, 200, "{counts:?}");
    // Driven on the last good pose until the pose timeout (0.5 s), then stopped for good.
    assert!(moving_at.is_none_or(|t| t <= 1.0 + 0.5 + 0.01), "moving at {moving_at:?}");
    assert_eq!(ctl.tick(3.0).status.state, DriveState::Stopped(StopReason::PoseStale));
}

/// A robot standing still at the origin, its 60 Hz IMU reading `z(t)` for `seconds`; the
/// controller's V_max after each tick, and the controller.
fn imu_run(z: impl Fn(f64) -> f64, seconds: f64) -> (Vec<f64>, LqriController) {
    let mut config = lqri_core::ControllerConfig::default();
    config.tracking.waypoints = vec![[10.0, 0.0]];
    let mut ctl = LqriController::new(&config.validate().unwrap());
    let mut v = Vec::new();
    let mut next_sample = 0u32;
    for k in 0..(seconds * 100.0) as u32 {
        let t = f64::from(k) * 0.01;
        while f64::from(next_sample) / 60.0 <= t {
            let ts = f64::from(next_sample) / 60.0;
            ctl.push_imu(ts, [0.0, 0.0, z(ts)]);
            next_sample += 1;
        }
        ctl.update_pose(t, Pose2::new(0.0, 0.0, 0.0));
        ctl.update_speed(t, 1.0);
        v.push(ctl.tick(t).status.v_max_mps);
    }
    (v, ctl)
}

#[test]
fn readings_beyond_the_accelerometers_range_are_no_vibration() {
    // ±1e6 m/s²: once taken as vibration (a stop for 0.75 s, then driving again at 0.56 m/s).
    let (_, mut ctl) = imu_run(|t| if (t * 60.0).round() as u32 % 2 == 0 { 1e6 } else { -1e6 }, 3.0);
    let counts = ctl.counts();
    assert!(counts.rejected_imu >= 179 && counts.completed_windows == 0, "{counts:?}");
    assert_eq!(ctl.tick(3.0).status.state, DriveState::Stopped(StopReason::ImuStale));
}

#[test]
fn a_saturated_accelerometer_brings_the_limit_down_at_the_first_window() {
    // A slow swing of ±16 g about g, clipped at the range: little content above f_th, so r
    // alone would say smooth ground, but the accelerometer saturated, and the ground shakes
    // harder than it can tell.
    let range = lqri_core::config::DEFAULT_IMU_RANGE_MPS2;
    let g = lqri_core::config::STANDARD_GRAVITY_MPS2;
    let (v, ctl) = imu_run(|t| (g + 16.0 * g * (std::f64::consts::TAU * t).sin()).clamp(-range, range), 2.5);
    assert_eq!(ctl.counts().completed_windows, 2);
    // V0 = 1 m/s before the first window (1 s); after it the limit has halved at least: the
    // scale-free law takes r as 4·r0 at gain 1 and slope 2 (ln V falls by ln 4 / 2).
    // (V_max follows the regulator's limit at max_accel_mps2 = 1 m/s²: there 0.5 s later.)
    let after = v[180];
    assert!(after <= 0.5 + 1e-9, "V_max {after} m/s after the first saturated window");
}
