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
    let reasons = ["turning", "speed_changing", "standing", "no_speed", "no_vibration", "gaps"];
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
        for key in [
            "terrain",
            "seed",
            "time_s",
            "oracle_time_s",
            "oracle_speed_mps",
            "exceed_fraction",
            "oracle_exceed_fraction",
            "reached",
        ] {
            assert!(!run[key].is_null(), "{key} in {run}");
        }
        // Both drive the same 50 m: the closed loop's time and the oracle's agree to within
        // what a constant speed can differ from a regulated one.
        let ratio = run["time_s"].as_f64().unwrap() / run["oracle_time_s"].as_f64().unwrap();
        assert!((0.7..1.3).contains(&ratio), "{run}");
    }
    assert!(dir.join("benchmark-jackal-scale-free.svg").is_file());
    let e = lqri(&["experiment", "benchmark", "--vehicle", "rover"]);
    assert_eq!(e.status.code(), Some(2));
    let e = lqri(&["experiment", "concrete", "--regulator", "paper"]);
    assert_eq!(e.status.code(), Some(2));
}

#[test]
fn a_wheel_log_with_one_sample_in_four_at_half_speed_still_gives_its_steady_windows() {
    // BorealTC's sandy loam excerpt (straight at 0.55 m/s), its wheel file rewritten with
    // every fourth sample at half the speed, as an encoder's sampling can give: judged by its
    // extremes, no window was steady and tune refused the log.
    let fixtures = Path::new(env!("CARGO_MANIFEST_DIR")).join("../logs/tests/fixtures/borealtc");
    let imu = fixtures.join("sandy_loam_imu_06_excerpt.csv");
    let text = std::fs::read_to_string(fixtures.join("sandy_loam_pro_06_excerpt.csv")).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap();
    let columns: Vec<&str> = header.split(',').collect();
    let at = |name: &str| columns.iter().position(|c| *c == name).unwrap();
    let (left, right) = (at("velL"), at("velR"));
    let mut out = format!("{header}\n");
    for (k, line) in lines.enumerate() {
        let mut fields: Vec<String> = line.split(',').map(str::to_owned).collect();
        if k % 4 == 3 {
            for i in [left, right] {
                fields[i] = (fields[i].parse::<f64>().unwrap() / 2.0).to_string();
            }
        }
        out += &(fields.join(",") + "\n");
    }
    let dir = tmp("dropouts");
    let wheels = dir.join("pro.csv");
    std::fs::write(&wheels, out).unwrap();
    let tune = |wheels: &Path| {
        let spec = format!("{},{}", imu.display(), wheels.display());
        let out = ok(lqri(&["tune", "--vehicle", "husky", "--target-speed-mps", "0.55", "--json", &spec]));
        serde_json::from_slice::<Value>(&out.stdout).unwrap()["groups"][0].clone()
    };
    let (clean, dropped) = (tune(&fixtures.join("sandy_loam_pro_06_excerpt.csv")), tune(&wheels));
    assert_eq!(dropped["windows"], clean["windows"], "{dropped}");
    assert!(dropped["speed_samples_set_aside"].as_u64().unwrap() >= 10, "{dropped}");
    assert_eq!(clean["speed_samples_set_aside"], 0);
}

/// `source` with `f` applied to each value of `columns`, written to `dest`.
fn rewritten(source: &Path, columns: &[&str], f: impl Fn(f64) -> f64, dest: &Path) -> String {
    let text = std::fs::read_to_string(source).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap();
    let names: Vec<&str> = header.split(',').collect();
    let at: Vec<usize> = columns.iter().map(|c| names.iter().position(|n| n == c).unwrap()).collect();
    let mut out = format!("{header}\n");
    for line in lines {
        let mut fields: Vec<String> = line.split(',').map(str::to_owned).collect();
        for &i in &at {
            fields[i] = f(fields[i].parse().unwrap()).to_string();
        }
        out += &(fields.join(",") + "\n");
    }
    std::fs::write(dest, out).unwrap();
    dest.to_str().unwrap().to_owned()
}

/// The sandy loam excerpt with its vibration scaled by `gain` (about gravity: `r` by about
/// `gain²`) and its wheels by `speed`, as one `imu.csv,wheels.csv` log in `dir`.
fn sandy_scaled(dir: &Path, gain: f64, speed: f64) -> String {
    let fixtures = Path::new(env!("CARGO_MANIFEST_DIR")).join("../logs/tests/fixtures/borealtc");
    let g = 9.80665;
    let imu = rewritten(
        &fixtures.join("sandy_loam_imu_06_excerpt.csv"),
        &["az"],
        |a| g + gain * (a - g),
        &dir.join(format!("imu_{gain}_{speed}.csv")),
    );
    let wheels = rewritten(
        &fixtures.join("sandy_loam_pro_06_excerpt.csv"),
        &["velL", "velR"],
        |v| v * speed,
        &dir.join(format!("wheels_{gain}_{speed}.csv")),
    );
    format!("{imu},{wheels}")
}

fn tune_json(args: &[&str]) -> (Value, String) {
    let mut all = vec!["tune", "--vehicle", "husky", "--json"];
    all.extend(args);
    let out = ok(lqri(&all));
    (serde_json::from_slice(&out.stdout).unwrap(), String::from_utf8_lossy(&out.stderr).into_owned())
}

#[test]
fn the_target_group_is_chosen_and_a_disagreement_is_said() {
    let dir = tmp("groups");
    let (calm, rough) = (sandy_scaled(&dir, 1.0, 1.0), sandy_scaled(&dir, 2.0, 1.0));
    let base =
        ["--target-speed-mps", "0.55", calm.as_str(), rough.as_str(), "--label", "calm", "--label", "rough"];
    let (first, said) = tune_json(&base);
    assert_eq!(first["target_group"], "calm");
    let r_at = |v: &Value, i: usize| v["groups"][i]["r_at_target"].as_f64().unwrap();
    assert_eq!(first["r0"].as_f64().unwrap(), r_at(&first, 0));
    // Twice the vibration, four times the power above the threshold, about.
    let factor = r_at(&first, 1) / r_at(&first, 0);
    assert!((3.0..5.0).contains(&factor), "{factor}");
    assert!(said.contains("the groups disagree on r at 0.55 m/s beyond their scatter (rough ×"), "{said}");
    assert!(said.contains("r0 is calm's (the first group; --target-group chooses)"), "{said}");
    let mut chosen = base.to_vec();
    chosen.extend(["--target-group", "rough"]);
    let (second, said) = tune_json(&chosen);
    assert_eq!(second["target_group"], "rough");
    assert_eq!(second["r0"].as_f64().unwrap(), r_at(&second, 1));
    assert!(said.contains("r0 is rough's (--target-group)"), "{said}");
    // The same logs, so the same oracle on the chosen group: the target speed.
    assert!((second["groups"][1]["oracle_speed_mps"].as_f64().unwrap() - 0.55).abs() < 1e-9);
    // Unknown group: a usage error naming the groups, before any log is read.
    let mut wrong = base.to_vec();
    wrong.extend(["--target-group", "Rough"]);
    let e = lqri(&[&["tune", "--vehicle", "husky"][..], &wrong].concat());
    assert_eq!(e.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&e.stderr).contains("the groups are 'calm', 'rough'"), "{e:?}");
    // Without labels each log is its own group, and that is said.
    let (_, said) = tune_json(&["--target-speed-mps", "0.55", &calm, &rough]);
    assert!(said.contains("without --label each log is its own group (2 groups"), "{said}");
    let (_, said) = tune_json(&["--target-speed-mps", "0.55", &calm, &rough, "--label", "g", "--label", "g"]);
    assert!(!said.contains("its own group") && !said.contains("disagree"), "{said}");
}

#[test]
fn a_slope_over_a_narrow_span_of_speeds_is_said_uncertain() {
    let dir = tmp("narrow");
    // 0.55 and 0.66 m/s (×1.2), r about ×1.21 apart: a slope near 1 over a narrow span.
    let (slow, fast) = (sandy_scaled(&dir, 1.0, 1.0), sandy_scaled(&dir, 1.1, 1.2));
    let (v, said) =
        tune_json(&["--target-speed-mps", "0.55", &slow, &fast, "--label", "sandy", "--label", "sandy"]);
    assert_eq!(v["slope_source"], "fitted");
    let span = v["slope_span"].as_f64().unwrap();
    assert!((1.15..1.25).contains(&span), "{v}");
    let error = v["slope_std_error"].as_f64().unwrap();
    assert!(error > 0.0 && error.is_finite(), "{v}");
    assert!(said.contains("fitted over speeds within ×1.2"), "{said}");
    assert!(said.contains(&format!("± {error:.3}")), "{said}");
    // The table carries the error too.
    let out = ok(lqri(&[
        "tune",
        "--vehicle",
        "husky",
        "--target-speed-mps",
        "0.55",
        &slow,
        &fast,
        "--label",
        "s",
        "--label",
        "s",
    ]));
    let table = String::from_utf8_lossy(&out.stdout);
    assert!(
        table.contains(&format!("± {error:.3}, fitted to the groups that span speeds, over ×1.20")),
        "{table}"
    );
    // One speed: the default slope, no error, no warning.
    let (v, said) = tune_json(&["--target-speed-mps", "0.55", &slow]);
    assert!(v["slope_std_error"].is_null() && v["slope_span"].is_null(), "{v}");
    assert!(!said.contains("uncertain"), "{said}");
}
