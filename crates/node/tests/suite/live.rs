//! Parameters changed while the node runs, on the mock clock: through the parameter store (as
//! the parameter services take them) into the running task, as the DDS adapter hands them on.

use crate::common::{Bench, node};
use lqri_core::ControllerConfig;
use lqri_node::NodeMode;
use lqri_node::graph::OutputMatch;
use lqri_node::parameters::ParamStore;
use ros2_client::ParameterValue;

/// The robot's speed follows the limit, as a robot driving at its limit does; its IMU shakes
/// 10 m/s² per m/s (r = 0.1 at about 0.65 m/s with the default weights).
fn drive(bench: &mut Bench, seconds: f64, speed: &mut f64) -> Vec<f64> {
    let mut v_max = Vec::new();
    let steps = (seconds / crate::common::TICK_S).round() as usize;
    for _ in 0..steps {
        let v = *speed;
        let out = bench.step(v, |_| 10.0 * v);
        *speed = out.status.v_max_mps;
        v_max.push(out.status.v_max_mps);
    }
    v_max
}

#[test]
fn a_lower_set_point_lowers_v_max_from_the_next_window_without_a_restart() {
    let config = node(ControllerConfig::default(), NodeMode::Track);
    let mut store = ParamStore::new(&config).unwrap();
    let mut bench = Bench::new(&config);
    let mut speed = 0.0;
    let settled = drive(&mut bench, 12.0, &mut speed);
    let before = *settled.last().unwrap();
    assert!((0.5..0.8).contains(&before), "settled at {before} m/s");
    let change = store.set(&[("controller.regulator.r0".into(), ParameterValue::Double(0.03))]).unwrap();
    assert_eq!(change.changed, [("controller.regulator.r0".to_owned(), ParameterValue::Double(0.03))]);
    bench.live = Some(change.live);
    let after = drive(&mut bench, 6.0, &mut speed);
    // No jump back to V0 (1 m/s): the limit only falls from where it was.
    let top = after.iter().copied().fold(0.0, f64::max);
    assert!(top <= before + 1e-9, "V_max rose to {top} from {before}");
    // And it falls at the first window ends after the change (within 1 s and a tick).
    let first_fall = after.iter().position(|v| *v < before - 0.01).unwrap();
    assert!(first_fall as f64 * crate::common::TICK_S <= 1.05, "first fall after {first_fall} ticks");
    let end = *after.last().unwrap();
    assert!(end < 0.8 * before, "V_max {before} -> {end}");
}

#[test]
fn a_refused_value_changes_nothing() {
    let config = node(ControllerConfig::default(), NodeMode::Track);
    let mut store = ParamStore::new(&config).unwrap();
    for (name, value, why) in [
        ("controller.regulator.r0", ParameterValue::Double(2.0), "allowed (0, 1)"),
        ("controller.regulator.r0", ParameterValue::String("low".into()), "of type double, not string"),
        ("ros.tick_hz", ParameterValue::Double(50.0), "read-only while running"),
        ("use_sim_time", ParameterValue::Boolean(true), "read-only while running"),
        // The axes a_w is taken over make the meters: set at start.
        ("controller.ratio.aw_axes", ParameterValue::String("vector-sum".into()), "read-only while running"),
        ("controller.regulator.rr0", ParameterValue::Double(0.1), "no such parameter"),
        // v_lim below v0: refused by the configuration's own check, naming the field.
        ("controller.regulator.v_lim_mps", ParameterValue::Double(0.5), "controller.regulator.v_lim_mps"),
    ] {
        let e = store.set(&[(name.into(), value)]).unwrap_err();
        assert!(e.contains(why), "{name}: {e}");
        assert_eq!(store.config(), &config, "{name} changed the configuration");
    }
    // A refusal in another field's terms says which setting it refuses.
    let e = store.set(&[("controller.regulator.v0_mps".into(), ParameterValue::Double(3.0))]).unwrap_err();
    assert!(e.starts_with("controller.regulator.v0_mps = 3 refused: controller.regulator.v_lim_mps"), "{e}");
    let e =
        store.set(&[("controller.watchdog.imu_timeout_s".into(), ParameterValue::Double(1e-9))]).unwrap_err();
    assert!(e.starts_with("controller.watchdog.imu_timeout_s = 0.000000001 is out of range"), "{e}");
    // All or none: one bad value among good ones sets none of them.
    let both = [
        ("controller.regulator.gain".to_owned(), ParameterValue::Double(0.5)),
        ("controller.regulator.slope".to_owned(), ParameterValue::Double(-1.0)),
    ];
    assert!(store.set(&both).is_err());
    assert_eq!(store.get("controller.regulator.gain"), ParameterValue::Double(0.25));
}

#[test]
fn a_limit_mode_setting_applies_at_the_next_step() {
    let mut config = node(ControllerConfig::default(), NodeMode::Limit);
    config.ros.nav2_max_speed_mps = 2.5;
    let mut store = ParamStore::new(&config).unwrap();
    let mut bench = Bench::new(&config);
    let mut speed = 0.0;
    drive(&mut bench, 4.0, &mut speed);
    let change = store.set(&[("ros.nav2_max_speed_mps".into(), ParameterValue::Double(0.3))]).unwrap();
    bench.live = Some(change.live);
    let out = bench.step(0.2, |_| 1.0);
    // Nav2's base speed is now 0.3: the published limit stays 1 mm/s below it.
    assert_eq!(out.speed_limit_mps, Some(0.299));
}

#[test]
fn a_command_nobody_takes_is_told_after_the_grace_and_said_in_the_status() {
    let config = node(ControllerConfig::default(), NodeMode::Track);
    let mut bench = Bench::new(&config);
    bench.output = OutputMatch::OtherType;
    let mut told = Vec::new();
    let mut warning = "";
    for _ in 0..400 {
        let out = bench.step(0.0, |_| 0.1);
        told.extend(out.notices.iter().map(|n| n.to_string()).filter(|n| n.contains("cmd_vel")));
        warning = out.warning;
    }
    assert_eq!(told.len(), 1, "{told:?}");
    assert!(told[0].contains("--cmd-type twist-stamped"), "{}", told[0]);
    assert!(warning.contains("other command type"), "{warning}");
    let health = bench.task.health(bench.t_s, 0);
    assert_eq!(health.level, lqri_msgs::DiagnosticStatus::ERROR, "{}", health.message);
    // Matched again: the finding clears.
    bench.output = OutputMatch::Matched;
    assert_eq!(bench.step(0.0, |_| 0.1).warning, "");
}
