//! `lqri analyze`: its JSON and table, malformed and odd inputs, settings, bags.

use lqri_testing::assert_close;
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::Command;

use super::*;

#[test]
fn analyze_json_contract() {
    let v = stdout_json(&lqri(&["analyze", s(&fixture()), "--json"]));
    assert_close!(v["fs_hz"].as_f64().unwrap(), 100.0, 1e-9);
    assert_eq!(v["window_samples"], 100);
    assert_eq!(v["rejected_samples"], 0);
    let w = v["windows"].as_array().unwrap();
    assert_eq!(w.len(), 12);
    assert_eq!(w[0]["t_start_s"], 10.0);
    // numpy (fixtures/borealtc/expected_az.json), first window.
    assert_close!(w[0]["r"].as_f64().unwrap(), 0.004012776251283702, 1e-12);
    let v = stdout_json(&lqri(&[
        "analyze",
        s(&fixture()),
        "--signal",
        "ax,ay,az",
        "--weights",
        "0.2,0.3,0.5",
        "--f-threshold-hz",
        "10",
        "--json",
    ]));
    assert_eq!(v["windows"].as_array().unwrap().len(), 12);
    let v = stdout_json(&lqri(&[
        "analyze",
        s(&fixture()),
        "--fs",
        "50",
        "--window-s",
        "2",
        "--remove-mean",
        "--json",
    ]));
    assert_eq!(v["window_samples"], 100);
    assert_eq!(v["fs_hz"], 50.0);
}

#[test]
fn analyze_table_has_summary() {
    let out = lqri(&["analyze", s(&fixture())]);
    assert!(out.status.success());
    let text = String::from_utf8_lossy(&out.stdout);
    // The median of the numpy oracle's ratios for this file (scripts/ratio_oracle.py, saved
    // beside the fixture), taken here by sorting: an independent reference for the summary.
    let oracle: Value =
        serde_json::from_slice(&std::fs::read(fixture().with_file_name("expected_az.json")).unwrap())
            .unwrap();
    let mut r: Vec<f64> =
        oracle["windows"].as_array().unwrap().iter().map(|w| w["r"].as_f64().unwrap()).collect();
    r.sort_by(f64::total_cmp);
    let median = 0.5 * (r[r.len() / 2 - 1] + r[r.len() / 2]);
    assert_eq!(r.len(), 12);
    assert!(text.contains(&format!("12 windows: median r {median:.6}")), "{median} in {text}");
}

#[test]
fn analyze_malformed_inputs_are_data_errors() {
    let cases: Vec<(PathBuf, &str)> = vec![
        (temp("empty.csv", b""), "empty file"),
        (temp("header.csv", b"time,az\n"), "no data rows"),
        (temp("nocol.csv", b"time,ax\n0,1\n"), "no column `az`"),
        (temp("text.csv", b"time,az\n0,9.8\n0.01,nine\n"), "line 3, column `az`: `nine` is not a number"),
        (temp("ragged.csv", b"time,az\n0,9.8\n0.01,9.8,1\n"), "line 3: expected 2 fields"),
        (
            temp(
                "binary.csv",
                &(0..3000u32).map(|i| (i.wrapping_mul(2654435761) >> 7) as u8).collect::<Vec<_>>(),
            ),
            "binary.csv",
        ),
        (temp("latin1.csv", b"time,az\n0,9.8\n0.01,9\xe9\n"), "line 3"),
        (temp("stuck.csv", b"time,az\n1,9.8\n1,9.8\n"), "sampling rate"),
        (PathBuf::from("/nonexistent/imu.csv"), "imu.csv"),
    ];
    for (path, needle) in cases {
        let (code, err) = failure(&["analyze", s(&path)]);
        assert_eq!(code, 1, "{}: {err}", path.display());
        assert!(err.contains(needle), "{}: {err}", path.display());
        assert!(err.contains(path.file_name().unwrap().to_str().unwrap()), "names the file: {err}");
        assert_eq!(err.trim_end().lines().count(), 1, "one line: {err}");
    }
}

#[test]
fn analyze_bad_settings_are_usage_errors() {
    let f = fixture();
    for (args, field) in [
        (vec!["--f-threshold-hz", "60"], "--f-threshold-hz"),
        (vec!["--f-threshold-hz", "-1"], "--f-threshold-hz"),
        (vec!["--fs", "0"], "--fs"),
        (vec!["--window-s", "0.01"], "--window-s"),
        (vec!["--signal", "ax,az", "--weights", "1"], "--weights"),
        (vec!["--signal", "ax,az", "--weights", "0.5,0.6"], "--weights"),
        (vec!["--signal", "az,"], "--signal"),
    ] {
        let mut all = vec!["analyze", s(&f)];
        all.extend(args.iter());
        let (code, err) = failure(&all);
        assert_eq!(code, 2, "{args:?}: {err}");
        assert!(err.contains(field), "{args:?}: {err}");
    }
}

#[test]
fn analyze_counts_non_finite_samples() {
    let mut text = String::from("time,az\n");
    for i in 0..300 {
        let az = if i == 150 { "NaN".to_owned() } else { format!("{}", 9.81 + (i as f64 * 2.0).sin()) };
        text += &format!("{},{az}\n", i as f64 / 100.0);
    }
    let v = stdout_json(&lqri(&["analyze", s(&temp("nan.csv", text.as_bytes())), "--json"]));
    assert_eq!(v["rejected_samples"], 1);
    assert_eq!(v["discarded_windows"], 1);
    assert_eq!(v["windows"].as_array().unwrap().len(), 2);
}

#[test]
fn analyze_huge_file() {
    // 400 000 rows (about 9 MB) in one pass.
    let mut text = String::with_capacity(10_000_000);
    text.push_str("time,az\n");
    for i in 0..400_000u32 {
        text += &format!("{:.2},{:.6}\n", f64::from(i) / 100.0, 9.81 + (f64::from(i) * 0.9).sin());
    }
    let v = stdout_json(&lqri(&["analyze", s(&temp("huge.csv", text.as_bytes())), "--json"]));
    assert_eq!(v["windows"].as_array().unwrap().len(), 4000);
}

#[test]
fn analyze_with_wheel_speeds_and_plot() {
    let wheels = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../logs/tests/fixtures/borealtc/sandy_loam_pro_06_excerpt.csv");
    let plot = std::env::temp_dir().join(format!("lqri-plot-{}.png", std::process::id()));
    let v =
        stdout_json(&lqri(&["analyze", s(&fixture()), "--wheels", s(&wheels), "--plot", s(&plot), "--json"]));
    let w = v["windows"].as_array().unwrap();
    assert_eq!(w.len(), 12);
    for win in w {
        let speed = win["speed_mps"].as_f64().unwrap();
        assert!((0.5..0.6).contains(&speed), "{speed}");
    }
    assert_eq!(&std::fs::read(&plot).unwrap()[1..4], b"PNG");
    // With a_w measured, the figure is of a_w, in m/s².
    let svg = std::env::temp_dir().join(format!("lqri-plot-aw-{}.svg", std::process::id()));
    lqri(&["analyze", s(&fixture()), "--measure", "iso2631", "--wheels", s(&wheels), "--plot", s(&svg)]);
    let drawn = std::fs::read_to_string(&svg).unwrap();
    assert!(
        drawn.contains("a_w of 12 windows") && drawn.contains("m/s²"),
        "{}",
        &drawn[..400.min(drawn.len())]
    );
    let (code, err) = failure(&["analyze", s(&fixture()), "--wheels", s(&fixture())]);
    assert_eq!(code, 1);
    assert!(err.contains("no column `velL`"), "{err}");
    assert_eq!(v["speed"]["rejected"], 0);
    assert_eq!(v["speed"]["out_of_order"], 0);
    // The wheel file with two rows swapped and one speed made NaN: counted, and the windows'
    // speeds are those of the sorted file without that row.
    let text = std::fs::read_to_string(&wheels).unwrap();
    let mut lines: Vec<&str> = text.lines().collect();
    lines.swap(10, 11);
    let nan_row = lines[20].rsplit_once(',').map(|(head, _)| format!("{head},nan")).unwrap();
    lines[20] = &nan_row;
    let hostile = temp("pro_hostile.csv", (lines.join("\n") + "\n").as_bytes());
    let h = stdout_json(&lqri(&["analyze", s(&fixture()), "--wheels", s(&hostile), "--json"]));
    assert_eq!((h["speed"]["rejected"].as_u64(), h["speed"]["out_of_order"].as_u64()), (Some(1), Some(1)));
    assert_eq!(h["speed"]["samples"].as_u64().unwrap() + 1, v["speed"]["samples"].as_u64().unwrap());
    let table = lqri(&["analyze", s(&fixture()), "--wheels", s(&hostile)]);
    assert!(String::from_utf8_lossy(&table.stdout).contains("1 rejected (non-finite); 1 out of order"));
}

#[test]
fn a_window_that_does_not_fit_a_given_rate_is_refused_naming_where_it_came_from() {
    // 100.5 samples per 1 s window: a rate the user gives is exact, so nothing is rounded.
    let f = fixture();
    let (code, err) = failure(&["analyze", s(&f), "--fs", "100.5"]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("ratio.window_s (the default; --window-s sets it) = 1 "), "{err}");
    assert!(err.contains("f_s·Δt_win = 100.5"), "{err}");
    let (code, err) = failure(&["analyze", s(&f), "--fs", "100.5", "--window-s", "1"]);
    assert_eq!(code, 2, "{err}");
    assert!(err.starts_with("lqri: --window-s = 1 "), "{err}");
    // A window too short at the measured rate is echoed as asked, not as snapped to that rate.
    let (code, err) = failure(&["analyze", s(&f), "--window-s", "0.01"]);
    assert_eq!(code, 2, "{err}");
    assert!(err.starts_with("lqri: --window-s = 0.01 is out of range"), "{err}");
    // A measured rate too low for any IMU says the stamps' unit, the log's fault.
    let mut slow = String::from("time,az\n");
    for i in 0..40 {
        slow.push_str(&format!("{},{}\n", f64::from(i) * 2.0, 9.8 + f64::from(i % 3)));
    }
    let log = temp("slow.csv", slow.as_bytes());
    let (code, err) = failure(&["analyze", s(&log)]);
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("a rate of 0.5 Hz, under the 4 Hz of any IMU log"), "{err}");
}

#[test]
fn a_log_on_a_pipe_is_read_once_whole() {
    // The file was opened three times (two sniffs, then the read): a pipe lost its first 24
    // bytes, and an MCAP file on a pipe was taken for CSV.
    use std::io::Write;
    use std::process::Stdio;
    let piped = |bytes: Vec<u8>| {
        let mut child = Command::new(env!("CARGO_BIN_EXE_lqri"))
            .args(["analyze", "/dev/stdin", "--json"])
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        let mut stdin = child.stdin.take().unwrap();
        let writer = std::thread::spawn(move || {
            let _ = stdin.write_all(&bytes);
        });
        let out = child.wait_with_output().unwrap();
        writer.join().unwrap();
        out
    };
    let from_file = stdout_json(&lqri(&["analyze", s(&fixture()), "--json"]));
    let from_pipe = stdout_json(&piped(std::fs::read(fixture()).unwrap()));
    assert_eq!(from_pipe["windows"], from_file["windows"]);
    let dir = std::env::temp_dir().join(format!("lqri-cli-pipe-{}", std::process::id()));
    let mcap = dir.join("run.mcap");
    let out = lqri(&["simulate", "--out", s(&dir), "--mcap", s(&mcap)]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let from_file = stdout_json(&lqri(&["analyze", s(&mcap), "--json"]));
    let from_pipe = stdout_json(&piped(std::fs::read(&mcap).unwrap()));
    assert_eq!(from_pipe["windows"], from_file["windows"]);
}

#[test]
fn analyze_reads_a_rosbag2_folder_as_tune_does() {
    // One MCAP file of a simulated run, alone and as the one storage file of a bag: the same
    // windows.
    let dir = std::env::temp_dir().join(format!("lqri-cli-bag-{}", std::process::id()));
    let bag = dir.join("bag");
    std::fs::create_dir_all(&bag).unwrap();
    let mcap = bag.join("bag_0.mcap");
    let out = lqri(&[
        "experiment",
        "concrete",
        "--out",
        dir.join("out").to_str().unwrap(),
        "--mcap",
        mcap.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let meta = "rosbag2_bagfile_information:\n  version: 5\n  storage_identifier: mcap\n  relative_file_paths:\n    - bag_0.mcap\n";
    std::fs::write(bag.join("metadata.yaml"), meta).unwrap();
    let analysed = |path: &Path| stdout_json(&lqri(&["analyze", path.to_str().unwrap(), "--json"]));
    let (file, folder) = (analysed(&mcap), analysed(&bag));
    assert!(file["windows"].as_array().unwrap().len() > 10, "{file}");
    assert_eq!(file, folder);
    // --time-column is for CSV logs, a bag's too.
    let (code, err) = failure(&["analyze", bag.to_str().unwrap(), "--time-column", "t"]);
    assert_eq!(code, 2);
    assert!(err.contains("--time-column applies to CSV logs"), "{err}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn analyze_iso2631_adds_each_windows_aw_beside_its_r() {
    let f = fixture();
    let v = stdout_json(&lqri(&["analyze", s(&f), "--measure", "iso2631", "--json"]));
    let windows = v["windows"].as_array().unwrap();
    assert_eq!(windows.len(), 12);
    let aw: Vec<f64> = windows.iter().map(|w| w["aw_mps2"].as_f64().unwrap()).collect();
    assert!(windows.iter().all(|w| w["r"].as_f64().is_some()));
    // Sandy loam at 0.55 m/s on a chassis IMU: about 1–2 m/s² (SPEC §13: 0.5–2.0 at 0.4–0.8 m/s).
    assert!(aw.iter().all(|a| (0.3..4.0).contains(a)), "{aw:?}");
    let rms = (aw.iter().map(|a| a * a).sum::<f64>() / aw.len() as f64).sqrt();
    assert_close!(v["comfort"]["aw_mps2"].as_f64().unwrap(), rms, 1e-12);
    assert_eq!(v["comfort"]["weighting"], "Wk");
    assert_close!(
        v["comfort"]["aw_max_window_mps2"].as_f64().unwrap(),
        aw.iter().copied().fold(0.0, f64::max),
        1e-15
    );
    // The exposure over the windows' weighted signals (scipy checks the values in CI).
    let c = &v["comfort"];
    let (vdv, mtvv, peak, crest) = (
        c["vdv_ms175"].as_f64().unwrap(),
        c["mtvv_mps2"].as_f64().unwrap(),
        c["peak_mps2"].as_f64().unwrap(),
        c["crest_factor"].as_f64().unwrap(),
    );
    // A dose grows with the fourth root of time: 12 s at about 1.5 m/s² r.m.s.
    assert!(vdv > rms * 12f64.powf(0.25) && vdv < peak * 12f64.powf(0.25), "VDV {vdv}");
    assert!(
        mtvv >= v["comfort"]["aw_max_window_mps2"].as_f64().unwrap() * 0.99 && mtvv <= peak,
        "MTVV {mtvv}"
    );
    assert_close!(crest, peak / rms, 1e-9);
    // The default measure is r alone.
    let plain = stdout_json(&lqri(&["analyze", s(&f), "--json"]));
    assert!(plain["windows"][0].get("aw_mps2").is_none() && plain.get("comfort").is_none());
    // Another axis is weighted as asked, with a warning that Wk is the vertical weighting.
    let out = lqri(&["analyze", s(&f), "--measure", "iso2631", "--signal", "ax"]);
    assert!(out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("weighting for the vertical axis"));
    // Wk weights one axis, the vertical.
    let (code, err) = failure(&["analyze", s(&f), "--measure", "iso2631", "--signal", "ax,az"]);
    assert_eq!(code, 2);
    assert!(err.contains("--measure iso2631 weights one signal"), "{err}");
}

#[test]
fn analyze_iso2631_warns_of_a_slow_logs_band_and_of_a_taper_it_does_not_use() {
    // 3 s at 60 Hz: Wk's band above 30 Hz is out of sight (or folded below it).
    let mut text = String::from("time,az\n");
    for i in 0..180u32 {
        let t = f64::from(i) / 60.0;
        text += &format!("{t},{}\n", 9.81 + 0.5 * (std::f64::consts::TAU * 4.0 * t).sin());
    }
    let log = temp("slow60.csv", text.as_bytes());
    let out = lqri(&["analyze", s(&log), "--measure", "iso2631", "--window", "hann"]);
    assert!(out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("on a log at 60.0 Hz") && err.contains("may read high"), "{err}");
    assert!(err.contains("--window hann tapers r's windows only"), "{err}");
    // The ratio alone needs neither warning.
    let out = lqri(&["analyze", s(&log)]);
    assert!(out.status.success() && out.stderr.is_empty(), "{}", String::from_utf8_lossy(&out.stderr));
}
