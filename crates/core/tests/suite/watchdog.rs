//! The watchdog against live changes and odd axes: data that went stale stay stale until
//! fresh data come, whatever the timeouts are raised to; a NaN on any axis is no reading.
// A test file: clippy.toml lets tests unwrap and index, and this marks its helpers as tests
// too (clippy counts only `#[test]` functions and `cfg(test)` items: rust-clippy#13981).
#![cfg(test)]

use lqri_core::config::{ControllerConfig, STANDARD_GRAVITY_MPS2 as G};
use lqri_core::controller::{DriveState, LiveConfig, LqriController, StopReason};
use lqri_core::model::Pose2;
use std::f64::consts::TAU;

/// The defaults driving: IMU at 60 Hz and poses at 100 Hz up to `until_s`, ticks at 100 Hz.
fn driving(until_s: f64) -> (LqriController, ControllerConfig) {
    let config = ControllerConfig::default();
    let mut ctl = LqriController::new(&config.validate().unwrap());
    let mut k = 0u32;
    for step in 0..(until_s * 100.0) as u32 {
        let t = f64::from(step) * 0.01;
        while f64::from(k) / 60.0 <= t {
            let ts = f64::from(k) / 60.0;
            ctl.push_imu(ts, [0.0, 0.0, G + 0.5 * (TAU * 15.0 * ts).sin()]);
            k += 1;
        }
        ctl.update_pose(t, Pose2::new(0.01 * t, 0.0, 0.0));
        ctl.tick(t);
    }
    (ctl, config)
}

#[test]
fn raising_the_imu_timeout_during_a_silence_does_not_revive_stale_data() {
    let (mut ctl, config) = driving(3.0);
    // The IMU falls silent at 3 s; the poses go on.
    let mut t = 3.0;
    while t < 4.5 {
        ctl.update_pose(t, Pose2::new(0.03, 0.0, 0.0));
        ctl.tick(t);
        t += 0.01;
    }
    assert_eq!(ctl.tick(t).status.state, DriveState::Stopped(StopReason::ImuStale));
    let mut raised = config.clone();
    raised.watchdog.imu_timeout_s = 60.0;
    raised.watchdog.pose_timeout_s = 60.0;
    ctl.retune(&LiveConfig::of(&raised.validate().unwrap()));
    for _ in 0..100 {
        t += 0.01;
        ctl.update_pose(t, Pose2::new(0.03, 0.0, 0.0));
        let c = ctl.tick(t);
        assert_eq!(c.status.state, DriveState::Stopped(StopReason::ImuStale), "at {t}");
        assert_eq!(c.twist.linear_mps, 0.0);
    }
    // A fresh sample, judged by the new timeout, ends it.
    ctl.push_imu(t, [0.0, 0.0, G + 0.3]);
    ctl.update_pose(t, Pose2::new(0.03, 0.0, 0.0));
    assert!(!matches!(ctl.tick(t).status.state, DriveState::Stopped(StopReason::ImuStale)));
}

#[test]
fn raising_the_pose_timeout_during_an_odometry_silence_does_not_revive_the_last_pose() {
    let (mut ctl, config) = driving(3.0);
    let mut t = 3.0;
    let mut k = 180u32;
    let mut imu = |ctl: &mut LqriController, t: f64| {
        while f64::from(k) / 60.0 <= t {
            let ts = f64::from(k) / 60.0;
            ctl.push_imu(ts, [0.0, 0.0, G + 0.5 * (TAU * 15.0 * ts).sin()]);
            k += 1;
        }
    };
    while t < 4.5 {
        imu(&mut ctl, t);
        ctl.tick(t);
        t += 0.01;
    }
    assert_eq!(ctl.tick(t).status.state, DriveState::Stopped(StopReason::PoseStale));
    let mut raised = config.clone();
    raised.watchdog.pose_timeout_s = 60.0;
    ctl.retune(&LiveConfig::of(&raised.validate().unwrap()));
    for _ in 0..100 {
        t += 0.01;
        imu(&mut ctl, t);
        assert_eq!(ctl.tick(t).status.state, DriveState::Stopped(StopReason::PoseStale), "at {t}");
    }
}

#[test]
fn a_nan_on_an_axis_the_ratio_does_not_use_is_rejected_as_an_infinity_is() {
    let config = ControllerConfig::default();
    let mut ctl = LqriController::new(&config.validate().unwrap());
    ctl.push_imu(0.0, [0.0, 0.0, G]);
    ctl.push_imu(0.01, [f64::NAN, 0.0, G]);
    ctl.push_imu(0.02, [0.0, f64::NAN, G]);
    ctl.push_imu(0.03, [f64::INFINITY, 0.0, G]);
    assert_eq!(ctl.counts().rejected_imu, 3);
}
