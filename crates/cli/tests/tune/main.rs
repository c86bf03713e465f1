//! `lqri tune` end to end: a robot with only logs (simulated Husky runs on asphalt, written as
//! MCAP) gets a configuration that `lqri config` accepts, and the controller it configures
//! drives the same ground at the target speed.
// A test file: clippy.toml lets tests unwrap and index, and this marks its helpers as tests
// too (clippy counts only `#[test]` functions and `cfg(test)` items: rust-clippy#13981).
#![cfg(test)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use serde_json::Value;

fn lqri(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_lqri")).args(args).output().expect("runs lqri")
}

fn ok(out: Output) -> Output {
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    out
}

fn tmp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("lqri-tune-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// A Husky scenario on asphalt (seed 1) with `controller` as its controller table.
fn scenario(controller: toml::Table, time_limit_s: f64) -> String {
    let mut s = toml::Table::new();
    s.insert("name".into(), "run".into());
    s.insert("seed".into(), 1.into());
    s.insert("vehicle".into(), "husky".into());
    s.insert("time_limit_s".into(), time_limit_s.into());
    s.insert("after_arrival_s".into(), 0.0.into());
    let mut ground = toml::Table::new();
    ground.insert("from_m".into(), 0.0.into());
    ground.insert("surface".into(), "asphalt".into());
    s.insert("terrain".into(), toml::Value::Array(vec![ground.into()]));
    s.insert("controller".into(), controller.into());
    toml::to_string(&s).unwrap()
}

/// An open-loop log at `speed_mps`, written as MCAP into `dir`.
fn log_at(dir: &Path, speed_mps: f64) -> String {
    let controller: toml::Table = toml::from_str(&format!(
        "mode = \"open-loop\"\nratio = {{ fs_hz = 100.0 }}\n\
         regulator = {{ v0_mps = {speed_mps}, v_lim_mps = 1.0 }}\ntracking = {{ waypoints = [[100.0, 0.0]] }}\n"
    ))
    .unwrap();
    let file = dir.join(format!("s_{speed_mps}.toml"));
    std::fs::write(&file, scenario(controller, 60.0)).unwrap();
    let mcap = dir.join(format!("log_{speed_mps}.mcap"));
    let out = dir.join(format!("o_{speed_mps}"));
    ok(lqri(&[
        "simulate",
        "--scenario",
        file.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--mcap",
        mcap.to_str().unwrap(),
    ]));
    mcap.to_str().unwrap().to_owned()
}

/// Mean of a CSV column over the rows with `t_s` in `[from_s, to_s]`.
fn mean_column(csv: &Path, column: &str, from_s: f64, to_s: f64) -> f64 {
    let text = std::fs::read_to_string(csv).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let at = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let (t, c) = (at("t_s"), at(column));
    let values: Vec<f64> = lines
        .map(|l| l.split(',').collect::<Vec<_>>())
        .filter(|f| f[t].parse::<f64>().is_ok_and(|t| (from_s..=to_s).contains(&t)))
        .map(|f| f[c].parse::<f64>().unwrap())
        .collect();
    values.iter().sum::<f64>() / values.len() as f64
}

#[path = "../shared/contract.rs"]
mod contract;
mod real_logs;

#[test]
fn logs_to_tune_to_a_controller_that_drives_at_the_target_speed() {
    let dir = tmp("e2e");
    let logs: Vec<String> = [0.3, 0.5, 0.7].iter().map(|&v| log_at(&dir, v)).collect();
    let tuned = dir.join("tuned.toml");
    let mut args = vec!["tune", "--vehicle", "husky", "--target-speed-mps", "0.5", "--json"];
    let figure = dir.join("fit.svg");
    args.extend(["--out", tuned.to_str().unwrap(), "--plot", figure.to_str().unwrap()]);
    for log in &logs {
        args.extend([log.as_str(), "--label", "asphalt"]);
    }
    let v: Value = serde_json::from_slice(&ok(lqri(&args)).stdout).unwrap();
    // The JSON contract.
    for key in ["r0", "fs_hz", "groups", "config"] {
        assert!(!v[key].is_null(), "{key}");
    }
    let group = &v["groups"][0];
    assert_eq!(group["label"], "asphalt");
    assert!(group["windows"].as_u64().unwrap() > 100, "{group}");
    // Left out, by reason, adding up to the total.
    let why = &group["left_out_by_reason"];
    let reasons =
        ["turning", "speed_changing", "standing", "no_speed", "no_vibration", "gaps", "non_finite_imu"];
    let sum: u64 = reasons.iter().map(|k| why[k].as_u64().unwrap_or_else(|| panic!("{k}: {why}"))).sum();
    assert_eq!(Some(sum), group["left_out"].as_u64(), "{group}");
    assert_eq!(v["fs_hz"], 100.0);
    assert_eq!(v["slope_source"], "fitted");
    assert!((group["oracle_speed_mps"].as_f64().unwrap() - 0.5).abs() < 1e-9);
    assert!(std::fs::read_to_string(&figure).unwrap().contains("<svg"));
    // The file is a complete controller configuration.
    ok(lqri(&["config", "--config", tuned.to_str().unwrap()]));
    let mut controller: toml::Table = toml::from_str(&std::fs::read_to_string(&tuned).unwrap()).unwrap();
    assert_eq!(controller["regulator"]["law"].as_str(), Some("scale-free"));
    // 60 m straight, closed loop, on the ground of the logs.
    controller.insert("mode".into(), "closed-loop".into());
    let mut tracking = toml::Table::new();
    tracking.insert(
        "waypoints".into(),
        toml::Value::Array(vec![toml::Value::Array(vec![60.0.into(), 0.0.into()])]),
    );
    controller.insert("tracking".into(), tracking.into());
    let file = dir.join("closed.toml");
    std::fs::write(&file, scenario(controller, 300.0)).unwrap();
    let out = dir.join("closed");
    ok(lqri(&["simulate", "--scenario", file.to_str().unwrap(), "--out", out.to_str().unwrap()]));
    let csv = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().path())
        .find(|p| p.extension().is_some_and(|e| e == "csv"))
        .unwrap();
    // Cruising: after 20 s of settling, for 60 s.
    let speed = mean_column(&csv, "speed_mps", 20.0, 80.0);
    assert!((speed - 0.5).abs() <= 0.05, "cruised at {speed} m/s for a target of 0.5 m/s");
    // The node task, as `lqri node --config tuned.toml` runs it, driving the simulated robot.
    let node_speed = node_task_cruise(&tuned, &file);
    eprintln!("target 0.5 m/s: simulate cruised at {speed:.4} m/s, the node task at {node_speed:.4} m/s");
    let speed = node_speed;
    assert!((speed - 0.5).abs() <= 0.05, "the node cruised at {speed} m/s for a target of 0.5 m/s");
}

/// The node task with the configuration in `tuned` (a bare controller configuration, as
/// `lqri node --config` takes it) driving the robot of `scenario` in track mode; its mean
/// true speed from 20 s to 80 s, m/s.
fn node_task_cruise(tuned: &Path, scenario: &Path) -> f64 {
    use lqri_node::task::{ImuMsg, OdomMsg};
    use lqri_node::{Inputs, NodeConfig, NodeMode, NodeTask};
    let mut controller: lqri_core::ControllerConfig =
        toml::from_str(&std::fs::read_to_string(tuned).unwrap()).unwrap();
    controller.tracking.waypoints = vec![[60.0, 0.0]];
    let mut config = NodeConfig { controller, ..NodeConfig::default() };
    config.ros.mode = NodeMode::Track;
    let mut task = NodeTask::new(&config).unwrap();
    let world: lqri_sim::Scenario = toml::from_str(&std::fs::read_to_string(scenario).unwrap()).unwrap();
    let mut robot = lqri_sim::robot::Robot::new(&world.resolve().unwrap()).unwrap();
    let (mut samples, mut wheels, mut speeds) = (Vec::new(), lqri_core::WheelSpeeds::ZERO, Vec::new());
    for k in 0..=8000u32 {
        let t = f64::from(k) * 0.01;
        samples.clear();
        robot.advance(t, wheels, &mut samples);
        let imu: Vec<ImuMsg> =
            samples.iter().map(|s| ImuMsg { stamp_s: s.t_s, accel_mps2: s.accel_mps2 }).collect();
        let truth = robot.odometry();
        let odom = [OdomMsg { stamp_s: truth.t_s, pose: truth.pose, speed_mps: truth.speed_mps }];
        let out = task.step(t, &Inputs { imu: &imu, odom: &odom, ..Inputs::default() });
        let twist = out.command.unwrap_or_default();
        wheels = robot.wheels_for(twist.linear_mps, twist.angular_radps);
        if t >= 20.0 {
            speeds.push(truth.speed_mps);
        }
    }
    speeds.iter().sum::<f64>() / speeds.len() as f64
}

#[test]
fn tune_refuses_what_it_cannot_use() {
    let e = lqri(&["tune", "--vehicle", "husky", "--target-speed-mps", "3", "x.mcap"]);
    assert_eq!(e.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&e.stderr).contains("--target-speed-mps"));
    let e = lqri(&[
        "tune",
        "--vehicle",
        "husky",
        "--target-speed-mps",
        "0.5",
        "--label",
        "a",
        "x.mcap",
        "y.mcap",
    ]);
    assert_eq!(e.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&e.stderr).contains("2 logs"), "{}", String::from_utf8_lossy(&e.stderr));
    let e = lqri(&["tune", "--vehicle", "husky", "--target-speed-mps", "0.5", "--r0", "0", "x.mcap"]);
    assert_eq!(e.status.code(), Some(2));
    // Outputs over inputs or each other, bad figure names, a log twice: refused before any work.
    let dir = tmp("refuse");
    let log = dir.join("log.mcap");
    std::fs::write(&log, b"not read").unwrap();
    let log = log.to_str().unwrap();
    for (extra, said) in [
        (vec!["--out", log], "that is the log"),
        (vec!["--plot", "f.txt"], ".svg or .png"),
        (vec!["--plot", "same.svg", "--out", "same.svg"], "the same file"),
        (vec![log], "given twice"),
    ] {
        let mut args = vec!["tune", "--vehicle", "husky", "--target-speed-mps", "0.5", log];
        args.extend(extra);
        let e = lqri(&args);
        assert_eq!(e.status.code(), Some(2), "{args:?}");
        assert!(
            String::from_utf8_lossy(&e.stderr).contains(said),
            "{args:?}: {}",
            String::from_utf8_lossy(&e.stderr)
        );
    }
    assert_eq!(std::fs::read(dir.join("log.mcap")).unwrap(), b"not read");
}

#[test]
fn benchmark_json_contract() {
    let dir = tmp("bench");
    let out = ok(lqri(&[
        "experiment",
        "benchmark",
        "--vehicle",
        "jackal",
        "--seeds",
        "1",
        "--json",
        "--out",
        dir.to_str().unwrap(),
    ]));
    let v: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["vehicle"], "jackal");
    assert_eq!(v["regulator"], "scale-free");
    assert_eq!(v["r0"], 0.1);
    let runs = v["runs"].as_array().unwrap();
    assert_eq!(runs.len(), 3, "one run per terrain");
    for run in runs {
        for key in contract::BENCH_RUN_FIELDS {
            assert!(!run[key].is_null(), "{key} in {run}");
        }
        // Both drive the same 50 m: the closed loop's time and the oracle's agree to within
        // what a constant speed can differ from a regulated one.
        let ratio = run["time_s"].as_f64().unwrap() / run["oracle_time_s"].as_f64().unwrap();
        assert!((0.7..1.3).contains(&ratio), "{run}");
        // The oracle's windows have their median near the set point, by its definition.
        let oracle = run["oracle_median_over_set_point"].as_f64().unwrap();
        assert!((0.85..1.15).contains(&oracle), "{run}");
    }
    assert!(dir.join("benchmark-jackal-scale-free.svg").is_file());
    let e = lqri(&["experiment", "benchmark", "--vehicle", "rover"]);
    assert_eq!(e.status.code(), Some(2));
    let e = lqri(&["experiment", "concrete", "--regulator", "paper"]);
    assert_eq!(e.status.code(), Some(2));
}
