//! Files built to hurt: outputs aimed inside a bag the command reads, a configuration cut to
//! nothing or replaced by a FIFO, MCAP records that lie about their length, YAML aliases,
//! absurd counts and sizes, control characters in names. Each ends in one clear sentence and
//! its exit code, with every input left as it was.
// A test file: clippy.toml lets tests unwrap and index, and this marks its helpers as tests
// too (clippy counts only `#[test]` functions and `cfg(test)` items: rust-clippy#13981).
#![cfg(test)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn lqri(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_lqri")).args(args).output().expect("runs lqri")
}

/// Exit code and stderr of a run that must fail cleanly.
fn failure(args: &[&str]) -> (i32, String) {
    let out = lqri(args);
    let err = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(!err.contains("panicked"), "panic: {err}");
    (out.status.code().expect("exit code"), err)
}

fn dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("lqri-hostile-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

fn borealtc(file: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../logs/tests/fixtures/borealtc").join(file)
}

/// The BorealTC excerpt as one run, `IMU.csv,WHEELS.csv`.
fn pair() -> String {
    format!(
        "{},{}",
        s(&borealtc("sandy_loam_imu_06_excerpt.csv")),
        s(&borealtc("sandy_loam_pro_06_excerpt.csv"))
    )
}

/// A rosbag2 folder with MCAP storage listing `files` (their bytes as given).
fn bag(name: &str, files: &[(&str, &[u8])], listed: &[&str]) -> PathBuf {
    let d = dir(name);
    for (file, bytes) in files {
        std::fs::write(d.join(file), bytes).unwrap();
    }
    let list: String = listed.iter().map(|f| format!("    - {f}\n")).collect();
    std::fs::write(
        d.join("metadata.yaml"),
        format!("rosbag2_bagfile_information:\n  version: 5\n  storage_identifier: mcap\n  relative_file_paths:\n{list}"),
    )
    .unwrap();
    d
}

#[test]
fn an_output_inside_a_bag_read_is_refused_and_the_bag_kept() {
    let b = bag("out-in-bag", &[("b_0.mcap", b"\x89MCAP0\r\n not a real file")], &["b_0.mcap"]);
    let meta_before = std::fs::read(b.join("metadata.yaml")).unwrap();
    for target in ["metadata.yaml", "b_0.mcap"] {
        let out = b.join(target);
        let (code, err) =
            failure(&["tune", "--vehicle", "husky", "--target-speed-mps", "0.5", s(&b), "--out", s(&out)]);
        assert_eq!(code, 2, "{err}");
        assert!(err.contains("--out") && err.contains(target), "{err}");
        let (code, err) = failure(&["terrain", "fit", "--vehicle", "husky", s(&b), "--out", s(&out)]);
        assert_eq!(code, 2, "{err}");
        assert!(err.contains("would write over the input"), "{err}");
    }
    assert_eq!(std::fs::read(b.join("metadata.yaml")).unwrap(), meta_before);
    assert_eq!(std::fs::read(b.join("b_0.mcap")).unwrap(), b"\x89MCAP0\r\n not a real file");
}

#[test]
fn tune_writes_atomically_and_never_through_a_symlink() {
    let d = dir("tune-out");
    let target = d.join("precious.txt");
    std::fs::write(&target, "keep me\n").unwrap();
    let link = d.join("tuned.toml");
    std::os::unix::fs::symlink(&target, &link).unwrap();
    let out = lqri(&["tune", "--vehicle", "husky", "--target-speed-mps", "0.3", &pair(), "--out", s(&link)]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert_eq!(std::fs::read_to_string(&target).unwrap(), "keep me\n");
    assert!(!std::fs::symlink_metadata(&link).unwrap().file_type().is_symlink());
    let written = std::fs::read_to_string(&link).unwrap();
    assert!(written.contains("[regulator]"), "{written}");
    // No partial file is left beside it.
    let names: Vec<_> = std::fs::read_dir(&d).unwrap().flatten().map(|e| e.file_name()).collect();
    assert_eq!(names.len(), 2, "{names:?}");
}

#[test]
fn an_empty_or_non_regular_configuration_is_refused() {
    let d = dir("empty-config");
    for (name, text) in [("empty.toml", ""), ("blank.toml", "\n  \n"), ("comments.toml", "# cut short\n")] {
        let path = d.join(name);
        std::fs::write(&path, text).unwrap();
        for args in
            [vec!["config", "--config", s(&path)], vec!["node", "--print-config", "--config", s(&path)]]
        {
            let (code, err) = failure(&args);
            assert_eq!(code, 2, "{err}");
            assert!(err.contains("empty") && err.contains(name), "{err}");
        }
    }
    // A FIFO would block the open forever: it is refused without being opened.
    let fifo = d.join("fifo.toml");
    assert!(Command::new("mkfifo").arg(&fifo).status().unwrap().success());
    let started = std::time::Instant::now();
    let (code, err) = failure(&["config", "--config", s(&fifo)]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("not a regular file"), "{err}");
    assert!(started.elapsed() < std::time::Duration::from_secs(10));
    let (code, err) = failure(&["config", "--config", s(&d)]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("a folder"), "{err}");
}

#[test]
fn an_mcap_record_of_length_u64_max_is_named_by_every_command() {
    let d = dir("mcap-len");
    let mut bytes = b"\x89MCAP0\r\n".to_vec();
    bytes.push(0x01);
    bytes.extend_from_slice(&u64::MAX.to_le_bytes());
    bytes.extend_from_slice(&[0; 16]);
    let file = d.join("x.mcap");
    std::fs::write(&file, &bytes).unwrap();
    let runs: [&[&str]; 3] = [
        &["analyze", s(&file)],
        &["tune", "--vehicle", "husky", "--target-speed-mps", "0.5", s(&file)],
        &["terrain", "fit", "--vehicle", "husky", s(&file)],
    ];
    for args in runs {
        let (code, err) = failure(args);
        assert_eq!(code, 1, "{args:?}: {err}");
        assert!(
            err.contains("the record at byte offset 8 (opcode 0x01) claims 18446744073709551615 bytes"),
            "{err}"
        );
    }
    // The same file as a bag's storage.
    let b = bag("mcap-len-bag", &[("b_0.mcap", &bytes)], &["b_0.mcap"]);
    let (code, err) = failure(&["tune", "--vehicle", "husky", "--target-speed-mps", "0.5", s(&b)]);
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("claims 18446744073709551615 bytes"), "{err}");
}

#[test]
fn yaml_aliases_in_a_bags_metadata_are_refused_at_once() {
    let d = dir("laughs");
    let mut yaml =
        String::from("a: &a [\"lol\",\"lol\",\"lol\",\"lol\",\"lol\",\"lol\",\"lol\",\"lol\",\"lol\"]\n");
    for k in 1..9u8 {
        let (me, prev) = ((b'a' + k) as char, (b'a' + k - 1) as char);
        yaml += &format!(
            "{me}: &{me} [*{prev},*{prev},*{prev},*{prev},*{prev},*{prev},*{prev},*{prev},*{prev}]\n"
        );
    }
    yaml += "rosbag2_bagfile_information: *i\n";
    std::fs::write(d.join("metadata.yaml"), yaml).unwrap();
    let started = std::time::Instant::now();
    let (code, err) = failure(&["tune", "--vehicle", "husky", "--target-speed-mps", "0.5", s(&d)]);
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("metadata.yaml") && err.contains("aliases are not taken"), "{err}");
    assert!(started.elapsed() < std::time::Duration::from_secs(5), "{:?}", started.elapsed());
}

#[test]
fn a_huge_seed_count_is_refused_before_anything_is_sized_by_it() {
    for n in ["18446744073709551615", "1000000000"] {
        let (code, err) = failure(&["experiment", "paper", "--seeds", n]);
        assert_eq!(code, 2, "{err}");
        assert!(err.contains("--seeds") && err.contains("1 to 1000"), "{err}");
    }
}

#[test]
fn a_bag_listing_one_file_twice_and_an_endless_wheel_line_are_refused() {
    let b = bag("listed-twice", &[("b_0.mcap", b"\x89MCAP0\r\n")], &["b_0.mcap", "./b_0.mcap"]);
    let (code, err) = failure(&["tune", "--vehicle", "husky", "--target-speed-mps", "0.5", s(&b)]);
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("again") && err.contains("read twice"), "{err}");
    // A wheel file of one 2 MiB line is stopped at the line limit, not read whole.
    let d = dir("wheel-line");
    let wheels = d.join("pro.csv");
    std::fs::write(&wheels, vec![b'0'; 2 << 20]).unwrap();
    let run = format!("{},{}", s(&borealtc("sandy_loam_imu_06_excerpt.csv")), s(&wheels));
    let (code, err) = failure(&["tune", "--vehicle", "husky", "--target-speed-mps", "0.5", &run]);
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("a line longer than 1 MiB"), "{err}");
}

#[test]
fn one_log_under_two_spellings_counts_once() {
    let imu = borealtc("sandy_loam_imu_06_excerpt.csv");
    let pro = borealtc("sandy_loam_pro_06_excerpt.csv");
    let other =
        format!("{}/../borealtc/{},{}", s(imu.parent().unwrap()), "sandy_loam_imu_06_excerpt.csv", s(&pro));
    let (code, err) = failure(&["tune", "--vehicle", "husky", "--target-speed-mps", "0.3", &pair(), &other]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("is given twice (as"), "{err}");
}

#[test]
fn control_characters_in_a_name_reach_the_terminal_escaped() {
    let d = dir("control");
    let name = d.join("evil\x1b]0;owned\x07.csv");
    std::fs::write(&name, "time,az\n0,x\n").unwrap();
    let out = lqri(&["analyze", s(&name)]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!err.contains('\x1b') && !err.contains('\x07'), "{err:?}");
    assert!(err.contains("\\u{1b}]0;owned\\u{7}"), "{err}");
}

#[test]
fn an_absurd_mean_acceleration_is_said_in_a_few_digits() {
    let d = dir("absurd-g");
    let imu = d.join("imu.csv");
    let mut text = String::from("time,az\n");
    for i in 0..400 {
        text += &format!("{:.2},1e300\n", f64::from(i) * 0.01);
    }
    std::fs::write(&imu, text).unwrap();
    let run = format!("{},{}", s(&imu), s(&borealtc("sandy_loam_pro_06_excerpt.csv")));
    let (_, err) = failure(&["tune", "--vehicle", "husky", "--target-speed-mps", "0.5", &run]);
    assert!(err.contains("mean vertical acceleration 1e300 m/s²"), "{err}");
}

#[test]
fn a_full_disk_under_a_png_says_so_in_plain_words() {
    // A file size limit stands in for a full disk: the write fails with EFBIG ("File too
    // large"), SIGXFSZ ignored as a shell's `trap` leaves it for the command it runs.
    let d = dir("png-full");
    let png = d.join("f.png");
    let script = format!(
        "trap '' XFSZ; ulimit -f 4; exec '{}' analyze '{}' --plot '{}'",
        env!("CARGO_BIN_EXE_lqri"),
        s(&borealtc("sandy_loam_imu_06_excerpt.csv")),
        s(&png)
    );
    let out = Command::new("sh").args(["-c", &script]).output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(err.contains("File too large"), "{err}");
    assert!(!err.contains("ImageError") && !err.contains("Custom {"), "{err}");
    assert!(!png.exists());
}

#[test]
fn exit_codes_agree_between_commands() {
    let d = dir("codes");
    let params = d.join("p.yaml");
    std::fs::write(&params, b"lqri:\n  ros__parameters:\n    use_sim_time: \xff\n").unwrap();
    let (code, err) = failure(&["node", "--print-config", "--ros-args", "--params-file", s(&params)]);
    assert_eq!(code, 2, "a params file that is not UTF-8 is a usage error, as a --config file: {err}");
    let config = d.join("c.toml");
    std::fs::write(&config, b"[ros]\nnode_name = \"\xff\"\n").unwrap();
    assert_eq!(failure(&["node", "--print-config", "--config", s(&config)]).0, 2);
    // A bad namespace: 2 for the node and for the stand-in robot alike (it was 1).
    for command in ["node", "sim-robot"] {
        let (code, err) = failure(&[command, "--namespace", "bad ns!"]);
        assert_eq!(code, 2, "{command}: {err}");
        assert!(err.contains("ros.namespace"), "{err}");
    }
}

#[test]
fn an_output_that_is_a_fifo_or_a_hard_link_of_an_input_is_refused_and_left_as_it_was() {
    // The atomic rename replaced whatever node the output named: run as root, `--out
    // /dev/null` replaced the machine's /dev/null with a regular file. A FIFO stands in for
    // a device here (no root needed).
    let d = dir("special-out");
    let fifo_toml = d.join("out.toml");
    let fifo_svg = d.join("plot.svg");
    let fifo_mcap = d.join("run.mcap");
    for f in [&fifo_toml, &fifo_svg, &fifo_mcap] {
        assert!(Command::new("mkfifo").arg(f).status().unwrap().success());
    }
    let (pair, imu_log) = (pair(), borealtc("sandy_loam_imu_06_excerpt.csv"));
    let runs: [Vec<&str>; 3] = [
        vec!["tune", "--vehicle", "husky", "--target-speed-mps", "0.3", &pair, "--out", s(&fifo_toml)],
        vec!["analyze", s(&imu_log), "--plot", s(&fifo_svg)],
        vec!["simulate", "--out", s(&d), "--mcap", s(&fifo_mcap)],
    ];
    for args in runs {
        let (code, err) = failure(&args);
        assert_eq!(code, 2, "{args:?}: {err}");
        assert!(err.contains("not a regular file"), "{args:?}: {err}");
    }
    for f in [&fifo_toml, &fifo_svg, &fifo_mcap] {
        use std::os::unix::fs::FileTypeExt;
        assert!(std::fs::symlink_metadata(f).unwrap().file_type().is_fifo(), "{} replaced", f.display());
    }
    // A hard link of an input is the input under another name.
    let imu = d.join("imu.csv");
    std::fs::copy(borealtc("sandy_loam_imu_06_excerpt.csv"), &imu).unwrap();
    let link = d.join("link.toml");
    std::fs::hard_link(&imu, &link).unwrap();
    let run = format!("{},{}", s(&imu), s(&borealtc("sandy_loam_pro_06_excerpt.csv")));
    let (code, err) =
        failure(&["tune", "--vehicle", "husky", "--target-speed-mps", "0.3", &run, "--out", s(&link)]);
    assert_eq!(code, 2, "{err}");
    assert_eq!(
        std::fs::read(&imu).unwrap(),
        std::fs::read(borealtc("sandy_loam_imu_06_excerpt.csv")).unwrap()
    );
}

#[test]
fn a_new_output_inside_a_bag_being_read_is_refused() {
    let b = bag("new-in-bag", &[("b_0.mcap", b"\x89MCAP0\r\n")], &["b_0.mcap"]);
    let out = b.join("tuned.toml");
    let (code, err) =
        failure(&["tune", "--vehicle", "husky", "--target-speed-mps", "0.5", s(&b), "--out", s(&out)]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("inside the rosbag2 folder"), "{err}");
    assert!(!out.exists());
}

#[test]
fn a_deep_parameter_value_is_echoed_in_excerpt() {
    // A 10,000-deep inline table (as YAML text: `ros2 param dump` writes tables so) for a table
    // parameter: the error line was 40 KB, the value whole.
    let deep = format!("controller.imu.signals:=['{}x{}']", "{a=".repeat(10_000), "}".repeat(10_000));
    let (code, err) = failure(&["node", "--print-config", "--ros-args", "-p", &deep]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("controller.imu.signals") && err.contains("characters cut"), "{err}");
    assert!(err.len() < 1000, "{} bytes: {}", err.len(), &err[..300.min(err.len())]);
}

#[test]
fn a_topic_remapped_onto_one_every_node_shares_is_refused() {
    // /diagnostics onto /rosout was taken: a DiagnosticArray where every node's log goes.
    for (rule, field) in [
        ("/diagnostics:=/rosout", "ros.topics.diagnostics"),
        ("lqri/status:=/parameter_events", "ros.topics.status"),
        ("cmd_vel:=/tf", "ros.topics.cmd_vel"),
        ("cmd_vel:=/clock", "ros.topics.cmd_vel"),
        ("lqri/status:=/diagnostics", "ros.topics.status"),
    ] {
        let (code, err) = failure(&["node", "--print-config", "--ros-args", "-r", rule]);
        assert_eq!(code, 2, "{rule}: {err}");
        assert!(err.contains(field) && err.contains("every node's"), "{rule}: {err}");
    }
}
