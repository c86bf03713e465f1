//! The node's decisions, tested on a mock clock: every step's time is given, so these tests
//! are deterministic and need no DDS (the end-to-end DDS tests are in the binary's tests).

use lqri_core::{ControllerConfig, Gravity, Twist2};
use lqri_node::task::{GoalMsg, GoalRefusal, ImuMsg, Inputs, NodeTask, Notice};
use lqri_node::{NodeConfig, NodeMode};

use crate::common::{Bench, TICK_S, node};

#[test]
fn a_gravity_removed_imu_stops_the_robot_within_two_seconds_and_names_the_setting() {
    let config = node(ControllerConfig::default(), NodeMode::Track);
    let mut bench = Bench::new(&config);
    bench.gravity = 0.0;
    let mut told = None;
    let mut stopped_at = None;
    for _ in 0..300 {
        let out = bench.step(0.0, |_| 0.3);
        for n in out.notices.iter() {
            if let Notice::Gravity(_) = n {
                told = Some(n.to_string());
            }
        }
        if out.state == "stopped: imu-gravity" && stopped_at.is_none() {
            stopped_at = Some(bench.t_s);
            assert_eq!(out.command, Some(Twist2::default()));
        }
    }
    assert!(stopped_at.is_some_and(|t| t <= 2.0), "{stopped_at:?}");
    let told = told.expect("a notice");
    assert!(told.contains("controller.imu.gravity = \"removed\""), "{told}");
    // Configured for it, the same IMU drives.
    let mut controller = ControllerConfig::default();
    controller.imu.gravity = Gravity::Removed;
    let mut bench = Bench::new(&node(controller, NodeMode::Track));
    bench.gravity = 0.0;
    // (The odometry moves: one that stands while the robot is told to drive holds it.)
    let states: Vec<&str> = (0..300).map(|_| bench.step(0.3, |_| 0.3).state).collect();
    assert_eq!(states.last(), Some(&"tracking"));
    assert!(!states.contains(&"stopped: imu-gravity"));
}

#[test]
fn a_silent_imu_stops_the_robot_within_the_timeout_plus_one_tick() {
    for mode in [NodeMode::Track, NodeMode::Limit] {
        let config = node(ControllerConfig::default(), mode);
        let (timeout, stop) = (config.controller.watchdog.imu_timeout_s, config.ros.stop_limit_mps);
        let mut bench = Bench::new(&config);
        for _ in 0..300 {
            bench.step(0.3, |_| 1.0);
        }
        bench.imu_on = false;
        let last_imu_s = (bench.next_imu - 1) as f64 / 60.0;
        let stopped_at = (0..200)
            .map(|_| (bench.t_s, bench.step(0.3, |_| 1.0)))
            .find(|(_, out)| match mode {
                NodeMode::Track => out.command == Some(Twist2::default()),
                NodeMode::Limit => out.speed_limit_mps == Some(stop),
            })
            .map(|(t, out)| (t, out.state));
        let (t, state) = stopped_at.expect("stops");
        assert!(t - last_imu_s <= timeout + TICK_S + 1e-9, "{mode:?}: {:.3} s", t - last_imu_s);
        assert!(t - last_imu_s > timeout - TICK_S, "{mode:?}: not before the timeout");
        assert_eq!(state, "stopped: imu-stale");
    }
}

#[test]
fn a_wrong_imu_rate_is_told_once() {
    let mut config = node(ControllerConfig::default(), NodeMode::Track);
    config.controller.ratio.fs_hz = 100.0;
    let mut bench = Bench::new(&config);
    let rates: Vec<Notice> = (0..600)
        .flat_map(|_| {
            bench
                .step(0.0, |_| 0.5)
                .notices
                .iter()
                .copied()
                .filter(|n| matches!(n, Notice::Rate { .. }))
                .collect::<Vec<_>>()
        })
        .collect();
    match rates[..] {
        [Notice::Rate { measured_hz, configured_hz }] => {
            assert!(
                (measured_hz - 60.0).abs() < 0.5 && configured_hz == 100.0,
                "{measured_hz} {configured_hz}"
            );
            assert!(rates[0].to_string().contains("set it to the IMU's rate"));
        }
        _ => panic!("{rates:?}"),
    }
}

#[test]
fn node_timing_settings_that_disagree_are_refused() {
    let mut c = NodeConfig::default();
    c.ros.tick_hz = 50.0;
    assert_eq!(c.validate().unwrap_err().field, "controller.lqr.dt_s");
    c.controller.lqr.dt_s = 0.02;
    c.validate().unwrap();
    c.ros.tick_hz = 2.0;
    c.ros.limit_rate_hz = 2.0;
    c.controller.lqr.dt_s = 0.5;
    // Two ticks per watchdog timeout: named as the timeout's error, which can be set live.
    let e = c.validate().unwrap_err();
    assert_eq!(e.field, "controller.watchdog.pose_timeout_s");
    assert!(e.allowed.contains("ros.tick_hz = 2 Hz: 1 s or more"), "{e}");
    let mut c = NodeConfig::default();
    c.controller.ratio.fs_hz = 4000.0;
    assert_eq!(c.validate().unwrap_err().field, "controller.ratio.fs_hz");
    let mut c = NodeConfig::default();
    c.ros.nav2_max_speed_mps = 0.0;
    assert_eq!(c.validate().unwrap_err().field, "ros.nav2_max_speed_mps");
}

#[test]
fn every_state_the_node_says_is_listed_in_status_msg() {
    use lqri_core::{DriveState, StopReason};
    use lqri_node::task::{limit_state_text, track_state_text};
    let msg = include_str!("../../../../ros/lqri_msgs/msg/Status.msg");
    assert!(msg.contains(&format!("\"{}\"", lqri_node::task::WAITING_FOR_GOAL)));
    let mut status = NodeTask::new(&NodeConfig::default()).unwrap().controller().status(DriveState::Tracking);
    let states = [DriveState::Tracking, DriveState::Arrived]
        .into_iter()
        .chain(StopReason::ALL.map(DriveState::Stopped));
    for state in states {
        for at_floor in [false, true] {
            status.state = state;
            status.at_floor = at_floor;
            for text in [track_state_text(&status), limit_state_text(&status)] {
                let listed = match text.strip_prefix("stopped: ") {
                    Some(reason) => msg.contains(reason),
                    None => msg.contains(&format!("\"{text}\"")),
                };
                assert!(listed, "{text:?} is not in ros/lqri_msgs/msg/Status.msg");
            }
        }
    }
}

#[test]
fn a_goal_in_a_frame_other_than_the_odometrys_is_refused_and_counted() {
    let mut config = node(ControllerConfig::default(), NodeMode::Track);
    config.controller.tracking.waypoints = Vec::new();
    let mut bench = Bench::new(&config);
    let goal = |frame_id| Some(GoalMsg { xy: [3.0, 0.0], frame_id });
    // Before any odometry its frame is unknown: the goal waits for the first (in "map": then
    // refused).
    let imu: [ImuMsg; 0] = [];
    let first = Inputs { imu: &imu, goal: goal("map"), ..Inputs::default() };
    let out = bench.task.step(0.0, &first);
    assert!(out.notices.iter().any(|n| *n == Notice::GoalPending), "{:?}", out.notices);
    let out = bench.step_with_goal(0.0, |_| 0.0, None);
    assert!(
        out.notices.iter().any(|n| *n == Notice::GoalRefused(GoalRefusal::ForeignFrame)),
        "{:?}",
        out.notices
    );
    for frame in ["map", "", "base_link"] {
        let out = bench.step_with_goal(0.0, |_| 0.0, goal(frame));
        assert!(
            out.notices.iter().any(|n| *n == Notice::GoalRefused(GoalRefusal::ForeignFrame)),
            "{frame:?}"
        );
    }
    let out = bench.step_with_goal(0.0, |_| 0.0, Some(GoalMsg { xy: [f64::NAN, 0.0], frame_id: "odom" }));
    assert!(out.notices.iter().any(|n| *n == Notice::GoalRefused(GoalRefusal::NotFinite)));
    let out = bench.step_with_goal(0.0, |_| 0.0, Some(GoalMsg { xy: [2e6, 0.0], frame_id: "odom" }));
    assert!(out.notices.iter().any(|n| *n == Notice::GoalRefused(GoalRefusal::OutOfRange)));
    assert_eq!(bench.task.goals_refused(), 6);
    // With no path, the robot waits for a goal.
    assert_eq!(out.state, lqri_node::task::WAITING_FOR_GOAL);
    // tf2's leading slash is no other frame.
    let out = bench.step_with_goal(0.0, |_| 0.0, goal("/odom"));
    assert!(out.notices.iter().any(|n| *n == Notice::Goal([3.0, 0.0])), "{:?}", out.notices);
    assert_eq!(bench.task.goals_refused(), 6);
    assert_eq!(out.state, "tracking");
    assert_eq!(bench.task.odom_frame(), "odom");
}

#[test]
fn health_is_ok_warn_or_error_with_the_reason() {
    use lqri_msgs::DiagnosticStatus;
    let config = node(ControllerConfig::default(), NodeMode::Track);
    let mut bench = Bench::new(&config);
    // Before odometry the robot is held: an error.
    let imu: [ImuMsg; 0] = [];
    let out = bench.task.step(0.0, &Inputs { imu: &imu, ..Inputs::default() });
    assert!(out.state.starts_with("stopped"), "{}", out.state);
    let first = bench.task.health(0.0, 0);
    assert_eq!(first.level, DiagnosticStatus::ERROR, "{first:?}");
    let mut out = bench.step(0.3, |_| 0.2);
    for _ in 0..500 {
        out = bench.step(0.3, |_| 0.2);
    }
    let h = bench.task.health(bench_time(&bench), 0);
    let values: std::collections::HashMap<_, _> = h.values.iter().cloned().collect();
    assert_eq!(values["state"], out.state);
    let imu_hz: f64 = values["imu_rate_hz"].parse().unwrap();
    assert!((imu_hz - 60.0).abs() < 1.0, "{imu_hz}");
    assert!((values["odom_rate_hz"].parse::<f64>().unwrap() - 100.0).abs() < 1.0);
    // What a person on board feels, beside the r regulated: the last window's a_w, the dose
    // since the start and Annex C's reaction, and each window's a_w for lqri/comfort.
    assert_eq!(values["measure"], "ratio");
    let aw: f64 = values["a_w_mps2"].parse().unwrap();
    assert!(aw > 0.0 && values["vdv_ms175"].parse::<f64>().unwrap() > 0.0, "{values:?}");
    assert_eq!(values["comfort_class"], lqri_core::comfort::classes::reaction(aw).unwrap());
    let comforts: Vec<f64> = (0..200).filter_map(|_| bench.step(0.3, |_| 0.2).comfort).collect();
    assert!(comforts.len() >= 2 && comforts.iter().all(|a| *a > 0.0), "{comforts:?}");
    // The IMU's 60 Hz is the configured rate: all is well.
    assert_eq!(config.controller.ratio.fs_hz, 60.0);
    assert_eq!(h.level, DiagnosticStatus::OK, "{h:?}");
    // The same IMU against a configured 50 Hz: a warning, named (its surplus is dropped).
    let health_at = |fs_hz: f64| {
        let mut other = node(ControllerConfig::default(), NodeMode::Track);
        other.controller.ratio.fs_hz = fs_hz;
        let mut wrong = Bench::new(&other);
        for _ in 0..500 {
            wrong.step(0.3, |_| 0.2);
        }
        wrong.task.health(bench_time(&wrong), 0)
    };
    let w = health_at(50.0);
    assert_eq!(w.level, DiagnosticStatus::WARN, "{w:?}");
    assert!(w.message.contains("the IMU arrives at") && w.message.contains("fs_hz = 50 Hz"), "{}", w.message);
    // Against 100 Hz, every window misses 40 % of its slots: the robot is held, and why is said.
    let e = health_at(100.0);
    assert_eq!(e.level, DiagnosticStatus::ERROR, "{e:?}");
    assert!(
        e.message.starts_with("stopped: imu-unusable: the robot is held; the IMU arrives at")
            && e.message.contains("fs_hz = 100 Hz"),
        "{}",
        e.message
    );
    // Dropped messages since the last report are a warning, named.
    let h = bench.task.health(bench_time(&bench) + 1.0, 3);
    assert_eq!(h.level, DiagnosticStatus::WARN);
    assert!(h.message.contains("3 messages undecodable"), "{}", h.message);
    // A silent IMU holds the robot: an error.
    bench.imu_on = false;
    for _ in 0..100 {
        bench.step(0.3, |_| 0.2);
    }
    let h = bench.task.health(bench_time(&bench) + 2.0, 3);
    assert_eq!(h.level, DiagnosticStatus::ERROR);
    assert!(h.message.starts_with("stopped: imu-stale"), "{}", h.message);
}

fn bench_time(bench: &Bench) -> f64 {
    bench.t_s
}

#[test]
fn a_clock_that_goes_back_starts_the_controller_over_and_holds_the_robot() {
    // A simulation reset: time goes from 30 s back to 1 s. The poses and samples of before
    // would look fresh for 29 s, and the robot would drive on a frozen pose.
    let config = node(ControllerConfig::default(), NodeMode::Track);
    let mut bench = Bench::new(&config);
    let mut last = bench.step(0.5, |_| 0.2);
    for _ in 1..3000 {
        last = bench.step(0.5, |_| 0.2);
    }
    // Driving before the clock goes back (what the node said, not a status built to order).
    assert_eq!((last.status.state, last.state), (lqri_core::DriveState::Tracking, "tracking"));
    let imu: [ImuMsg; 0] = [];
    let out = bench.task.step(1.0, &Inputs { imu: &imu, ..Inputs::default() });
    assert!(
        out.notices.iter().any(|n| matches!(n, Notice::ClockBack(d) if (*d - 29.0).abs() < 0.1)),
        "{:?}",
        out.notices
    );
    assert!(out.state.starts_with("stopped: no-pose"), "{}", out.state);
    assert_eq!(out.command, Some(Twist2::default()));
}

#[test]
fn the_imu_rate_is_measured_afresh_after_the_clock_goes_back() {
    // A reset 1 s in, before the rate check has its 200 samples: counting the samples of
    // before with those of after once measured 150–650 Hz of a 60 Hz IMU.
    let config = node(ControllerConfig::default(), NodeMode::Track);
    let mut bench = Bench::new(&config);
    for _ in 0..100 {
        bench.step(0.5, |_| 0.2);
    }
    (bench.t_s, bench.next_imu) = (0.0, 0);
    let imu: [ImuMsg; 0] = [];
    bench.task.step(0.0, &Inputs { imu: &imu, ..Inputs::default() });
    for _ in 0..600 {
        let out = bench.step(0.5, |_| 0.2);
        assert!(!out.notices.iter().any(|n| matches!(n, Notice::Rate { .. })), "{:?}", out.notices);
    }
}
