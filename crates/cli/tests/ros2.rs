//! End to end over DDS on loopback: `lqri sim-robot` and `lqri node` as two processes, watched
//! (and, in limit mode, driven as Nav2 would) by a third participant in this test. Each test
//! has a domain of its own; discovery is awaited, not slept through.

use lqri_testing::assert_close;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use lqri_msgs::{Imu, Odometry, SpeedLimit, Status, Twist, TwistStamped};
use lqri_node::Reliability;
use lqri_node::dds::{Qos, advertise, drain, start_node_spinning as start_node, subscribe};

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
    while start.elapsed() < Duration::from_secs(14) {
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
    let stale = states.iter().find(|(s, _)| s == "stopped: imu-stale").map(|(_, t)| *t).unwrap();
    let delay = stale.duration_since(muted).as_secs_f64();
    // Timeout 0.5 s plus one 10 ms tick, plus delivery and this loop's 2 ms polling.
    eprintln!(
        "arrived at {at:?}; {paired} commands checked against V_max; stale {delay:.3} s after the last IMU"
    );
    assert!(delay <= 0.5 + 0.01 + 0.05, "stopped {delay:.3} s after the last IMU message");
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
fn the_watchdog_stops_a_moving_robot_within_the_timeout_plus_one_tick() {
    let d = domain(1);
    let (_ctx, mut obs) = start_node(d, "", "observer").unwrap();
    let cmd = subscribe::<Twist>(&mut obs, "/cmd_vel", Qos::Command).unwrap();
    let imu =
        subscribe::<Imu>(&mut obs, "/platform/sensors/imu_0/data", Qos::Sensor(Reliability::BestEffort, 256))
            .unwrap();
    let robot = Proc::start("sim-robot", d, &["sim-robot", "--mute-imu-after-s", "6"]);
    let node = Proc::start("node", d, &["node", "--goal", "50,0"]);
    wait_for(Duration::from_secs(20), "the node and the robot", || {
        cmd.get_publisher_count(&obs) > 0 && imu.get_publisher_count(&obs) > 0
    });
    let (mut last_imu, mut moving, mut stopped_at) = (None, false, None);
    let start = Instant::now();
    while start.elapsed() < Duration::from_secs(12) && stopped_at.is_none() {
        let now = Instant::now();
        drain(&imu, 10_000, |_: Imu| last_imu = Some(now));
        drain(&cmd, 10_000, |c: Twist| {
            if c.linear.x > 0.1 {
                moving = true;
            }
            if moving && c.linear.x == 0.0 && stopped_at.is_none() {
                stopped_at = Some(now);
            }
        });
        std::thread::sleep(Duration::from_millis(1));
    }
    let (node_ok, node_err) = node.stop();
    let (robot_ok, robot_err) = robot.stop();
    assert!(node_ok && robot_ok, "{node_err}\n{robot_err}");
    assert!(moving, "never moved\n{node_err}");
    let delay = stopped_at.expect("never stopped").duration_since(last_imu.unwrap()).as_secs_f64();
    eprintln!("zero command {delay:.3} s after the last IMU message");
    assert!(delay <= 0.5 + 0.01 + 0.05, "zero command {delay:.3} s after the last IMU message\n{node_err}");
    assert!(node_err.contains("state: stopped: imu-stale"), "{node_err}");
}

#[test]
fn limit_mode_publishes_v_max_as_a_nav2_speed_limit_that_a_follower_obeys() {
    let d = domain(2);
    let (_ctx, mut obs) = start_node(d, "", "nav2_stand_in").unwrap();
    let limit = subscribe::<SpeedLimit>(&mut obs, "/jackal/speed_limit", Qos::Latched).unwrap();
    let status = subscribe::<Status>(&mut obs, "/jackal/lqri/status", Qos::Command).unwrap();
    // This test plays Nav2's controller: it drives at 1 m/s, capped by the speed limit.
    let drive = advertise::<Twist>(&mut obs, "/jackal/cmd_vel", Qos::Command).unwrap();
    let robot =
        Proc::start("sim-robot", d, &["sim-robot", "--namespace", "jackal", "--mute-imu-after-s", "14"]);
    // A Nav2 whose base speed is above V_lim: the limit is V_max itself, uncapped.
    let config = std::env::temp_dir().join(format!("lqri-ros2-nav2-{}.toml", std::process::id()));
    std::fs::write(&config, "[ros]\nnav2_max_speed_mps = 2.5\n").unwrap();
    let node = Proc::start(
        "node",
        d,
        &["node", "--namespace", "jackal", "--mode", "limit", "--config", config.to_str().unwrap()],
    );
    wait_for(Duration::from_secs(20), "the speed limit", || limit.get_publisher_count(&obs) > 0);
    let mut v_max_at = std::collections::BTreeMap::new();
    let mut limits: Vec<(f64, (i32, u32), Instant)> = Vec::new();
    let mut cap = 1.0;
    let start = Instant::now();
    while start.elapsed() < Duration::from_secs(17) {
        let now = Instant::now();
        drain(&status, 10_000, |s: Status| {
            v_max_at.insert((s.header.stamp.sec, s.header.stamp.nanosec), (s.v_max, s.state));
        });
        drain(&limit, 10_000, |l: SpeedLimit| {
            assert!(!l.percentage, "absolute limits only");
            limits.push((l.speed_limit, (l.header.stamp.sec, l.header.stamp.nanosec), now));
            cap = l.speed_limit;
        });
        let mut t = Twist::default();
        t.linear.x = cap.min(1.0);
        let _ = drive.publish(t);
        std::thread::sleep(Duration::from_millis(10));
    }
    let (node_ok, node_err) = node.stop();
    let (robot_ok, robot_err) = robot.stop();
    assert!(node_ok && robot_ok, "{node_err}\n{robot_err}");
    assert!(limits.len() > 50, "{} limits\n{node_err}", limits.len());
    // Each limit is its tick's V_max, or the stop limit while the IMU is stale.
    let mut checked = 0;
    for (value, stamp, _) in &limits {
        if let Some((v_max, state)) = v_max_at.get(stamp) {
            if state.starts_with("limiting") {
                assert_close!(value, v_max.max(0.01), 1e-12, "limit {value} vs V_max {v_max}");
            } else {
                assert_eq!(*value, 0.01, "{state}");
            }
            checked += 1;
        }
    }
    assert!(checked * 10 > limits.len() * 9, "{checked} of {} limits paired", limits.len());
    // Driving at 1 m/s on concrete is above r0: the limit comes down from V0 = 1 m/s.
    let lowest = limits.iter().filter(|l| l.0 > 0.01).map(|l| l.0).fold(f64::INFINITY, f64::min);
    eprintln!("{} limits, {checked} paired with V_max; lowest {lowest:.3} m/s", limits.len());
    assert!(lowest < 0.9, "the limit never dropped below 0.9 m/s (lowest {lowest})\n{node_err}");
    // With the IMU muted at 14 s the limit becomes the stop limit, never 0 (no limit in Nav2).
    assert!(limits.iter().all(|l| l.0 > 0.0));
    assert_eq!(limits.last().map(|l| l.0), Some(0.01), "{node_err}");
}

#[test]
fn a_goal_on_lqri_goal_replaces_the_configured_path() {
    let d = domain(3);
    let (_ctx, mut obs) = start_node(d, "", "observer").unwrap();
    let goal = advertise::<lqri_msgs::PoseStamped>(&mut obs, "/lqri/goal", Qos::Command).unwrap();
    let status = subscribe::<Status>(&mut obs, "/lqri/status", Qos::Command).unwrap();
    let odom =
        subscribe::<Odometry>(&mut obs, "/platform/odom/filtered", Qos::Sensor(Reliability::BestEffort, 64))
            .unwrap();
    let robot = Proc::start("sim-robot", d, &["sim-robot"]);
    // No path configured: the node waits for the goal sent below.
    let node = Proc::start("node", d, &["node"]);
    wait_for(Duration::from_secs(20), "the node's goal subscription", || {
        goal.get_subscription_count(&obs) > 0 && odom.get_publisher_count(&obs) > 0
    });
    let mut g = lqri_msgs::PoseStamped::default();
    g.header.frame_id = "odom".into();
    g.pose.position.x = 1.5;
    g.pose.position.y = 1.0;
    goal.publish(g).unwrap();
    let (mut pose, mut arrived) = ([0.0, 0.0], false);
    let start = Instant::now();
    while start.elapsed() < Duration::from_secs(15) && !arrived {
        drain(&odom, 10_000, |o: Odometry| pose = [o.pose.pose.position.x, o.pose.pose.position.y]);
        drain(&status, 10_000, |s: Status| arrived |= s.state == "arrived");
        // Before the goal the node waits ("waiting: no goal"), so "arrived" is the goal's.
        std::thread::sleep(Duration::from_millis(5));
    }
    let (node_ok, node_err) = node.stop();
    let (robot_ok, robot_err) = robot.stop();
    assert!(node_ok && robot_ok, "{node_err}\n{robot_err}");
    assert!(
        arrived && (pose[0] - 1.5).hypot(pose[1] - 1.0) < 0.15,
        "at {pose:?}, arrived {arrived}\n{node_err}"
    );
    assert!(node_err.contains("goal (1.50, 1.00) m"), "{node_err}");
}

#[test]
fn non_finite_imu_data_hold_the_robot_until_good_data_come_back() {
    let d = domain(4);
    let (_ctx, mut obs) = start_node(d, "", "robot_stand_in").unwrap();
    let imu = advertise::<Imu>(&mut obs, "/platform/sensors/imu_0/data", Qos::SensorOut).unwrap();
    let odom = advertise::<Odometry>(&mut obs, "/platform/odom/filtered", Qos::Command).unwrap();
    let status = subscribe::<Status>(&mut obs, "/lqri/status", Qos::Command).unwrap();
    let node = Proc::start("node", d, &["node", "--goal", "5,0"]);
    wait_for(Duration::from_secs(20), "the node", || {
        imu.get_subscription_count(&obs) > 0 && status.get_publisher_count(&obs) > 0
    });
    let (mut states, mut rejected) = (Vec::<String>::new(), 0);
    let start = Instant::now();
    let mut k = 0u32;
    while start.elapsed() < Duration::from_secs(6) {
        let t = start.elapsed().as_secs_f64();
        // 60 Hz IMU: NaN for the first 3 s, then good (with a real sensor's noise: one value
        // repeated is a stuck IMU); odometry at rest at the origin.
        while f64::from(k) / 60.0 <= t {
            let mut m = Imu::default();
            m.header.stamp = lqri_msgs::Time::from_seconds(1000.0 + f64::from(k) / 60.0);
            let noise = 0.01 * (f64::from(k) * 1.7).sin();
            m.linear_acceleration.z = if t < 3.0 { f64::NAN } else { 9.81 + noise };
            imu.publish(m).unwrap();
            k += 1;
        }
        let mut o = Odometry::default();
        o.pose.pose.orientation.w = 1.0;
        odom.publish(o).unwrap();
        drain(&status, 10_000, |s: Status| {
            rejected = rejected.max(s.rejected_imu_samples);
            if states.last() != Some(&s.state) {
                states.push(s.state);
            }
        });
        std::thread::sleep(Duration::from_millis(10));
    }
    let (node_ok, node_err) = node.stop();
    assert!(node_ok, "{node_err}");
    // Three windows without a ratio: once the IMU speaks again, the robot waits for a window
    // that gives one (`imu-unusable`), then drives.
    let stale = states.iter().position(|s| s == "stopped: imu-stale");
    let unusable = states.iter().position(|s| s == "stopped: imu-unusable");
    let tracking = states.iter().rposition(|s| s == "tracking");
    assert!(stale.is_some() && unusable > stale && tracking > unusable, "{states:?}");
    assert!(rejected > 100, "{rejected} non-finite samples counted");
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
