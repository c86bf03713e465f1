//! `lqri experiment replay`: its JSON contract on the built-in ground, LOGs grouped by label,
//! and a clear refusal of every bad setting.

use serde_json::Value;

use super::*;

#[test]
fn replay_json_contract_on_the_builtin_ground() {
    let out =
        lqri(&["experiment", "replay", "--at-speed-mps", "0.45", "--seeds", "2", "--seed", "7", "--json"]);
    let v = stdout_json(&out);
    let runs = v["runs"].as_array().unwrap();
    // Five terrains, one speed each, two seeds.
    assert_eq!(runs.len(), 10);
    for run in runs {
        for field in super::contract::BENCH_RUN_FIELDS.iter().chain(&["at_speed_mps"]) {
            assert!(run.get(field).is_some(), "{field} missing: {run}");
        }
        assert_eq!(run["at_speed_mps"], 0.45);
        assert_eq!(run["oracle_speed_mps"], 0.45);
        assert!([7, 8].contains(&run["seed"].as_u64().unwrap()));
    }
    let terrains: Vec<&str> = runs.iter().map(|r| r["terrain"].as_str().unwrap()).collect();
    for t in ["asphalt", "flooring", "ice", "sandy-loam", "snow"] {
        assert!(terrains.contains(&t), "{t}");
    }
    // The plant's own check: every speed of every terrain with two or more is held out once.
    let held = v["validation"]["held_out"].as_array().unwrap();
    assert_eq!(held.len(), 9);
    let share = v["validation"]["share_within"].as_f64().unwrap();
    let within = held.iter().filter(|h| h["within"] == Value::Bool(true)).count();
    assert_close!(share, within as f64 / 9.0, 1e-12);
    assert_eq!(v["validation"]["passes"].as_bool().unwrap(), share >= 0.8);
    // Each recorded speed with its a_w (ISO 2631-1) beside its r: a chassis IMU's 0.1–3 m/s².
    let speeds = v["speeds"].as_array().unwrap();
    assert_eq!(speeds.len(), 10);
    assert!(speeds.iter().all(|s| (0.1..3.0).contains(&s["aw_median_mps2"].as_f64().unwrap())), "{speeds:?}");
    // A set point per terrain at the speed asked, with the oracle's share over its windows.
    let set_points = v["set_points"].as_array().unwrap();
    assert_eq!(set_points.len(), 5);
    assert!(
        set_points.iter().all(|p| p["r0"].as_f64().unwrap() > 0.0 && p["windows"].as_u64().unwrap() >= 60)
    );
}

#[test]
fn replay_in_a_w_takes_one_set_point_on_every_terrain() {
    // A class name stands for where the next class begins: "not uncomfortable" below 0.315.
    let out = lqri(&[
        "experiment",
        "replay",
        "--measure",
        "iso2631",
        "--target-aw-mps2",
        "not-uncomfortable",
        "--json",
    ]);
    let v = stdout_json(&out);
    assert_eq!(v["measure"], "iso2631");
    assert_eq!(v["set_point"], 0.315);
    let points = v["set_points"].as_array().unwrap();
    assert_eq!(points.len(), 5);
    // The oracle at 0.315 m/s² is slower than at the default 0.5 on every terrain.
    let out = lqri(&["experiment", "replay", "--measure", "iso2631", "--json"]);
    // The recordings' 100 Hz leave out the top of Wk's band: said once, for all five.
    let said = String::from_utf8_lossy(&out.stderr);
    assert_eq!(said.matches("Nyquist limit of 50 Hz").count(), 1, "{said}");
    assert!(said.contains("asphalt, flooring, ice, sandy-loam, snow at 100 Hz"), "{said}");
    let default = stdout_json(&out);
    for (low, mid) in points.iter().zip(default["set_points"].as_array().unwrap()) {
        assert_eq!(low["r0"], 0.315);
        assert_eq!(mid["r0"], 0.5);
        assert!(low["at_speed_mps"].as_f64().unwrap() < mid["at_speed_mps"].as_f64().unwrap(), "{low} {mid}");
    }
}

#[test]
fn replay_says_when_no_speed_meets_the_set_point() {
    // 0.01 m/s² is below every terrain's a_w even at the floor: each oracle is the floor, and
    // its median many times the set point.
    let out = lqri(&["experiment", "replay", "--measure", "iso2631", "--target-aw-mps2", "0.01", "--json"]);
    let said = String::from_utf8_lossy(&out.stderr);
    assert_eq!(said.matches("no speed from 0.1 to 1 m/s meets it there").count(), 5, "{said}");
    let v = stdout_json(&out);
    for p in v["set_points"].as_array().unwrap() {
        assert_eq!(p["at_speed_mps"], 0.1, "{p}");
        assert!(p["median_over_set_point"].as_f64().unwrap() > 1.1, "{p}");
    }
    // At the default, every oracle meets its set point, and nothing is said.
    let out = lqri(&["experiment", "replay", "--measure", "iso2631", "--json"]);
    assert!(!String::from_utf8_lossy(&out.stderr).contains("meets it there"));
    let v = stdout_json(&out);
    for p in v["set_points"].as_array().unwrap() {
        assert!((p["median_over_set_point"].as_f64().unwrap() - 1.0).abs() < 0.1, "{p}");
    }
}

#[test]
fn replay_regulates_the_vector_sum_over_the_recordings_three_axes() {
    let v = stdout_json(&lqri(&["experiment", "replay", "--measure", "iso2631", "--vector-sum", "--json"]));
    assert_eq!(v["aw_factors"], serde_json::json!([1.0, 1.0, 1.0]));
    let vertical = stdout_json(&lqri(&["experiment", "replay", "--measure", "iso2631", "--json"]));
    assert!(vertical.get("aw_factors").is_none(), "left out without the vector sum, as in the benchmark");
    // The total is above the vertical alone, so its oracle at 0.5 m/s² is slower everywhere.
    let points = v["set_points"].as_array().unwrap();
    for (summed, z) in points.iter().zip(vertical["set_points"].as_array().unwrap()) {
        assert_eq!(summed["terrain"], z["terrain"]);
        assert!(
            summed["at_speed_mps"].as_f64().unwrap() < z["at_speed_mps"].as_f64().unwrap(),
            "{summed} {z}"
        );
    }
    assert_eq!(v["runs"].as_array().unwrap().len(), 5);
    // The benchmark sums the simulated IMU's axes only for a_w.
    let (code, err) = failure(&["experiment", "benchmark", "--vehicle", "husky", "--vector-sum"]);
    assert_eq!(code, 2);
    assert!(err.contains("it needs --measure iso2631"), "{err}");
}

#[test]
fn replay_takes_logs_grouped_by_label() {
    // The excerpt: 12 s at 0.55 m/s on sandy loam. A copy of it with the wheel speeds × 0.6
    // stands for a second run of the same ground at 0.33 m/s (the same vibration, so r does
    // not change with speed there: a slope of 0).
    let imu = fixture();
    let wheels = imu.with_file_name("sandy_loam_pro_06_excerpt.csv");
    let slow_wheels = shifted(&scaled_wheels(&wheels, 0.6, "replay_slow_pro0.csv"), "replay_slow_pro.csv");
    // A copy of the IMU file, 100 s later: the same file twice, or a copy of it at the same
    // stamps, would be its windows counted twice.
    let slow_imu = shifted(&imu, "replay_slow_imu.csv");
    let fast = format!("{},{}", s(&imu), s(&wheels));
    let slow = format!("{},{}", s(&slow_imu), s(&slow_wheels));
    let (code, err) = failure(&["experiment", "replay", &fast, &format!("{},{}", s(&imu), s(&slow_wheels))]);
    assert_eq!(code, 2);
    assert!(err.contains("IMU is given twice"), "{err}");
    let copy = temp("replay_copy_imu.csv", &std::fs::read(&imu).unwrap());
    let (code, err) = failure(&["experiment", "replay", &fast, &format!("{},{}", s(&copy), s(&wheels))]);
    assert_eq!(code, 2);
    assert!(err.contains("hold one IMU recording"), "{err}");
    // One run alone gives one speed, and nothing to extrapolate with: refused by name, as the
    // data's fault.
    let (code, err) = failure(&["experiment", "replay", &fast, "--label", "sand", "--seeds", "1"]);
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("two recorded speeds"), "{err}");
    // A label is a table's row: a newline in it would break the table.
    let (code, err) = failure(&["experiment", "replay", &fast, "--label", "sand\nice"]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("cannot hold a control character"), "{err}");
    let out = lqri(&["experiment", "replay", &fast, &slow, "--label", "sand", "--label", "sand", "--json"]);
    let v = stdout_json(&out);
    let points = v["set_points"].as_array().unwrap();
    assert_eq!(points.len(), 2, "{points:?}");
    assert!(points.iter().all(|p| p["terrain"] == "sand"));
    let speeds: Vec<f64> =
        v["speeds"].as_array().unwrap().iter().map(|x| x["speed_mps"].as_f64().unwrap()).collect();
    assert!((speeds[0] / speeds[1] - 0.6).abs() < 0.02, "{speeds:?}");
    // Each held out leaves one speed and no other terrain: nothing to extrapolate with.
    assert_eq!(v["validation"]["held_out"].as_array().unwrap().len(), 0);
    assert_eq!(v["validation"]["unpredictable"], 2);
    assert_eq!(v["validation"]["passes"], false);
    // A run recorded beyond the robot's top speed (×3: 1.65 m/s) is no set point, and said.
    let beyond_imu = shifted(&imu, "replay_beyond_imu.csv");
    let beyond_wheels =
        shifted(&scaled_wheels(&wheels, 3.0, "replay_beyond_pro0.csv"), "replay_beyond_pro.csv");
    let beyond = format!("{},{}", s(&beyond_imu), s(&beyond_wheels));
    let out = lqri(&["experiment", "replay", &fast, &beyond, "--label", "sand", "--label", "sand", "--json"]);
    let said = String::from_utf8_lossy(&out.stderr);
    assert!(said.contains("its recorded speed 1.6") && said.contains("beyond the 0.1-1 m/s"), "{said}");
    let v = stdout_json(&out);
    let points = v["set_points"].as_array().unwrap();
    assert_eq!(points.len(), 1, "{points:?}");
    assert!(points[0]["at_speed_mps"].as_f64().unwrap() < 1.0);
    // --label counts must match the LOGs.
    let (code, err) = failure(&["experiment", "replay", &fast, &slow, "--label", "sand"]);
    assert_eq!(code, 2);
    assert!(err.contains("1 labels for 2 logs"), "{err}");
}

/// A copy of the CSV `path` 100 s later (its first column, time, + 100), as the temporary file
/// `name`: another recording, as far as the replay can tell.
fn shifted(path: &std::path::Path, name: &str) -> std::path::PathBuf {
    let text = std::fs::read_to_string(path).unwrap();
    let mut out = String::new();
    for (i, line) in text.lines().enumerate() {
        match line.split_once(',') {
            Some((t, rest)) if i > 0 => out += &format!("{},{rest}", t.parse::<f64>().unwrap() + 100.0),
            _ => out += line,
        }
        out += "\n";
    }
    temp(name, out.as_bytes())
}

/// A copy of the wheel log `wheels` with its wheel speeds × `factor`, as the temporary file `name`.
fn scaled_wheels(wheels: &std::path::Path, factor: f64, name: &str) -> std::path::PathBuf {
    let text = std::fs::read_to_string(wheels).unwrap();
    let mut out = String::new();
    for (i, line) in text.lines().enumerate() {
        if i == 0 {
            out += line;
        } else {
            let cells: Vec<String> =
                line.split(',')
                    .enumerate()
                    .map(|(j, c)| {
                        if j >= 3 { format!("{}", c.parse::<f64>().unwrap() * factor) } else { c.to_owned() }
                    })
                    .collect();
            out += &cells.join(",");
        }
        out += "\n";
    }
    temp(name, out.as_bytes())
}

#[test]
fn replay_refuses_an_imu_that_never_changes_by_name() {
    // The excerpt's wheels with an IMU stuck at 1 g: no window has any vibration.
    let wheels = fixture().with_file_name("sandy_loam_pro_06_excerpt.csv");
    let mut flat = String::from("time,az\n");
    for i in 0..1200 {
        flat += &format!("{},9.81\n", 10.0 + f64::from(i) / 100.0);
    }
    let imu = temp("replay_flat_imu.csv", flat.as_bytes());
    let (code, err) = failure(&["experiment", "replay", &format!("{},{}", s(&imu), s(&wheels))]);
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("without vibration"), "{err}");
    // Beside a terrain the plant can play, it is left out with a warning, as `tune` leaves
    // out a log with no usable window.
    let good = format!("{},{}", s(&fixture()), s(&wheels));
    let slow = format!(
        "{},{}",
        s(&shifted(&fixture(), "replay_flat_other_imu.csv")),
        s(&shifted(&scaled_wheels(&wheels, 0.6, "replay_flat_slow_pro0.csv"), "replay_flat_slow_pro.csv"))
    );
    let flat = format!("{},{}", s(&imu), s(&wheels));
    // The two good runs as sand, the flat one under `label`.
    let with_flat_as = |label: &str| {
        lqri(&[
            "experiment",
            "replay",
            &good,
            &slow,
            &flat,
            "--label",
            "sand",
            "--label",
            "sand",
            "--label",
            label,
            "--json",
        ])
    };
    let out = with_flat_as("flat");
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("warning: terrain flat") && err.contains("left out"), "{err}");
    let v = stdout_json(&out);
    assert!(v["set_points"].as_array().unwrap().iter().all(|p| p["terrain"] == "sand"), "{v}");
    // Within a terrain the plant can play, that log is left out by name: it had been dropped
    // without a word.
    let out = with_flat_as("sand");
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains(&format!("warning: terrain sand: {flat} has no straight, steady window")), "{err}");
}

#[test]
fn replay_bad_settings_are_usage_errors() {
    for (args, what) in [
        (vec!["--at-speed-mps", "0"], "--at-speed-mps"),
        // Under the robot defaults' floor: a speed the limit never goes down to.
        (vec!["--at-speed-mps", "0.06"], "regulator.v_min_mps"),
        (vec!["--at-speed-mps", "0.4", "--at-speed-mps", "0.4"], "given twice"),
        (vec![""], "a LOG is empty"),
        (vec!["--at-speed-mps", "3"], "--at-speed-mps"),
        (vec!["--at-speed-mps", "nan"], "--at-speed-mps"),
        (vec!["--regulator", "pid"], "--regulator"),
        (vec!["--vehicle", "jackal"], "not --runs, --mcap or --vehicle"),
        (vec!["--label", "ice"], "--label"),
        (vec!["--seeds", "0"], "--seeds"),
        (vec!["--measure", "rms"], "--measure rms: ratio (or r) or iso2631"),
        (vec!["--target-aw-mps2", "0.5"], "set point of --measure iso2631"),
        (vec!["--measure", "iso2631", "--target-aw-mps2", "20"], "[0.01, 10] m/s²"),
        (vec!["--measure", "iso2631", "--target-aw-mps2", "-1"], "[0.01, 10] m/s²"),
        (
            vec!["--measure", "iso2631", "--target-aw-mps2", "comfy"],
            "not-uncomfortable, a-little-uncomfortable",
        ),
        (vec!["--measure", "iso2631", "--target-aw-mps2", "extremely-uncomfortable"], "no upper end"),
        (
            vec!["--measure", "iso2631", "--target-aw-mps2", "0.5", "--at-speed-mps", "0.4"],
            "one or the other",
        ),
        (vec!["--measure", "iso2631", "--regulator", "paper"], "a_w takes the scale-free law"),
        (vec!["--vector-sum"], "needs --measure iso2631"),
        (vec!["--measure", "iso2631", "--vector-sum", "1,3,1"], "this is k_y"),
        // The plant's median where the set point is asked for must be one the measure takes.
        (
            vec!["--measure", "iso2631", "--vector-sum", "2,2,2", "--at-speed-mps", "1"],
            "terrain sandy-loam at 1.000 m/s: the plant's median a_w there is",
        ),
    ] {
        let mut all = vec!["experiment", "replay"];
        all.extend(args.iter());
        let (code, err) = failure(&all);
        assert_eq!(code, 2, "{args:?}: {err}");
        assert!(err.contains(what), "{args:?}: {err}");
    }
    // A LOG that is not there is the data's fault, named once.
    let (code, err) = failure(&["experiment", "replay", "no-such-log.mcap"]);
    assert_eq!(code, 1, "{err}");
    assert_eq!(err.matches("no-such-log.mcap").count(), 1, "{err}");
    // Only replay takes LOGs.
    let (code, err) = failure(&["experiment", "benchmark", "--vehicle", "husky", "x.csv"]);
    assert_eq!(code, 2);
    assert!(err.contains("for experiment replay"), "{err}");
}
