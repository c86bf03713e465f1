//! Criterion benchmarks of the control path: one tick, one window's ratio, one gain.
//! Buffers and controllers are built outside the timed closures.
// A benchmark, not library code: a failed set-up may panic, as in a test.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::indexing_slicing, clippy::panic)]

use criterion::{Criterion, criterion_group, criterion_main};
use lqri_core::lqr::LqrWeights;
use lqri_core::ratio::{RatioConfig, RatioMeter};
use lqri_core::schedule::gain_for;
use lqri_core::{ControllerConfig, DiffDrive, LqriController, Pose2};
use nalgebra::{Matrix2, Matrix3};
use std::hint::black_box;

fn tick(c: &mut Criterion) {
    // A waypoint far ahead, and a robot that moves as commanded: a pose that stands still
    // under a driving command is odometry-stuck, and the bench would time the stopped path.
    let mut config = ControllerConfig::default();
    config.tracking.waypoints = vec![[1e6, 0.0]];
    let config = config.validate().expect("default config with a waypoint");
    let mut ctl = LqriController::new(&config);
    let model = *ctl.model();
    let mut pose = Pose2::new(0.0, 0.2, 0.1);
    let mut k = 0u64;
    // One iteration is one 100 Hz tick with the 60 Hz IMU samples due by then, so the timed
    // path is the driving one (fresh IMU, a window and a regulator update every second),
    // never the watchdog's early return.
    let mut next_imu = 0u64;
    let mut step = |ctl: &mut LqriController| {
        k += 1;
        let t = k as f64 * 0.01;
        while next_imu as f64 / 60.0 <= t {
            let ts = next_imu as f64 / 60.0;
            ctl.push_imu(ts, [0.0, 0.0, 9.81 + (ts * 90.0).sin()]);
            next_imu += 1;
        }
        ctl.update_pose(t, pose);
        let cmd = ctl.tick(t);
        let d = model.state_derivative(pose.theta_rad, cmd.wheels);
        pose = Pose2::new(pose.x_m + 0.01 * d.x, pose.y_m + 0.01 * d.y, pose.theta_rad + 0.01 * d.z);
        cmd
    };
    c.bench_function("tick", |b| b.iter(|| black_box(step(&mut ctl))));
    // However many iterations criterion ran, the last tick still took the driving path (a
    // release build drops a debug assertion inside the loop).
    let state = step(&mut ctl).status.state;
    assert_eq!(state, lqri_core::DriveState::Tracking, "the bench timed {state:?}");
}

fn window(c: &mut Criterion) {
    let mut meter = RatioMeter::new(&RatioConfig::default(), &[1.0]).expect("default config");
    let samples: Vec<f64> = (0..60).map(|i| 9.81 + (i as f64 * 1.7).sin()).collect();
    c.bench_function("window_60_samples", |b| {
        b.iter(|| {
            let mut end = None;
            for s in &samples {
                end = meter.push(std::slice::from_ref(s));
            }
            black_box(end)
        })
    });
}

fn gain(c: &mut Criterion) {
    let model = DiffDrive::new(0.4).expect("valid width");
    let w =
        LqrWeights::new(Matrix3::from_diagonal(&[5.0, 5.0, 0.5].into()), Matrix2::identity()).expect("valid");
    c.bench_function("gain_horizon_50", |b| b.iter(|| gain_for(&model, &w, 50, 0.01, black_box(0.3))));
}

criterion_group!(benches, tick, window, gain);
criterion_main!(benches);
