//! `lqri tune` on the BorealTC excerpt, rewritten: dropouts in the wheel log, groups that
//! disagree, a narrow span of speeds.

use serde_json::Value;
use std::path::Path;

use super::*;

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
    sandy_scaled_axes(dir, gain, speed, &["az"])
}

/// [`sandy_scaled`] with `axes` scaled (each about a constant, which its windows' means take).
fn sandy_scaled_axes(dir: &Path, gain: f64, speed: f64, axes: &[&str]) -> String {
    let fixtures = Path::new(env!("CARGO_MANIFEST_DIR")).join("../logs/tests/fixtures/borealtc");
    let g = 9.80665;
    let imu = rewritten(
        &fixtures.join("sandy_loam_imu_06_excerpt.csv"),
        axes,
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

/// The sandy loam IMU excerpt with `f(row, time, az)` giving each row's (time, az), as `name`
/// in `dir`, paired with its wheel file.
fn imu_rewritten(dir: &Path, name: &str, f: impl Fn(usize, f64, f64) -> (f64, f64)) -> String {
    let fixtures = Path::new(env!("CARGO_MANIFEST_DIR")).join("../logs/tests/fixtures/borealtc");
    let text = std::fs::read_to_string(fixtures.join("sandy_loam_imu_06_excerpt.csv")).unwrap();
    let mut lines = text.lines();
    let mut out = format!("{}\n", lines.next().unwrap());
    for (k, line) in lines.enumerate() {
        let mut fields: Vec<String> = line.split(',').map(str::to_owned).collect();
        let (t, az) = f(k, fields[0].parse().unwrap(), fields[6].parse().unwrap());
        (fields[0], fields[6]) = (t.to_string(), az.to_string());
        out += &(fields.join(",") + "\n");
    }
    let imu = dir.join(name);
    std::fs::write(&imu, out).unwrap();
    format!("{},{}", imu.display(), fixtures.join("sandy_loam_pro_06_excerpt.csv").display())
}

#[test]
fn non_finite_imu_values_and_a_clock_that_jumps_back_are_said_as_such() {
    let dir = tmp("imu-faults");
    // NaN in 30 samples of one window: left out for its values, not "lost to gaps".
    let nan =
        imu_rewritten(&dir, "nan.csv", |k, t, az| (t, if (300..330).contains(&k) { f64::NAN } else { az }));
    let (v, err) = tune_json(&["--target-speed-mps", "0.55", &nan]);
    let why = &v["groups"][0]["left_out_by_reason"];
    assert_eq!((why["non_finite_imu"].as_u64(), why["gaps"].as_u64()), (Some(1), Some(0)), "{why}\n{err}");
    // The clock jumps back 5 s at 6 s into the log: the samples are sorted among others and the
    // windows mix two stretches of the run. Tuned without a word, r0 came out 17 % off.
    let back = imu_rewritten(&dir, "back.csv", |k, t, az| (if k >= 600 { t - 5.0 } else { t }, az));
    let (_, err) = tune_json(&["--target-speed-mps", "0.55", &back]);
    assert!(
        err.contains("stamps out of order or repeated") && err.contains("does its clock jump back"),
        "{err}"
    );
    let (_, clean) = tune_json(&["--target-speed-mps", "0.55", &nan]);
    assert!(!clean.contains("out of order"), "{clean}");
}

#[test]
fn tuning_in_a_w_takes_a_set_point_in_m_s2_or_a_class_and_finds_its_speed() {
    // The excerpt at 0.55 m/s and a copy of it at 0.33 m/s with its vibration × 0.6: a_w
    // grows as the speed (a slope of 1).
    let dir = tmp("tune_aw");
    let (fast, slow) = (sandy_scaled(&dir, 1.0, 1.0), sandy_scaled(&dir, 0.6, 0.6));
    let base = ["--measure", "iso2631", "--label", "s", "--label", "s"];
    let with = |extra: &[&str]| {
        let mut all: Vec<&str> = base.to_vec();
        all.extend(extra);
        all.push(&fast);
        all.push(&slow);
        tune_json(&all)
    };
    let (at_speed, said) = with(&["--target-speed-mps", "0.55"]);
    // The logs' 100 Hz leave out the top of Wk's band, which the configuration is warned of.
    assert!(said.contains("Nyquist limit of 50 Hz leaves out 50-100 Hz"), "{said}");
    let aw = at_speed["r0"].as_f64().unwrap();
    // A chassis IMU's a_w on sandy loam at 0.55 m/s: about 1.5 m/s² (docs/COMFORT.md).
    assert!((0.5..3.0).contains(&aw), "{aw}");
    assert!((at_speed["slope"].as_f64().unwrap() - 1.0).abs() < 0.05, "{}", at_speed["slope"]);
    assert_eq!(at_speed["config"]["ratio"]["measure"], "iso2631");
    // That a_w as the set point gives back that speed as V0.
    let (given, _) = with(&["--target-aw-mps2", &aw.to_string()]);
    let v0 = given["config"]["regulator"]["v0_mps"].as_f64().unwrap();
    assert!((v0 - 0.55).abs() < 0.01, "{v0}");
    // A class: below "not uncomfortable"'s end, 0.315 m/s², slower still.
    let (class, _) = with(&["--target-aw-mps2", "not-uncomfortable"]);
    assert_eq!(class["r0"], 0.315);
    assert!(class["config"]["regulator"]["v0_mps"].as_f64().unwrap() < v0);
    // Far beyond the logs' speeds: the power law extrapolated, V0 held to the top speed, both
    // said; 0.55 m/s, within them, says neither.
    let mut all: Vec<&str> = base.to_vec();
    all.extend(["--target-aw-mps2", "10", fast.as_str(), slow.as_str()]);
    let (far, said) = tune_json(&all);
    assert_eq!(far["config"]["regulator"]["v0_mps"], 1.0);
    assert!(said.contains("outside its logs' speeds") && said.contains("V0 = 1.000 m/s, held"), "{said}");
    let aw_text = aw.to_string();
    let mut all: Vec<&str> = base.to_vec();
    all.extend(["--target-aw-mps2", aw_text.as_str(), fast.as_str(), slow.as_str()]);
    let said = tune_json(&all).1;
    assert!(
        !said.contains("outside its logs' speeds") && !said.contains("held"),
        "within the logs' speeds: {said}"
    );
    // One speed alone spans none: the slope is a_w's default, 0.8, not r's 2.
    let (one, said) = tune_json(&["--measure", "iso2631", "--target-speed-mps", "0.55", &fast]);
    assert_eq!(one["slope"], lqri_core::Measure::Iso2631.default_slope(), "{said}");
    assert_eq!(one["slope"], 0.8, "{said}");
    assert_eq!(one["config"]["regulator"]["slope"], 0.8);
    assert!(!said.contains("straight, steady window"), "{said}");
    // 8 s of it: a fit on 8 windows, said.
    let short = dir.join("short.csv");
    let text = std::fs::read_to_string(fast.split(',').next().unwrap()).unwrap();
    let head: Vec<&str> = text.lines().take(801).collect();
    std::fs::write(&short, head.join("\n") + "\n").unwrap();
    let wheels = fast.split(',').nth(1).unwrap();
    let short_log = format!("{},{wheels}", short.display());
    let (_, said) = tune_json(&["--measure", "iso2631", "--target-speed-mps", "0.55", &short_log]);
    assert!(said.contains("rests on only 8 straight, steady windows, fewer than 10"), "{said}");
    // --r0 is r's; a_w has --target-aw-mps2.
    let e = lqri(&["tune", "--vehicle", "husky", "--measure", "iso2631", "--r0", "0.01", &fast]);
    assert_eq!(e.status.code(), Some(2));
    let err = String::from_utf8_lossy(&e.stderr);
    assert!(err.contains("--target-aw-mps2"), "{err}");
}

#[test]
fn tuning_the_vector_sum_writes_a_configuration_that_regulates_it() {
    let dir = tmp("tune_vector_sum");
    let xyz = ["ax", "ay", "az"];
    let (fast, slow) = (sandy_scaled_axes(&dir, 1.0, 1.0, &xyz), sandy_scaled_axes(&dir, 0.6, 0.6, &xyz));
    let base = ["--measure", "iso2631", "--label", "s", "--label", "s", "--target-speed-mps", "0.55"];
    let with = |extra: &[&str]| {
        let mut all: Vec<&str> = base.to_vec();
        all.extend(extra);
        all.extend([fast.as_str(), slow.as_str()]);
        tune_json(&all).0
    };
    let vertical = with(&[]);
    let summed = with(&["--vector-sum", "1.4,1.4,1"]);
    let ratio = &summed["config"]["ratio"];
    assert_eq!(ratio["aw_axes"], "vector-sum");
    assert_eq!(ratio["aw_factors"], serde_json::json!([1.4, 1.4, 1.0]));
    let axes: Vec<&str> = summed["config"]["imu"]["signals"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| s["axis"].as_str().unwrap())
        .collect();
    assert_eq!(axes, ["x", "y", "z"]);
    // The excerpt's horizontal axes shake too: the total at 0.55 m/s is above the vertical's.
    let (total, z) = (summed["r0"].as_f64().unwrap(), vertical["r0"].as_f64().unwrap());
    assert!(total > 1.05 * z, "{total} against {z}");
    // The file it writes is one the node runs.
    let out = dir.join("summed.toml");
    let mut all = vec!["tune", "--vehicle", "husky"];
    all.extend(base);
    all.extend(["--vector-sum", "--out", out.to_str().unwrap(), fast.as_str(), slow.as_str()]);
    ok(lqri(&all));
    ok(lqri(&["config", "--config", out.to_str().unwrap()]));
    assert!(std::fs::read_to_string(&out).unwrap().contains("aw_axes = \"vector-sum\""));
    // The vector sum is a_w's, and its factors are three from 0.1 to 2.
    for (args, said) in [
        (vec!["--target-speed-mps", "0.55", "--vector-sum"], "needs --measure iso2631"),
        (vec!["--measure", "iso2631", "--target-speed-mps", "0.55", "--vector-sum", "1,0,1"], "--vector-sum"),
        (vec!["--measure", "iso2631", "--target-speed-mps", "0.55", "--vector-sum", "1,1"], "three factors"),
        (
            vec!["--measure", "iso2631", "--target-speed-mps", "0.55", "--vector-sum", "1,1,0.01"],
            "this is k_z",
        ),
    ] {
        // The log first: a bare --vector-sum before it would take it for its factors.
        let mut all = vec!["tune", "--vehicle", "husky", fast.as_str()];
        all.extend(args);
        let e = lqri(&all);
        assert_eq!(e.status.code(), Some(2));
        let err = String::from_utf8_lossy(&e.stderr);
        assert!(err.contains(said), "{err}");
    }
    // A bare --vector-sum before the only log takes it for its factors, and says so.
    let e = lqri(&[
        "tune",
        "--vehicle",
        "husky",
        "--measure",
        "iso2631",
        "--target-speed-mps",
        "0.55",
        "--vector-sum",
        &fast,
    ]);
    assert_eq!(e.status.code(), Some(2));
    let err = String::from_utf8_lossy(&e.stderr);
    assert!(err.contains("took") && err.contains("it is a file"), "{err}");
}
