//! What a real robot needs beyond the paper: the gravity check, the floor, the command's rate
//! limits, anti-windup through the measured speed, and configurations that cannot fail once
//! validated.
// A test file: clippy.toml lets tests unwrap and index, and this marks its helpers as tests
// too (clippy counts only `#[test]` functions and `cfg(test)` items: rust-clippy#13981).
#![cfg(test)]

use lqri_core::config::{Axis, ControllerConfig, Gravity, STANDARD_GRAVITY_MPS2 as G, SignalConfig};
use lqri_core::controller::{DriveState, LqriController, StopReason};
use lqri_core::model::Pose2;
use lqri_core::ratio::WindowEnd;
use lqri_testing::assert_close;
use proptest::prelude::*;
use std::f64::consts::TAU;

/// A controller with somewhere to drive: the robot defaults have no waypoint.
fn controller(config: &ControllerConfig) -> LqriController {
    let mut config = config.clone();
    if config.tracking.waypoints.is_empty() {
        config.tracking.waypoints = vec![[15.0, 0.0]];
    }
    LqriController::new(&config.validate().expect("valid configuration"))
}

/// One second of 60 Hz samples from `t0_s`: `z(t)` on the z axis, nothing else.
fn window(ctl: &mut LqriController, t0_s: f64, z: impl Fn(f64) -> f64) -> Vec<WindowEnd> {
    (0..60)
        .filter_map(|k| {
            let t = t0_s + k as f64 / 60.0;
            ctl.push_imu(t, [0.0, 0.0, z(t)])
        })
        .collect()
}

fn vibration(t: f64) -> f64 {
    0.3 * (TAU * 15.0 * t).sin()
}

#[test]
fn a_gravity_removed_imu_stops_the_robot_and_says_which_setting_fits() {
    let mut ctl = controller(&ControllerConfig::default());
    ctl.update_pose(0.0, Pose2::default());
    window(&mut ctl, 0.0, vibration);
    ctl.update_pose(1.0, Pose2::default());
    let cmd = ctl.tick(1.0);
    assert_eq!(cmd.status.state, DriveState::Stopped(StopReason::ImuGravity));
    assert_eq!(cmd.twist.linear_mps, 0.0);
    let fault = ctl.gravity_fault().expect("a fault");
    assert_eq!((fault.setting, fault.fits), (Gravity::Included, Some(Gravity::Removed)));
    assert!(fault.mean_z_mps2.abs() < 0.1, "{fault:?}");
    // The regulator did not act on the meaningless ratio (about 1 without gravity's DC).
    assert_eq!(cmd.status.v_max_mps, ControllerConfig::default().regulator.v0_mps);
}

#[test]
fn with_gravity_removed_set_the_same_imu_drives_with_the_papers_ratio() {
    let mut config = ControllerConfig::default();
    config.imu.gravity = Gravity::Removed;
    let mut removed = controller(&config);
    let mut included = controller(&ControllerConfig::default());
    let ends_removed = window(&mut removed, 0.0, vibration);
    let ends_included = window(&mut included, 0.0, |t| G + vibration(t));
    // Adding g back gives exactly the ratio of the raw signal.
    match (&ends_removed[..], &ends_included[..]) {
        ([WindowEnd::Ratio(a)], [WindowEnd::Ratio(b)]) => {
            assert!((a - b).abs() < 1e-12 && *a < 0.01, "{a} {b}")
        }
        other => panic!("{other:?}"),
    }
    removed.update_pose(1.0, Pose2::default());
    assert_eq!(removed.tick(1.0).status.state, DriveState::Tracking);
    // A driver that keeps gravity, with "removed" set, is caught too.
    window(&mut removed, 1.0, |t| G + vibration(t));
    removed.update_pose(2.0, Pose2::default());
    assert_eq!(removed.tick(2.0).status.state, DriveState::Stopped(StopReason::ImuGravity));
    assert_eq!(removed.gravity_fault().and_then(|f| f.fits), Some(Gravity::Included));
    // An upside-down IMU fits neither; good data clear the fault.
    let mut ctl = controller(&ControllerConfig::default());
    window(&mut ctl, 0.0, |t| -G + vibration(t));
    assert_eq!(ctl.gravity_fault().map(|f| f.fits), Some(None));
    window(&mut ctl, 1.0, |t| G + vibration(t));
    assert_eq!(ctl.gravity_fault(), None);
}

#[test]
fn a_stuck_imu_stops_the_robot() {
    // A driver republishing one reading with fresh stamps: r would be 0 and the limit would
    // climb on data that says nothing.
    let mut ctl = controller(&ControllerConfig::default());
    window(&mut ctl, 0.0, |_| G);
    ctl.update_pose(1.0, Pose2::default());
    assert_eq!(ctl.tick(1.0).status.state, DriveState::Stopped(StopReason::ImuFrozen));
    window(&mut ctl, 1.0, |t| G + vibration(t));
    ctl.update_pose(2.0, Pose2::default());
    assert_eq!(ctl.tick(2.0).status.state, DriveState::Tracking);
}

/// One second of 60 Hz samples from `t0_s`, `a(t)` on x, y and z.
fn window_xyz(ctl: &mut LqriController, t0_s: f64, a: impl Fn(f64) -> [f64; 3]) {
    for k in 0..60 {
        let t = t0_s + f64::from(k) / 60.0;
        ctl.push_imu(t, a(t));
    }
}

#[test]
fn an_imu_mounted_turned_stops_the_robot_whichever_the_gravity_setting() {
    // Gravity on x: with "included" the mean z (0) fits "removed", and the node used to say
    // so; a driver that kept gravity, with "removed" set, drove on with Wk on a horizontal axis.
    let turned = |t: f64| [G + vibration(t), 0.0, 0.05 + 0.5 * vibration(t + 0.01)];
    for gravity in [Gravity::Included, Gravity::Removed] {
        let mut config = ControllerConfig::default();
        config.imu.gravity = gravity;
        let mut ctl = controller(&config);
        window_xyz(&mut ctl, 0.0, turned);
        ctl.update_pose(1.0, Pose2::default());
        assert_eq!(ctl.tick(1.0).status.state, DriveState::Stopped(StopReason::ImuGravity), "{gravity:?}");
        let fault = ctl.gravity_fault().expect("a fault");
        let h = fault.horizontal.expect("gravity found on x");
        assert!(
            h.axis == lqri_core::HorizontalAxis::X && (h.mean_mps2 - G).abs() < 0.1 && fault.fits.is_none(),
            "{fault:?}"
        );
    }
    // 76° from upright: z near 0 (under g/4) and most of g on x, short of the margin. The z
    // check refuses it, and must not advise "removed".
    let mut ctl = controller(&ControllerConfig::default());
    let tilt = 76f64.to_radians();
    window_xyz(&mut ctl, 0.0, |t| [G * tilt.sin(), 0.0, G * tilt.cos() + vibration(t)]);
    let fault = ctl.gravity_fault().expect("a fault");
    assert!(fault.horizontal.is_none() && fault.fits.is_none(), "{fault:?}");
    // A hard turn puts 5 m/s² on y (a spin at 4 rad/s, 0.3 m off its axis): with gravity
    // removed, z near 0, that is not gravity either.
    let mut config = ControllerConfig::default();
    config.imu.gravity = Gravity::Removed;
    let mut ctl = controller(&config);
    window_xyz(&mut ctl, 0.0, |t| [0.0, 5.0, vibration(t)]);
    assert_eq!(ctl.gravity_fault(), None);
    // Level, on a 30° slope (g/2 on x), and over a 25 cm drop (free fall, then the impact),
    // gravity is on z: each window fits.
    let mut ctl = controller(&ControllerConfig::default());
    let slope = 30f64.to_radians();
    window_xyz(&mut ctl, 0.0, |t| [G * slope.sin(), 0.0, G * slope.cos() + vibration(t)]);
    assert_eq!(ctl.gravity_fault(), None);
    // 0.226 s of free fall reach 2.2 m/s; 50 ms later the ground takes it back.
    window_xyz(&mut ctl, 1.0, |t| {
        let z = match t - 1.0 {
            s if (0.3..0.526).contains(&s) => 0.0,
            s if (0.526..0.576).contains(&s) => G + 2.2 / 0.05,
            _ => G,
        };
        [0.0, 0.0, z + vibration(t)]
    });
    assert_eq!(ctl.gravity_fault(), None);
}

#[test]
fn a_regulator_at_its_floor_is_reported_and_holds_the_floor() {
    let mut config = ControllerConfig::paper();
    config.regulator.v_min_mps = 0.2;
    let mut ctl = controller(&config);
    let rough = |t: f64| G + 20.0 * (TAU * 15.0 * t).sin();
    for k in 0..5 {
        window(&mut ctl, f64::from(k), rough);
    }
    ctl.update_pose(5.0, Pose2::default());
    let s = ctl.tick(5.0).status;
    assert!(s.at_floor && s.v_max_mps == 0.2, "{s:?}");
}

#[test]
fn the_command_and_its_limit_change_no_faster_than_allowed() {
    let config = ControllerConfig::default();
    let (a, alpha) = (config.command.max_accel_mps2, config.command.max_yaw_accel_radps2);
    let mut ctl = controller(&config);
    let mut prev = (0.0, 0.0, ctl.v_max_mps());
    // A waypoint off to the side; smooth ground for a second, then rough: the limit drops
    // hard after the second rough window (the first could be a lone bump).
    ctl.set_waypoints(&[[10.0, 5.0]]).unwrap();
    let mut next_imu = 0u32;
    // The robot follows the command exactly (the odometry must follow, or the robot stops).
    let mut pose = Pose2::default();
    for k in 0..500 {
        let t = f64::from(k) * 0.01;
        while f64::from(next_imu) / 60.0 <= t {
            let ts = f64::from(next_imu) / 60.0;
            let vib = if ts >= 1.0 { 20.0 * (TAU * 15.0 * ts).sin() } else { vibration(ts) };
            ctl.push_imu(ts, [0.0, 0.0, G + vib]);
            next_imu += 1;
        }
        ctl.update_pose(t, pose);
        let c = ctl.tick(t);
        pose = Pose2::new(
            pose.x_m + c.twist.linear_mps * pose.theta_rad.cos() * 0.01,
            pose.y_m + c.twist.linear_mps * pose.theta_rad.sin() * 0.01,
            pose.theta_rad + c.twist.angular_radps * 0.01,
        );
        assert_eq!(c.status.state, DriveState::Tracking);
        if k > 0 {
            assert_close!(c.twist.linear_mps, prev.0, a * 0.01 + 1e-12, "tick {k}");
            assert_close!(c.twist.angular_radps, prev.1, alpha * 0.01 + 1e-12, "tick {k}");
            assert_close!(c.status.v_max_mps, prev.2, a * 0.01 + 1e-12, "tick {k}");
        }
        assert!(c.wheels.body_speed_mps() <= c.status.v_max_mps + 1e-12);
        prev = (c.twist.linear_mps, c.twist.angular_radps, c.status.v_max_mps);
    }
    assert!(prev.2 < 0.2, "the limit came down: {}", prev.2);
    // A stop is immediate.
    let c = ctl.tick(10.0);
    assert_eq!((c.twist.linear_mps, c.twist.angular_radps), (0.0, 0.0));
}

#[test]
fn an_unused_limit_comes_down_to_the_measured_speed() {
    // Limit mode: smooth ground, Nav2 drives at 0.4 m/s under V_max = 1. The paper's law
    // climbs to V_lim = 2 m/s; with anti-windup the limit sits 0.1 m/s above what is used.
    for (config, expect) in [(ControllerConfig::paper(), 2.0), (ControllerConfig::default(), 0.5)] {
        let mut ctl = controller(&config);
        for k in 0..20 {
            let t0 = f64::from(k);
            for j in 0..10 {
                ctl.update_speed(t0 + 0.1 * f64::from(j), 0.4);
            }
            window(&mut ctl, t0, |t| G + 0.01 * (TAU * 1.3 * t).sin());
        }
        for k in 0..200 {
            ctl.tick(20.0 + f64::from(k) * 0.01);
        }
        assert_close!(ctl.v_max_mps(), expect, 1e-9, "{}", ctl.v_max_mps());
    }
}

/// The robot's defaults with one to three fields set to anything from sane to absurd, so
/// that many validate and many do not.
fn any_config() -> impl Strategy<Value = ControllerConfig> {
    let wide = prop_oneof![
        3 => 1e-3..1e3f64,
        8 => 0.05..2.0f64,
        1 => Just(0.0), 1 => Just(-0.0), 1 => Just(1e308), 1 => Just(1e-300),
        1 => Just(f64::INFINITY), 1 => Just(-1.0), 1 => Just(f64::NAN),
    ];
    let axis = prop_oneof![Just(Axis::X), Just(Axis::Y), Just(Axis::Z)];
    (
        proptest::collection::vec((0usize..21, wide), 1..4),
        prop_oneof![3 => Just(vec![]), 1 => proptest::collection::vec(axis, 1..5)],
        any::<bool>(),
    )
        .prop_map(|(changes, axes, removed)| {
            let mut c = ControllerConfig::default();
            c.tracking.waypoints = vec![[3.0, 1.0], [3.0, -2.0]];
            for (field, v) in changes {
                match field {
                    0 => c.vehicle.track_width_m = v,
                    1 => c.lqr.q = [[v, 0.0, 0.0], [0.0, v, 0.0], [0.0, 0.0, 0.5]],
                    2 => c.lqr.r = [[v, 0.0], [0.0, v]],
                    3 => c.lqr.relinearize_period_s = v,
                    4 => {
                        c.lqr.horizon =
                            if v.is_finite() { (v.abs() * 10.0).min(20_000.0) as usize } else { 0 }
                    }
                    5 => c.lqr.dt_s = v * 0.01,
                    6 => c.tracking.lookahead_m = v,
                    7 => c.tracking.reach_tolerance_m = v,
                    8 => c.regulator.v0_mps = v,
                    9 => c.regulator.v_lim_mps = v,
                    10 => c.regulator.r0 = v,
                    11 => c.regulator.ki = v,
                    12 => c.regulator.v_min_mps = v,
                    13 => c.regulator.windup_headroom_mps = v,
                    14 => {
                        c.ratio.fs_hz =
                            if v.is_finite() && v > 0.0 { (v * 100.0).round().max(1.0) } else { v }
                    }
                    15 => c.ratio.window_s = v,
                    16 => c.ratio.f_threshold_hz = v,
                    17 => c.command.max_accel_mps2 = v,
                    18 => c.command.max_yaw_accel_radps2 = v,
                    19 => c.watchdog.imu_timeout_s = v,
                    _ => c.watchdog.pose_timeout_s = v,
                }
            }
            if !axes.is_empty() {
                let n = axes.len() as f64;
                c.imu.signals = axes.into_iter().map(|axis| SignalConfig { axis, weight: 1.0 / n }).collect();
            }
            c.imu.gravity = if removed { Gravity::Removed } else { Gravity::Included };
            c
        })
}

#[test]
fn the_configuration_strategy_draws_valid_and_invalid_ones() {
    // The property test below means something only if a good share of its cases validate.
    use proptest::strategy::ValueTree;
    let mut runner = proptest::test_runner::TestRunner::deterministic();
    let strategy = any_config();
    let valid =
        (0..1000).filter(|_| strategy.new_tree(&mut runner).unwrap().current().validate().is_ok()).count();
    assert!((250..=900).contains(&valid), "{valid} of 1000 validate");
}

fn wild() -> impl Strategy<Value = f64> {
    prop_oneof![8 => -30.0..30.0f64, 1 => Just(f64::NAN), 1 => Just(f64::INFINITY), 1 => -1e300..1e300f64]
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 300, rng_seed: proptest::test_runner::RngSeed::Fixed(2026), ..ProptestConfig::default() })]

    /// Every configuration that validates drives the controller for thousands of ticks of
    /// random (also non-finite) inputs without a panic, every command finite and its speed
    /// within `V_max` within `[V_min, V_lim]`; every other one is refused with a field name.
    /// (The inputs include a moving IMU signal, so that windows complete and the regulator
    /// and the checks run.)
    #[test]
    fn every_valid_configuration_runs_within_its_bounds(
        config in any_config(),
        inputs in proptest::collection::vec((0u8..4, wild(), wild(), 0.0..0.03f64), 3000),
    ) {
        let valid = match config.validate() {
            Ok(v) => v,
            Err(e) => {
                prop_assert!(!e.field.is_empty() && !e.allowed.is_empty());
                return Ok(());
            }
        };
        let mut ctl = LqriController::new(&valid);
        let reg = &config.regulator;
        let mut t = 0.0;
        for (kind, a, b, dt) in inputs {
            t += dt;
            match kind {
                0 => { ctl.push_imu(t, [a, b, G + a.sin()]); }
                1 => { ctl.update_pose(t, Pose2::new(a, b, a - b)); }
                2 => ctl.update_speed(t, a),
                _ => {
                    let c = ctl.tick(t);
                    let v = c.status.v_max_mps;
                    prop_assert!(c.wheels.left_mps.is_finite() && c.wheels.right_mps.is_finite());
                    prop_assert!(c.twist.linear_mps.is_finite() && c.twist.angular_radps.is_finite());
                    prop_assert!(c.wheels.body_speed_mps() <= v + 1e-9, "{} > {v}", c.wheels.body_speed_mps());
                    prop_assert!(v >= reg.v_min_mps.min(reg.v0_mps) - 1e-9 && v <= reg.v_lim_mps + 1e-9, "{v}");
                }
            }
        }
    }
}
