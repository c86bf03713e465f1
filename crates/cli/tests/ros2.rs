//! End to end over DDS on loopback: `lqri sim-robot` and `lqri node` as two processes, watched
//! by a third participant in this test: one smoke test that the topics meet, that the robot is
//! driven to its goal within `V_max` and that a silent IMU stops it. The timing bounds (the
//! watchdog's, limit mode's, a goal's intake, NaN samples) are checked on the mock clock in
//! `crates/node/tests`, where a slow machine cannot make them flaky, and the bounds over DDS
//! again by the independent peers of `.ci/run` (Cyclone DDS, and rclpy over Fast DDS).
// A test file: clippy.toml lets tests unwrap and index, and this marks its helpers as tests
// too (clippy counts only `#[test]` functions and `cfg(test)` items: rust-clippy#13981).
#![cfg(test)]

use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use lqri_msgs::{Imu, Odometry, Status, TwistStamped};
use lqri_node::Reliability;
use lqri_node::dds::{Qos, drain, start_node_spinning as start_node, subscribe};

/// A child process that gets SIGINT when dropped, and its stderr.
struct Proc {
    child: Child,
    name: &'static str,
}

impl Proc {
    fn start(name: &'static str, domain: u16, args: &[&str]) -> Self {
        let child = Command::new(env!("CARGO_BIN_EXE_lqri"))
            .args(args)
            .env("ROS_DOMAIN_ID", domain.to_string())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .expect("starts lqri");
        Self { child, name }
    }

    /// SIGINT, then the exit status and stderr.
    fn stop(self) -> (bool, String) {
        self.stop_with("-INT")
    }

    /// `signal` (`-INT`, `-TERM`), then the exit status and stderr.
    fn stop_with(mut self, signal: &str) -> (bool, String) {
        let _ = Command::new("kill").args([signal, &self.child.id().to_string()]).status();
        let deadline = Instant::now() + Duration::from_secs(10);
        while Instant::now() < deadline {
            if let Ok(Some(_)) = self.child.try_wait() {
                break;
            }
            std::thread::sleep(Duration::from_millis(20));
        }
        let _ = self.child.kill();
        let out = std::mem::replace(&mut self.child, Command::new("true").spawn().unwrap())
            .wait_with_output()
            .unwrap();
        (out.status.success(), format!("{}: {}", self.name, String::from_utf8_lossy(&out.stderr)))
    }
}

impl Drop for Proc {
    fn drop(&mut self) {
        let _ = self.child.kill();
    }
}

/// A domain per test and per test run.
fn domain(k: u16) -> u16 {
    100 + (std::process::id() % 40) as u16 * 3 + k
}

/// Waits for `ready` to hold, polling; panics with `what` after `timeout`.
fn wait_for(timeout: Duration, what: &str, mut ready: impl FnMut() -> bool) {
    let deadline = Instant::now() + timeout;
    while !ready() {
        assert!(Instant::now() < deadline, "timed out waiting for {what}");
        std::thread::sleep(Duration::from_millis(5));
    }
}

#[test]
fn the_node_drives_the_stand_in_robot_to_its_goal_within_v_max_and_stops_when_the_imu_goes_silent() {
    let d = domain(0);
    let (_ctx, mut obs) = start_node(d, "", "observer").unwrap();
    let cmd = subscribe::<TwistStamped>(&mut obs, "/cmd_vel", Qos::Command).unwrap();
    let status = subscribe::<Status>(&mut obs, "/lqri/status", Qos::Command).unwrap();
    let odom =
        subscribe::<Odometry>(&mut obs, "/platform/odom/filtered", Qos::Sensor(Reliability::BestEffort, 64))
            .unwrap();
    let imu =
        subscribe::<Imu>(&mut obs, "/platform/sensors/imu_0/data", Qos::Sensor(Reliability::BestEffort, 256))
            .unwrap();
    let robot =
        Proc::start("sim-robot", d, &["sim-robot", "--cmd-type", "twist-stamped", "--mute-imu-after-s", "9"]);
    let dir = std::env::temp_dir().join(format!("lqri-ros2-record-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let record = dir.join("node.mcap");
    let record_arg = record.display().to_string();
    let node = Proc::start(
        "node",
        d,
        &["node", "--cmd-type", "twist-stamped", "--goal", "3,0", "--record", &record_arg],
    );
    wait_for(Duration::from_secs(20), "the node's command and the robot's odometry", || {
        cmd.get_publisher_count(&obs) > 0
            && odom.get_publisher_count(&obs) > 0
            && imu.get_publisher_count(&obs) > 0
    });

    let mut v_max_at = std::collections::BTreeMap::new();
    let mut commands: Vec<(f64, (i32, u32))> = Vec::new();
    let mut states: Vec<(String, Instant)> = Vec::new();
    let mut last_pose = [0.0, 0.0];
    let mut last_imu: Option<Instant> = None;
    let start = Instant::now();
    let mut arrived_at = None;
    // Until the stop after the IMU's silence has been seen (the IMU is muted at 9 s).
    let mut stale_seen: Option<Instant> = None;
    while start.elapsed() < Duration::from_secs(14)
        && stale_seen.is_none_or(|t| t.elapsed() < Duration::from_millis(300))
    {
        let now = Instant::now();
        drain(&status, 10_000, |s: Status| {
            v_max_at.insert((s.header.stamp.sec, s.header.stamp.nanosec), s.v_max);
            if states.last().is_none_or(|(last, _)| *last != s.state) {
                states.push((s.state.clone(), now));
            }
        });
        drain(&cmd, 10_000, |c: TwistStamped| {
            commands.push((c.twist.linear.x, (c.header.stamp.sec, c.header.stamp.nanosec)));
        });
        drain(&odom, 10_000, |o: Odometry| last_pose = [o.pose.pose.position.x, o.pose.pose.position.y]);
        drain(&imu, 10_000, |_: Imu| last_imu = Some(now));
        if arrived_at.is_none() && states.iter().any(|(s, _)| s == "arrived") {
            arrived_at = Some(last_pose);
        }
        // The silence comes after the arrival (a node starts stale, before the IMU's first).
        if stale_seen.is_none()
            && arrived_at.is_some()
            && states.last().is_some_and(|(s, _)| s == "stopped: imu-stale")
        {
            stale_seen = Some(now);
        }
        std::thread::sleep(Duration::from_millis(2));
    }
    let (node_ok, node_err) = node.stop();
    std::thread::sleep(Duration::from_millis(300));
    drain(&cmd, 10_000, |c: TwistStamped| {
        commands.push((c.twist.linear.x, (c.header.stamp.sec, c.header.stamp.nanosec)))
    });
    let (robot_ok, robot_err) = robot.stop();
    assert!(node_ok && robot_ok, "{node_err}\n{robot_err}");

    // It arrives.
    let at = arrived_at.unwrap_or_else(|| panic!("never arrived; states {states:?}\n{node_err}"));
    assert!((at[0] - 3.0).hypot(at[1]) < 0.15, "arrived at {at:?}");
    // Every command within the V_max of its own tick, and V_max within V_lim (2 m/s).
    assert!(commands.len() > 100, "{} commands", commands.len());
    let mut paired = 0;
    for (v, stamp) in &commands {
        if let Some(v_max) = v_max_at.get(stamp) {
            assert!(v.abs() <= v_max + 1e-9 && *v_max <= 2.0 + 1e-12, "{v} m/s with V_max {v_max}");
            paired += 1;
        }
    }
    assert!(paired * 10 > commands.len() * 9, "{paired} of {} commands paired with a status", commands.len());
    // After arrival the goal is done: the IMU is muted at 9 s, the state then says why.
    assert!(states.iter().any(|(s, _)| s == "stopped: imu-stale"), "{states:?}");
    let muted = last_imu.expect("IMU seen");
    // The last stale state, after the silence: the first is the node's start, before the
    // IMU's first message (and `duration_since` would make it 0 s).
    let stale = states.iter().rfind(|(s, _)| s == "stopped: imu-stale").map(|(_, t)| *t).unwrap();
    assert!(stale > muted, "no stop after the IMU's last message: {states:?}");
    let delay = stale.duration_since(muted).as_secs_f64();
    // The bound (the 0.5 s timeout plus one 10 ms tick) is checked on the mock clock
    // (crates/node/tests) and by the peers over DDS; here, where a loaded machine delays
    // delivery, that it stops, and soon.
    eprintln!(
        "arrived at {at:?}; {paired} commands checked against V_max; stale {delay:.3} s after the last IMU"
    );
    assert!(delay <= 1.5, "stopped {delay:.3} s after the last IMU message");
    // The final command, at SIGINT, is zero.
    assert_eq!(commands.last().map(|c| c.0), Some(0.0));
    // The recording reads back: `analyze` finds the IMU in it, stamped by the robot's clock.
    assert!(node_err.contains(&format!("wrote {record_arg}")), "{node_err}");
    let out =
        Command::new(env!("CARGO_BIN_EXE_lqri")).args(["analyze", &record_arg, "--json"]).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let windows = json["windows"].as_array().map_or(0, Vec::len);
    assert!(windows >= 6, "{windows} windows in the recording");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bad_node_settings_are_named_before_anything_starts() {
    let dir = std::env::temp_dir().join(format!("lqri-ros2-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let bad = dir.join("node.toml");
    std::fs::write(&bad, "[ros]\nnamespace = \"j100\"\ntick_hz = 5000\n").unwrap();
    let unknown = dir.join("unknown.toml");
    std::fs::write(&unknown, "[ros]\ntopicz = 1\n").unwrap();
    let cases: Vec<(Vec<&str>, Option<&str>, &str)> = vec![
        (vec!["node"], Some("300"), "ROS_DOMAIN_ID"),
        (vec!["node"], Some("abc"), "ROS_DOMAIN_ID"),
        (vec!["node", "--goal", "1"], None, "--goal"),
        (vec!["node", "--config", bad.to_str().unwrap()], None, "ros.tick_hz"),
        (vec!["node", "--config", unknown.to_str().unwrap()], None, "topicz"),
        (vec!["node", "--namespace", "9lives"], None, "ros.namespace"),
        (vec!["sim-robot", "--mute-imu-after-s", "-1"], None, "--mute-imu-after-s"),
    ];
    for (args, domain, needle) in cases {
        let mut cmd = Command::new(env!("CARGO_BIN_EXE_lqri"));
        cmd.args(&args);
        if let Some(d) = domain {
            cmd.env("ROS_DOMAIN_ID", d);
        }
        let out = cmd.output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(needle) && !err.contains("panicked"), "{args:?}: {err}");
    }
}
