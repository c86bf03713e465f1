//! The `lqri` command end to end: output contracts, exit codes, and one clear sentence for
//! every malformed input (never a panic).
// A test file: clippy.toml lets tests unwrap and index, and this marks its helpers as tests
// too (clippy counts only `#[test]` functions and `cfg(test)` items: rust-clippy#13981).
#![cfg(test)]

use lqri_testing::assert_close;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use serde_json::Value;

fn lqri(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_lqri")).args(args).output().expect("runs lqri")
}

fn stdout_json(out: &Output) -> Value {
    assert!(out.status.success(), "failed: {}", String::from_utf8_lossy(&out.stderr));
    serde_json::from_slice(&out.stdout).expect("one JSON object")
}

/// Exit code and stderr of a run that must fail cleanly.
fn failure(args: &[&str]) -> (i32, String) {
    let out = lqri(args);
    let err = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(!err.contains("panicked"), "panic: {err}");
    assert!(out.stdout.is_empty(), "stdout on failure: {}", String::from_utf8_lossy(&out.stdout));
    (out.status.code().expect("exit code"), err)
}

fn fixture() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../logs/tests/fixtures/borealtc/sandy_loam_imu_06_excerpt.csv")
}

fn temp(name: &str, contents: &[u8]) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("lqri-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join(name);
    std::fs::write(&p, contents).unwrap();
    p
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

mod analyze;
mod analyze_aw;
#[path = "../shared/contract.rs"]
mod contract;
mod replay;

#[test]
fn gain_json_matches_spec_reference() {
    let v = stdout_json(&lqri(&["gain", "--theta", "0.3", "--json"]));
    assert_eq!(v["theta"], 0.3);
    let k = v["K"].as_array().unwrap();
    let want = [[1.003073801, 0.310287088, -0.423014311], [1.003073801, 0.310287088, 0.423014311]];
    for (row, want_row) in k.iter().zip(want) {
        for (x, w) in row.as_array().unwrap().iter().zip(want_row) {
            assert_close!(x.as_f64().unwrap(), w, 1e-9);
        }
    }
    assert_eq!(v["Ad"][2][2], 1.0);
    assert_close!(v["Bd"][0][0].as_f64().unwrap(), 0.00477668, 1e-8);
    assert_eq!(v["Bd"][2][0], -0.025);
    // Negative headings need no `=`.
    let v = stdout_json(&lqri(&[
        "gain",
        "--theta",
        "-2.0",
        "--json",
        "--horizon",
        "80",
        "--q",
        "1,2,3",
        "--r",
        "2,2",
    ]));
    assert_eq!(v["K"].as_array().unwrap().len(), 2);
}

#[test]
fn gain_rejects_bad_flags_naming_them() {
    for (args, field) in [
        (&["gain", "--theta", "nan"][..], "--theta"),
        (&["gain", "--theta", "0", "--q", "1,2"], "--q"),
        (&["gain", "--theta", "0", "--q", "1,x,3"], "--q"),
        (&["gain", "--theta", "0", "--q", "1,-2,3"], "--q"),
        (&["gain", "--theta", "0", "--r", "1,0"], "--r"),
        (&["gain", "--theta", "0", "--horizon", "0"], "--horizon"),
        (&["gain", "--theta", "0", "--dt", "-1"], "--dt"),
        (&["gain", "--theta", "0", "--track-width", "0"], "--track-width"),
    ] {
        let (code, err) = failure(args);
        assert_eq!(code, 2, "{args:?}: {err}");
        assert!(err.starts_with(&format!("lqri: {field}")), "{args:?}: {err}");
        assert_eq!(err.trim_end().lines().count(), 1, "one line: {err}");
    }
    assert_eq!(failure(&["gain"]).0, 2);
    assert_eq!(failure(&["gain", "--theta"]).0, 2);
    assert_eq!(failure(&[]).0, 2);
}

#[test]
fn config_round_trip_and_errors() {
    let out = lqri(&["config", "--print-default"]);
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(text.contains("ki = 4.0") && text.contains("# "), "{text}");
    let path = temp("default.toml", text.as_bytes());
    let again = lqri(&["config", "--config", s(&path)]);
    assert_eq!(String::from_utf8(again.stdout).unwrap(), text);

    let (code, err) =
        failure(&["config", "--config", s(&temp("unknown.toml", b"[regulator]\nki = 2.0\nkj = 1.0\n"))]);
    assert_eq!(code, 2);
    assert!(err.contains("unknown.toml line 3") && err.contains("unknown field `kj`"), "{err}");
    assert_eq!(err.trim_end().lines().count(), 1, "{err}");
    let (code, err) =
        failure(&["config", "--config", s(&temp("range.toml", b"[ratio]\nf_threshold_hz = 40.0\n"))]);
    assert_eq!(code, 2);
    assert!(
        err.contains("ratio.f_threshold_hz = 40 is out of range: allowed (0, f_s/2) = (0, 30) Hz"),
        "{err}"
    );
    let (code, err) =
        failure(&["config", "--config", s(&temp("type.toml", b"[lqr]\nhorizon = \"fifty\"\n"))]);
    assert_eq!(code, 2);
    assert!(err.contains("type.toml line 2"), "{err}");
    let (code, _) =
        failure(&["gain", "--theta", "0", "--config", s(&temp("garbage.toml", &[0xff, 0xfe, 0x00, 0x41]))]);
    assert_eq!(code, 2);
    assert_eq!(failure(&["config"]).0, 2);
}

#[test]
fn config_with_a_w_warns_of_a_slow_imu_and_of_the_ratios_set_point_and_slope_left_in_place() {
    let toml = b"[ratio]\nmeasure = \"iso2631\"\nfs_hz = 60.0\n";
    let out = lqri(&["config", "--config", s(&temp("aw60.toml", toml))]);
    assert!(out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("leaves out 30-100 Hz") && err.contains("may read high"), "{err}");
    assert!(err.contains("regulator.r0 = 0.1 is the ratio's default"), "{err}");
    // r's slope left in place too: a_w grows about half as fast, or slower.
    assert!(
        err.contains("regulator.slope = 2 is the ratio's default") && err.contains("0.8 is what it"),
        "{err}"
    );
    let toml = b"[ratio]\nmeasure = \"iso2631\"\nfs_hz = 200.0\n[regulator]\nr0 = 0.5\nslope = 0.8\n";
    let out = lqri(&["config", "--config", s(&temp("aw200.toml", toml))]);
    assert!(out.status.success() && out.stderr.is_empty(), "{}", String::from_utf8_lossy(&out.stderr));
}

#[test]
fn config_sets_gain_defaults() {
    let path = temp("wide.toml", b"[vehicle]\ntrack_width_m = 0.555\n");
    let v = stdout_json(&lqri(&["gain", "--theta", "0", "--config", s(&path), "--json"]));
    assert_close!(v["Bd"][2][1].as_f64().unwrap(), 0.01 / 0.555, 1e-15);
}

#[test]
fn bench_allocations_do_not_grow_with_ticks() {
    for ticks in ["1000", "5000"] {
        let v = stdout_json(&lqri(&["bench", "--ticks", ticks, "--json"]));
        // Counted only in a build with the counting allocator (README, Benchmark); the core's
        // own test counts the ticks' allocations in every build.
        if cfg!(feature = "count-allocations") {
            assert_eq!(v["allocations_during_run"], 0, "{v}");
        } else {
            assert!(v["allocations_during_run"].is_null(), "{v}");
        }
        for key in ["tick_ns", "window_ns", "gain_us"] {
            assert!(v[key].as_f64().unwrap() > 0.0, "{key}: {v}");
        }
    }
    // Too few for a median (--ticks 1 printed NaN), or so many that the timings kept would
    // not fit in memory (--ticks 1e12 aborted on an 80 GB allocation): refused, exit 2.
    for ticks in ["0", "1", "999", "100000001", "1000000000000"] {
        let (code, err) = failure(&["bench", "--ticks", ticks]);
        assert_eq!(code, 2, "{ticks}: {err}");
        assert!(err.contains("--ticks") && err.contains("1000 to 100000000"), "{err}");
    }
}

#[test]
fn an_oversized_configuration_is_refused_before_it_is_parsed() {
    // 3.2 million tables in 50 MB took 20 s and 4 GB to reject; now its size alone refuses it.
    let dir = std::env::temp_dir().join(format!("lqri-cli-big-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("big.toml");
    std::fs::write(&path, "[a]\n".repeat(1_500_000)).unwrap();
    for args in [
        vec!["config", "--config", path.to_str().unwrap()],
        vec!["simulate", "--scenario", path.to_str().unwrap(), "--out", dir.to_str().unwrap()],
    ] {
        let (code, err) = failure(&args);
        assert_eq!(code, 2, "{err}");
        assert!(err.contains("too large for a configuration file"), "{err}");
    }
}

#[test]
fn closed_stdout_is_not_a_panic() {
    // `lqri analyze big.csv | head -1`: the reader goes away before the output is written.
    let mut child = Command::new(env!("CARGO_BIN_EXE_lqri"))
        .args(["analyze", s(&fixture())])
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take());
    let out = child.wait_with_output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(out.stderr.is_empty(), "{}", String::from_utf8_lossy(&out.stderr));
}

#[test]
fn a_flag_that_would_be_ignored_is_refused() {
    // MCAP-only flags on a CSV log, and a CSV flag on an MCAP log, were silently ignored.
    for flag in [["--topic", "/imu"], ["--time", "log"]] {
        let (code, err) = failure(&["analyze", s(&fixture()), flag[0], flag[1]]);
        assert_eq!(code, 2, "{err}");
        assert!(err.contains(&format!("{} applies to MCAP logs", flag[0])), "{err}");
    }
    let (code, err) = failure(&["experiment", "concrete", "--runs", "5"]);
    assert_eq!(code, 2);
    assert!(err.contains("--runs is for experiment faults"), "{err}");
    // A track width the controller would refuse is a range error, not a failed Riccati step.
    let (code, err) = failure(&["gain", "--theta", "0", "--track-width", "1e-300"]);
    assert_eq!(code, 2);
    assert!(err.contains("--track-width = 1e-300 is out of range: allowed [0.05, 20] m"), "{err}");
}

#[test]
fn inputs_people_have_are_recognised_and_bad_flags_say_what_was_expected() {
    let dir = std::env::temp_dir().join(format!("lqri-cli-formats-{}", std::process::id()));
    let bag = dir.join("bag");
    std::fs::create_dir_all(&bag).unwrap();
    std::fs::write(bag.join("metadata.yaml"), "rosbag2_bagfile_information:\n").unwrap();
    std::fs::write(bag.join("bag_0.db3"), b"SQLite format 3\0rest of the database").unwrap();
    // A rosbag2 folder is read as a bag (this one's metadata names no storage); its SQLite
    // file alone is said what it is and what to do, not parsed.
    let (code, err) = failure(&["analyze", bag.to_str().unwrap()]);
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("metadata.yaml") && err.contains("storage_identifier"), "{err}");
    let (code, err) = failure(&["analyze", bag.join("bag_0.db3").to_str().unwrap()]);
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("convert it to MCAP first"), "{err}");
    // A figure format that is not written.
    let log = dir.join("x.csv");
    std::fs::write(&log, "time,az\n0,9.8\n0.01,9.8\n").unwrap();
    let (code, err) =
        failure(&["analyze", log.to_str().unwrap(), "--plot", dir.join("x.jpg").to_str().unwrap()]);
    assert_eq!(code, 2);
    assert!(err.contains("give a .svg or .png file"), "{err}");
    // Text where numbers belong says what was expected; a negative list needs no `=`.
    let (code, err) = failure(&["node", "--goal", "abc"]);
    assert_eq!(code, 2);
    assert!(err.contains("expected comma-separated finite numbers"), "{err}");
    let (code, err) = failure(&["gain", "--theta", "0", "--r", "-1,1"]);
    assert_eq!(code, 2);
    assert!(err.contains("positive definite"), "{err}");
}

#[test]
fn a_partial_vehicle_table_names_its_missing_field() {
    let dir = std::env::temp_dir().join(format!("lqri-cli-vehicle-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("s.toml");
    std::fs::write(
        &path,
        "[vehicle]\ntrack_width_m = 0.4\n\n[[terrain]]\nfrom_m = 0.0\nsurface = \"concrete\"\n",
    )
    .unwrap();
    let (code, err) =
        failure(&["simulate", "--scenario", path.to_str().unwrap(), "--out", dir.to_str().unwrap()]);
    assert_eq!(code, 2);
    assert!(err.contains("vehicle: missing field"), "{err}");
    assert!(!err.contains("did not match any variant"), "{err}");
    // A value of the wrong kind names its field; one TOML cannot read is said where it is.
    for (value, says) in [
        ("\"abc\"", "vehicle.track_width_m: invalid type: string"),
        ("1e400", "line 2, column 17: floating-point number overflowed"),
    ] {
        let text = format!(
            "[vehicle]\ntrack_width_m = {value}\n\n[[terrain]]\nfrom_m = 0.0\nsurface = \"concrete\"\n"
        );
        std::fs::write(&path, text).unwrap();
        let (code, err) =
            failure(&["simulate", "--scenario", path.to_str().unwrap(), "--out", dir.to_str().unwrap()]);
        assert_eq!(code, 2);
        assert!(err.contains(says), "{err}");
    }
}

#[test]
fn a_controller_error_in_a_scenario_is_said_once() {
    let dir = std::env::temp_dir().join(format!("lqri-cli-once-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("s.toml");
    let text = String::from_utf8(lqri(&["simulate", "--print-scenario"]).stdout).unwrap();
    std::fs::write(&path, text.replace("\nki = 4.0", "\nki = -1.0")).unwrap();
    let (code, err) = failure(&["simulate", "--scenario", s(&path), "--out", s(&dir)]);
    assert_eq!(code, 2, "{err}");
    assert_eq!(err.matches("is out of range").count(), 1, "{err}");
    assert!(err.contains("controller.regulator.ki = -1"), "{err}");
}

#[test]
fn output_paths_that_cannot_be_written_are_refused_before_any_work() {
    let dir = std::env::temp_dir().join(format!("lqri-cli-outpaths-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("afile");
    std::fs::write(&file, "x").unwrap();
    let under = file.join("x.mcap");
    let out = dir.join("o");
    for args in [
        vec!["simulate", "--out", s(&out), "--mcap", s(&under)],
        vec!["simulate", "--out", s(&under)],
        vec!["experiment", "concrete", "--out", s(&under)],
    ] {
        let (code, err) = failure(&args);
        assert_eq!(code, 2, "{args:?}: {err}");
        assert!(err.contains("is a file, not a folder"), "{err}");
    }
    assert!(!out.exists(), "nothing was written before the refusal");
    // A folder that cannot be made (here under /proc, which takes no new entries) is refused
    // by the check before any work (its message; the write after the runs words it otherwise):
    // the benchmark had run for minutes before saying so.
    if std::path::Path::new("/proc/self").is_dir() {
        // An MCAP file in a folder that takes no files, likewise (it was tried after the run).
        for args in [
            vec!["simulate", "--out", s(&out), "--mcap", "/proc/lqri-run.mcap"],
            vec!["experiment", "concrete", "--out", s(&out), "--mcap", "/proc/lqri-run.mcap"],
        ] {
            let (code, err) = failure(&args);
            assert_eq!(code, 2, "{args:?}: {err}");
            assert!(err.contains("--mcap /proc/lqri-run.mcap: cannot write there"), "{err}");
            assert!(!out.exists(), "nothing was written before the refusal");
        }
        for name in ["benchmark", "replay", "concrete"] {
            let mut args = vec!["experiment", name, "--out", "/proc/lqri-no-such/out"];
            if name == "benchmark" {
                args.extend(["--vehicle", "husky", "--seeds", "40"]);
            }
            let (code, err) = failure(&args);
            assert_eq!(code, 2, "{args:?}: {err}");
            assert!(err.contains("--out /proc/lqri-no-such/out: cannot create"), "{err}");
        }
    }
    // The check removes only what it made: an empty folder of the user's, reached through a
    // folder that does not exist yet and `..`, is still there after a run refused later on.
    let kept = dir.join("kept");
    std::fs::create_dir_all(&kept).unwrap();
    let through = dir.join("not-yet").join("..").join("kept");
    let (code, _) = failure(&["experiment", "replay", s(&dir.join("no-such-log.csv")), "--out", s(&through)]);
    assert_ne!(code, 0);
    assert!(kept.is_dir() && !dir.join("not-yet").exists(), "the user's folder kept, the made one gone");
    // A link to nothing where the folder should be is named as one ("File exists" had said).
    #[cfg(unix)]
    {
        let link = dir.join("dangling");
        let _ = std::fs::remove_file(&link);
        std::os::unix::fs::symlink(dir.join("gone"), &link).unwrap();
        let (code, err) = failure(&["simulate", "--out", s(&link)]);
        assert_eq!(code, 2, "{err}");
        assert!(err.contains("is a link to") && err.contains("gone, which is not a folder"), "{err}");
    }
    // A wheel file that is an MCAP log is named as one, not parsed as CSV.
    let mcap = dir.join("run.mcap");
    let ok = lqri(&["simulate", "--out", s(&out), "--mcap", s(&mcap)]);
    assert!(ok.status.success(), "{}", String::from_utf8_lossy(&ok.stderr));
    let (code, err) = failure(&["analyze", s(&fixture()), "--wheels", s(&mcap)]);
    assert_eq!(code, 2);
    assert!(err.contains("an MCAP file"), "{err}");
}

#[test]
fn a_usage_error_keeps_its_code_when_stderr_is_full() {
    let Ok(full) = std::fs::OpenOptions::new().write(true).open("/dev/full") else {
        return; // no /dev/full on this system
    };
    let out = Command::new(env!("CARGO_BIN_EXE_lqri")).arg("bogus").stderr(full).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
}
