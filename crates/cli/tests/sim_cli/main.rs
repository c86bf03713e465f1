//! `lqri simulate`, `lqri terrain curve` and `lqri experiment`: output contracts and errors.
// A test file: clippy.toml lets tests unwrap and index, and this marks its helpers as tests
// too (clippy counts only `#[test]` functions and `cfg(test)` items: rust-clippy#13981).
#![cfg(test)]

use lqri_testing::assert_close;
use std::path::PathBuf;
use std::process::{Command, Output};

use serde_json::Value;

fn lqri(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_lqri")).args(args).output().expect("runs lqri")
}

fn tmp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("lqri-sim-cli-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn ok_json(out: &Output) -> Value {
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    serde_json::from_slice(&out.stdout).expect("one JSON object")
}

mod terrain;

#[test]
fn experiment_json_contract_and_files() {
    let dir = tmp("exp");
    let v =
        ok_json(&lqri(&["experiment", "concrete", "--json", "--seed", "2", "--out", dir.to_str().unwrap()]));
    assert_eq!(v["experiment"], "concrete");
    assert_eq!(v["seed"], 2);
    assert_eq!(v["r0"], 0.1);
    let runs = v["runs"].as_array().unwrap();
    assert_eq!(runs.len(), 2);
    for run in runs {
        for key in
            ["name", "mode", "ki", "reached", "time_s", "mean_speed_mps", "max_speed_mps", "exceed_fraction"]
        {
            assert!(!run[key].is_null(), "{key} in {run}");
        }
        let w = &run["windows"][0];
        for key in ["t_s", "r", "v_max_mps", "speed_mps", "x_m", "surface"] {
            assert!(!w[key].is_null(), "window {key}");
        }
    }
    assert_eq!(runs[0]["mode"], "open-loop");
    assert_eq!(runs[1]["mode"], "closed-loop");
    assert_eq!(v["oracle"][0]["terrain"], "concrete");
    assert!(v["oracle"][0]["speed_mps"].as_f64().unwrap() > 0.0);
    let claims = v["claims"].as_array().unwrap();
    assert!(claims.iter().any(|c| c["id"] == "C2"));
    assert!(claims.iter().all(|c| c["pass"].is_boolean() && c["detail"].is_string()));
    for f in ["report.md", "concrete-closed-loop.csv", "concrete-closed-loop.svg", "concrete-closed-loop.png"]
    {
        assert!(dir.join(f).is_file(), "{f}");
    }
    let report = std::fs::read_to_string(dir.join("report.md")).unwrap();
    assert!(report.contains("oracle"), "{report}");
    for c in claims {
        let verdict = if c["pass"].as_bool().unwrap() { "PASS" } else { "FAIL" };
        let row = format!("| {} | **{verdict}** |", c["id"].as_str().unwrap());
        assert!(report.contains(&row), "{row} not in {report}");
    }
}

#[test]
fn experiment_text_table_and_unknown_name() {
    let dir = tmp("table");
    let out = lqri(&["experiment", "ki-sweep", "--out", dir.to_str().unwrap()]);
    assert!(out.status.success());
    let text = String::from_utf8_lossy(&out.stdout);
    // The table says what the report says, claim by claim (whichever way they go); the report
    // and the JSON say the same (`experiment_json_contract_and_files`), so one run is enough.
    let report = std::fs::read_to_string(dir.join("report.md")).unwrap();
    let claims: Vec<(&str, bool)> = report
        .lines()
        .filter_map(|l| {
            let mut cells = l.split('|').map(str::trim).skip(1);
            let id = cells.next().filter(|c| c.len() == 2 && c.starts_with('C'))?;
            Some((id, cells.next()? == "**PASS**"))
        })
        .collect();
    assert!(claims.iter().any(|(id, _)| *id == "C6"), "{report}");
    for (id, pass) in &claims {
        let line = format!("{id}  {}", if *pass { "PASS" } else { "FAIL" });
        assert!(text.lines().any(|l| l.starts_with(&line)), "{line} not in {text}");
    }
    let passed = claims.iter().filter(|(_, pass)| *pass).count();
    assert!(text.contains(&format!("{passed} of {} claims pass", claims.len())), "{text}");
    let out = lqri(&["experiment", "gravel"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("unknown experiment `gravel`"));
}

#[test]
fn simulate_default_and_print_scenario_round_trip() {
    let out = lqri(&["simulate", "--print-scenario"]);
    assert!(out.status.success());
    let dir = tmp("sim");
    let scenario = dir.join("scenario.toml");
    std::fs::write(&scenario, &out.stdout).unwrap();
    let a = lqri(&[
        "simulate",
        "--scenario",
        scenario.to_str().unwrap(),
        "--out",
        dir.join("a").to_str().unwrap(),
    ]);
    assert!(a.status.success(), "{}", String::from_utf8_lossy(&a.stderr));
    let b = lqri(&["simulate", "--out", dir.join("b").to_str().unwrap()]);
    assert!(b.status.success());
    // The template leaves the name empty: the run is named after its vehicle, ground and mode.
    let csv_a = std::fs::read(dir.join("a/jackal-concrete-closed-loop.csv")).unwrap();
    let csv_b = std::fs::read(dir.join("b/concrete-closed-loop.csv")).unwrap();
    assert_eq!(csv_a, csv_b, "the printed scenario is the default one");
    let header = String::from_utf8_lossy(&csv_a).lines().next().unwrap().to_owned();
    assert_eq!(
        header,
        "t_s,x_m,y_m,theta_rad,cmd_speed_mps,speed_mps,v_max_mps,az_mps2,r,distance_m,surface"
    );
    assert!(dir.join("a/jackal-concrete-closed-loop.png").is_file());
}

#[test]
fn simulate_rejects_bad_scenarios_naming_the_field() {
    let dir = tmp("bad");
    for (name, text, needle) in [
        (
            "unknown.toml",
            "terrain = [{ from_m = 0.0, surface = \"concrete\" }]\nspeed = 3\n",
            "unknown field `speed`",
        ),
        ("preset.toml", "terrain = [{ from_m = 0.0, surface = \"lava\" }]\n", "unknown terrain `lava`"),
        (
            "order.toml",
            "terrain = [{ from_m = 0.0, surface = \"concrete\" }, { from_m = 0.0, surface = \"mulch\" }]\n",
            "terrain[1].from_m",
        ),
        (
            "rate.toml",
            "terrain = [{ from_m = 0.0, surface = \"concrete\" }]\n[controller.ratio]\nfs_hz = 100.0\n",
            "controller.ratio.fs_hz",
        ),
        (
            "vehicle.toml",
            "vehicle = \"tank\"\nterrain = [{ from_m = 0.0, surface = \"concrete\" }]\n",
            "unknown vehicle `tank`",
        ),
    ] {
        let path = dir.join(name);
        std::fs::write(&path, text).unwrap();
        let out = lqri(&["simulate", "--scenario", path.to_str().unwrap(), "--out", dir.to_str().unwrap()]);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{name}: {err}");
        assert!(err.contains(needle), "{name}: {err}");
        assert!(!err.contains("panicked"));
    }
}

#[test]
fn simulate_writes_mcap() {
    let dir = tmp("mcap");
    let file = dir.join("run.mcap");
    let out = lqri(&["simulate", "--out", dir.to_str().unwrap(), "--mcap", file.to_str().unwrap()]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let bytes = std::fs::read(&file).unwrap();
    assert_eq!(&bytes[..8], b"\x89MCAP0\r\n");
    // A folder that is not there is refused before the run (it was found after it, exit 1).
    let missing = dir.join("no-such-folder").join("run.mcap");
    let out = lqri(&["simulate", "--out", dir.to_str().unwrap(), "--mcap", missing.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("does not exist"));
}

#[test]
fn analyze_reads_simulated_mcap_like_the_controller() {
    let dir = tmp("mcap-analyze");
    let file = dir.join("run.mcap");
    assert!(
        lqri(&["simulate", "--out", dir.to_str().unwrap(), "--mcap", file.to_str().unwrap()])
            .status
            .success()
    );
    let v = ok_json(&lqri(&["analyze", file.to_str().unwrap(), "--json"]));
    let csv = std::fs::read_to_string(dir.join("concrete-closed-loop.csv")).unwrap();
    let from_controller: Vec<f64> = csv
        .lines()
        .skip(1)
        .filter_map(|l| l.split(',').nth(8).filter(|r| !r.is_empty()))
        .map(|r| r.parse().unwrap())
        .collect();
    let from_log: Vec<f64> =
        v["windows"].as_array().unwrap().iter().map(|w| w["r"].as_f64().unwrap()).collect();
    assert_eq!(from_log.len(), from_controller.len());
    for (a, b) in from_log.iter().zip(&from_controller) {
        assert_close!(a, b, 1e-12, "{a} vs {b}");
    }
    let logtime =
        ok_json(&lqri(&["analyze", file.to_str().unwrap(), "--time", "log", "--signal", "x,z", "--json"]));
    assert_eq!(logtime["windows"].as_array().unwrap().len(), from_log.len());

    // Malformed: truncated, wrong topic, a topic of another type, bad axis.
    let bytes = std::fs::read(&file).unwrap();
    let cut = dir.join("cut.mcap");
    std::fs::write(&cut, &bytes[..bytes.len() / 3]).unwrap();
    for (args, code, needle) in [
        (vec![cut.to_str().unwrap()], 1, "cut.mcap"),
        (vec![file.to_str().unwrap(), "--topic", "/nope"], 1, "no messages on topic /nope"),
        (vec![file.to_str().unwrap(), "--topic", "/odom"], 1, "carries nav_msgs/msg/Odometry"),
        (vec![file.to_str().unwrap(), "--signal", "w"], 2, "--signal"),
    ] {
        let mut all = vec!["analyze"];
        all.extend(args.iter());
        let out = lqri(&all);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(code), "{args:?}: {err}");
        assert!(err.contains(needle) && !err.contains("panicked"), "{args:?}: {err}");
    }
}

#[test]
fn experiment_faults_json_contract_and_csv_files() {
    let dir = tmp("faults");
    let v = ok_json(&lqri(&[
        "experiment",
        "faults",
        "--runs",
        "26",
        "--seed",
        "3",
        "--json",
        "--out",
        dir.to_str().unwrap(),
    ]));
    assert_eq!(v["violations_total"], 0);
    let runs = v["runs"].as_array().unwrap();
    assert_eq!(runs.len(), 26);
    for run in runs {
        for key in ["id", "seed", "vehicle", "mode", "faults", "reached", "final_state", "violations"] {
            assert!(!run[key].is_null(), "{key} in {run}");
        }
        assert!(run.get("max_stop_delay_s").is_some());
        assert!(["track", "limit"].contains(&run["mode"].as_str().unwrap()));
        assert!(run["faults"][0]["kind"].is_string() && run["faults"][0]["t_s"].is_number());
    }
    let csv = std::fs::read_to_string(dir.join("run-0002.csv")).unwrap();
    let mut lines = csv.lines();
    assert_eq!(lines.next(), Some("t_s,cmd_speed_mps,v_max_mps,speed_limit_mps,state,speed_mps"));
    assert!(lines.count() > 100);
    let out = lqri(&["experiment", "faults", "--runs", "0"]);
    assert_eq!(out.status.code(), Some(2), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--runs"));
}

#[test]
fn seeds_that_would_pass_the_largest_seed_are_refused() {
    // It used to run no seed at all and exit 0 ("over 0 seeds").
    let out = lqri(&["experiment", "concrete", "--seed", "18446744073709551615", "--seeds", "2"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("give a smaller --seed"));
}

#[test]
fn no_command_writes_over_its_inputs_or_outside_its_output_folder() {
    let dir = tmp("overwrite");
    let scenario = dir.join("s.toml");
    let text = String::from_utf8(lqri(&["simulate", "--print-scenario"]).stdout).unwrap();
    std::fs::write(&scenario, &text).unwrap();
    let out = dir.join("o");
    let s = scenario.to_str().unwrap();
    // --mcap over the scenario it reads.
    let r = lqri(&["simulate", "--scenario", s, "--out", out.to_str().unwrap(), "--mcap", s]);
    assert_eq!(r.status.code(), Some(2), "{}", String::from_utf8_lossy(&r.stderr));
    assert!(String::from_utf8_lossy(&r.stderr).contains("would write over the input"));
    assert_eq!(std::fs::read_to_string(&scenario).unwrap(), text);
    // --plot over the log it analyses.
    let log = dir.join("x.csv");
    std::fs::write(&log, "time,az\n0,9.8\n0.01,9.8\n").unwrap();
    let r = lqri(&["analyze", log.to_str().unwrap(), "--plot", log.to_str().unwrap()]);
    assert_eq!(r.status.code(), Some(2));
    assert_eq!(std::fs::read_to_string(&log).unwrap(), "time,az\n0,9.8\n0.01,9.8\n");
    // terrain fit --out over one of its logs.
    let l = log.to_str().unwrap();
    let r = lqri(&["terrain", "fit", &format!("{l},{l}"), "--out", l, "--vehicle", "husky"]);
    assert_eq!(r.status.code(), Some(2), "{}", String::from_utf8_lossy(&r.stderr));
    // Through a folder the command is about to create, --mcap still may not land on it.
    let r = lqri(&[
        "simulate",
        "--scenario",
        s,
        "--out",
        dir.join("new").to_str().unwrap(),
        "--mcap",
        dir.join("new2/../s.toml").to_str().unwrap(),
    ]);
    assert_eq!(r.status.code(), Some(2), "{}", String::from_utf8_lossy(&r.stderr));
    assert_eq!(std::fs::read_to_string(&scenario).unwrap(), text);
    // --mcap must be an .mcap file, so it cannot land on the run's CSV or figures.
    let r = lqri(&[
        "simulate",
        "--scenario",
        s,
        "--out",
        out.to_str().unwrap(),
        "--mcap",
        out.join("concrete-closed-loop.svg").to_str().unwrap(),
    ]);
    assert_eq!(r.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&r.stderr).contains("give a file named *.mcap"));
    // A scenario named to escape --out writes inside it, under a safe name.
    for (name, stem) in [
        ("../evil", "___evil"),
        ("/tmp/abs", "_tmp_abs"),
        ("", "jackal-concrete-closed-loop"),
        ("run.v1", "run_v1"),
    ] {
        std::fs::write(&scenario, text.replacen("name = \"\"", &format!("name = {name:?}"), 1)).unwrap();
        let sub = dir.join(format!("n{}", stem));
        let r = lqri(&["simulate", "--scenario", s, "--out", sub.to_str().unwrap()]);
        assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
        assert!(sub.join(format!("{stem}.csv")).is_file(), "{name:?}");
        assert!(!dir.join("evil.csv").exists());
    }
    // Nothing half-written is left behind.
    let leftovers: Vec<_> =
        walk(&dir).into_iter().filter(|p| p.to_string_lossy().contains(".partial-")).collect();
    assert!(leftovers.is_empty(), "{leftovers:?}");
}

fn walk(dir: &std::path::Path) -> Vec<PathBuf> {
    let mut out = vec![];
    for e in std::fs::read_dir(dir).unwrap().flatten() {
        let p = e.path();
        if p.is_dir() {
            out.extend(walk(&p));
        } else {
            out.push(p);
        }
    }
    out
}
