//! What a newcomer tripped on: a flag that would be ignored, a format error called a range
//! error, a default that differed between commands, outputs named after a template.
// A test file: clippy.toml lets tests unwrap and index, and this marks its helpers as tests
// too (clippy counts only `#[test]` functions and `cfg(test)` items: rust-clippy#13981).
#![cfg(test)]

use std::process::{Command, Output};

fn lqri(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_lqri")).args(args).output().expect("runs lqri")
}

fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

#[test]
fn a_goal_in_limit_mode_and_a_goal_of_one_number_are_usage_errors_that_say_so() {
    let out = lqri(&["node", "--mode", "limit", "--goal", "3,0", "--print-config"]);
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    assert!(stderr(&out).contains("--goal is for track mode"), "{}", stderr(&out));
    let out = lqri(&["node", "--goal", "5", "--print-config"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(stderr(&out).contains("give two numbers, X,Y in metres"), "{}", stderr(&out));
    assert!(!stderr(&out).contains("out of range"), "{}", stderr(&out));
}

#[test]
fn gain_takes_a_vehicles_track_width_and_says_which_in_its_help() {
    let width = |args: &[&str]| {
        let out = lqri(&[&["gain", "--theta", "0", "--json"][..], args].concat());
        assert!(out.status.success(), "{}", stderr(&out));
        let text = String::from_utf8_lossy(&lqri(&[&["gain", "--theta", "0"][..], args].concat()).stdout)
            .into_owned();
        text.lines().next().unwrap().to_owned()
    };
    assert!(width(&[]).contains("w = 0.4 m"));
    assert!(width(&["--vehicle", "jackal"]).contains("w = 0.563385 m"));
    assert!(width(&["--vehicle", "husky"]).contains("w = 0.555 m"));
    let help = String::from_utf8_lossy(&lqri(&["gain", "--help"]).stdout).into_owned();
    assert!(help.contains("0.5634 m") && help.contains("lqri node"), "{help}");
    let out = lqri(&["gain", "--theta", "0", "--vehicle", "jackal", "--track-width", "0.5"]);
    assert_eq!(out.status.code(), Some(2));
}

#[test]
fn the_node_takes_its_control_period_from_its_tick() {
    let out = lqri(&["node", "--print-config", "--ros-args", "-p", "ros.tick_hz:=50"]);
    assert!(out.status.success(), "{}", stderr(&out));
    let text = String::from_utf8_lossy(&out.stdout).into_owned();
    assert!(text.contains("tick_hz = 50.0") && text.contains("dt_s = 0.02"), "{text}");
}

#[test]
fn figure_titles_give_speeds_in_three_decimals() {
    // The oracle's run title printed `open loop at V0 = 0.5288138911402885 m/s`.
    let dir = std::env::temp_dir().join(format!("lqri-newcomer-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let out = lqri(&["experiment", "paper", "--out", dir.to_str().unwrap()]);
    assert!(out.status.success(), "{}", stderr(&out));
    let svg = std::fs::read_to_string(dir.join("grass-oracle.svg")).unwrap();
    let at = svg.find("open loop at V0 = ").expect("the title");
    let speed: String = svg[at + 18..].chars().take_while(|c| c.is_ascii_digit() || *c == '.').collect();
    assert!(speed.len() <= 5 && speed.parse::<f64>().is_ok(), "{speed}");
    // The figures the docs show are the ones the command draws, byte for byte: a stale one
    // (its title and legend older than the command's) is named here.
    let docs = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs/figures");
    for entry in std::fs::read_dir(&docs).unwrap().flatten() {
        let name = entry.file_name();
        let drawn = std::fs::read(dir.join(&name)).unwrap_or_default();
        assert!(
            drawn == std::fs::read(entry.path()).unwrap(),
            "docs/figures/{} is not what `lqri experiment paper` draws now: copy it from the command's output",
            name.to_string_lossy()
        );
    }
}

#[test]
fn tune_leaves_out_a_log_with_no_steady_window_and_says_so() {
    let fixtures = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../logs/tests/fixtures/borealtc");
    let imu = fixtures.join("sandy_loam_imu_06_excerpt.csv");
    let pro = fixtures.join("sandy_loam_pro_06_excerpt.csv");
    // The same IMU with wheels that stand still: not one steady window.
    let dir = std::env::temp_dir().join(format!("lqri-newcomer-tune-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let standing = dir.join("standing_pro.csv");
    let text = std::fs::read_to_string(&pro).unwrap();
    let mut lines = text.lines();
    let mut out = format!("{}\n", lines.next().unwrap());
    // 100 s later, both files: another recording (one file in two runs, or a copy of it at the
    // same stamps, would count its windows twice, and is refused).
    let later = |t: &str| t.parse::<f64>().unwrap() + 100.0;
    for line in lines {
        let t = line.split(',').next().unwrap();
        out += &format!("{},0,0,0,0\n", later(t));
    }
    std::fs::write(&standing, out).unwrap();
    let good = format!("{},{}", imu.display(), pro.display());
    let imu_copy = dir.join("standing_imu.csv");
    let text = std::fs::read_to_string(&imu).unwrap();
    let mut lines = text.lines();
    let mut out = format!("{}\n", lines.next().unwrap());
    for line in lines {
        let (t, rest) = line.split_once(',').unwrap();
        out += &format!("{},{rest}\n", later(t));
    }
    std::fs::write(&imu_copy, out).unwrap();
    let copy = dir.join("copy_imu.csv");
    std::fs::copy(&imu, &copy).unwrap();
    let copy_pro = dir.join("copy_pro.csv");
    std::fs::copy(&pro, &copy_pro).unwrap();
    let twice = format!("{},{}", copy.display(), copy_pro.display());
    let run = lqri(&["tune", "--vehicle", "husky", "--target-speed-mps", "0.3", &good, &twice]);
    assert_eq!(run.status.code(), Some(2), "{}", stderr(&run));
    assert!(stderr(&run).contains("hold one IMU recording"), "{}", stderr(&run));
    let bad = format!("{},{}", imu_copy.display(), standing.display());
    let run = lqri(&["tune", "--vehicle", "husky", "--target-speed-mps", "0.3", &good, &bad]);
    assert!(run.status.success(), "{}", stderr(&run));
    assert!(
        stderr(&run).contains("standing_pro.csv: no straight, steady window")
            && stderr(&run).contains("left out"),
        "{}",
        stderr(&run)
    );
    // Refused only when no log has one.
    let run = lqri(&["tune", "--vehicle", "husky", "--target-speed-mps", "0.3", &bad]);
    assert_eq!(run.status.code(), Some(1), "{}", stderr(&run));
}
