//! A tick allocates nothing once the controller is built: counted by a global allocator over
//! many ticks that complete windows, update the regulator, recompute gains, change waypoints'
//! progress, take new live settings and hit the watchdog.
// A test file: clippy.toml lets tests unwrap and index, and this marks its helpers as tests
// too (clippy counts only `#[test]` functions and `cfg(test)` items: rust-clippy#13981).
#![cfg(test)]

use lqri_alloc_counter::{CountingAllocator, allocations};
use lqri_core::config::{Axis, ControllerConfig, SignalConfig};
use lqri_core::controller::{LiveConfig, LqriController};
use lqri_core::model::Pose2;
use lqri_core::ratio::WindowFunction;

#[global_allocator]
static ALLOC: CountingAllocator = CountingAllocator;

fn exercise(config: &ControllerConfig) -> u64 {
    let mut ctl = LqriController::new(&config.validate().unwrap());
    // Settings changed while it runs (a parameter set in the field), taken mid-run.
    let mut retuned = config.clone();
    retuned.regulator.r0 *= 0.5;
    retuned.command.max_accel_mps2 = 2.0;
    let live = LiveConfig::of(&retuned.validate().unwrap());
    let mut pose = Pose2::default();
    let before = allocations();
    let mut windows = 0;
    for k in 0..20_000u32 {
        let t = f64::from(k) * 0.01;
        if k % 5 != 4 {
            // ~60 Hz IMU with a bad sample now and then, and a long gap once.
            let az = if k % 997 == 0 { f64::NAN } else { 9.81 + (f64::from(k) * 1.3).sin() * 3.0 };
            if !(9000..9100).contains(&k) {
                windows += u32::from(ctl.push_imu(t, [0.1, -0.2, az]).is_some());
            }
        }
        if k % 2 == 0 {
            ctl.update_pose(t, if k % 1500 == 0 { Pose2::new(f64::NAN, 0.0, 0.0) } else { pose });
        }
        if k == 5000 {
            ctl.retune(&live);
        }
        let cmd = ctl.tick(t);
        let d = ctl.model().state_derivative(pose.theta_rad, cmd.wheels);
        pose.x_m += d[0] * 0.01;
        pose.y_m += d[1] * 0.01;
        pose.theta_rad += d[2] * 0.01;
    }
    let made = allocations() - before;
    let counts = ctl.counts();
    assert!(windows > 100 && counts.gain_updates > 10 && counts.rejected_imu > 5, "{counts:?}");
    made
}

#[test]
fn ticks_do_not_allocate() {
    // The counter sees allocations at all (so a zero below means something).
    let before = allocations();
    let probe = std::hint::black_box(vec![1u8; 16]);
    assert!(allocations() > before);
    drop(probe);

    let mut config = ControllerConfig::default();
    config.tracking.waypoints = vec![[5.0, 0.0], [5.0, 5.0], [0.0, 5.0], [0.0, 0.0]];
    config.lqr.relinearize_period_s = 0.5;
    assert_eq!(exercise(&config), 0, "allocations during ticks (default ratio)");

    config.lqr.relinearize_period_s = 0.0;
    config.ratio.window = WindowFunction::Hann;
    config.ratio.remove_mean = true;
    config.imu.signals = vec![
        SignalConfig { axis: Axis::X, weight: 0.2 },
        SignalConfig { axis: Axis::Y, weight: 0.2 },
        SignalConfig { axis: Axis::Z, weight: 0.6 },
    ];
    assert_eq!(exercise(&config), 0, "allocations during ticks (three signals, Hann, every-tick gains)");

    let mut config = ControllerConfig::default();
    config.tracking.waypoints = vec![[5.0, 0.0], [5.0, 5.0], [0.0, 5.0], [0.0, 0.0]];
    config.ratio.measure = lqri_core::Measure::Iso2631;
    config.regulator.r0 = 0.5;
    assert_eq!(exercise(&config), 0, "allocations during ticks (a_w, its exposure)");

    config.ratio.aw_axes = lqri_core::comfort::AwAxes::VectorSum;
    config.imu.signals =
        [Axis::X, Axis::Y, Axis::Z].map(|axis| SignalConfig { axis, weight: 1.0 / 3.0 }).to_vec();
    assert_eq!(exercise(&config), 0, "allocations during ticks (a_w's vector sum over three axes)");
}
