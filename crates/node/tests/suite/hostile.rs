//! Senders that lie or misbehave, on the mock clock: what the node must not take as fresh data
//! or drive on.

use crate::common::{Bench, TICK_S, node};
use lqri_core::{ControllerConfig, Pose2, Twist2};
use lqri_node::NodeMode;
use lqri_node::task::{GoalMsg, ImuMsg, Inputs, NodeTask, Notice, OdomMsg};

#[test]
fn a_regular_unstamped_imu_completes_its_windows_though_its_samples_bunch_in_ticks() {
    // 100 Hz, unstamped, arriving 0, 1 or 2 to a 100 Hz tick: the samples that share a step
    // used to share its time, and all but the first were rejected.
    let mut config = node(ControllerConfig::default(), NodeMode::Track);
    config.controller.ratio.fs_hz = 100.0;
    let mut task = NodeTask::new(&config).unwrap();
    let pattern = [1usize, 0, 2, 1, 1, 2, 0, 1];
    let mut out = None;
    for step in 0..3400usize {
        let t = step as f64 * TICK_S;
        let n = pattern[step % pattern.len()];
        let imu: Vec<ImuMsg> = (0..n)
            .map(|k| {
                let ts = t - (n - 1 - k) as f64 * 0.01;
                ImuMsg { stamp_s: 0.0, accel_mps2: [0.0, 0.0, 9.81 + (ts * 90.0).sin()] }
            })
            .collect();
        let odom = [OdomMsg { stamp_s: 1000.0 + t, pose: Pose2::new(0.0, 0.0, 0.0), speed_mps: 0.0 }];
        let inputs = Inputs { imu: &imu, odom: &odom, odom_frame: Some("odom"), ..Inputs::default() };
        out = Some(task.step(t, &inputs));
    }
    let counts = out.unwrap().status.counts;
    assert!(counts.completed_windows >= 32, "{counts:?}");
    assert_eq!(counts.rejected_imu, 0, "{counts:?}");
}

#[test]
fn two_cached_odometry_messages_replayed_in_turn_stop_the_robot() {
    let config = node(ControllerConfig::default(), NodeMode::Track);
    let mut bench = Bench::new(&config);
    for _ in 0..300 {
        bench.step(0.5, |_| 1.0);
    }
    // The odometry driver now replays two cached messages, stamps 2 s apart, in turn.
    let cached = [
        OdomMsg { stamp_s: 1000.0 + bench.t_s - 2.0, pose: Pose2::new(0.5, 0.0, 0.0), speed_mps: 0.5 },
        OdomMsg { stamp_s: 1000.0 + bench.t_s, pose: Pose2::new(1.5, 0.0, 0.0), speed_mps: 0.5 },
    ];
    let began = bench.t_s;
    let mut stopped_at = None;
    for k in 0..200 {
        let t = bench.t_s;
        let odom = [cached[k % 2]];
        let imu = [ImuMsg { stamp_s: 1000.0 + t, accel_mps2: [0.0, 0.0, 9.81 + (t * 90.0).sin()] }];
        let inputs = Inputs { imu: &imu, odom: &odom, odom_frame: Some("odom"), ..Inputs::default() };
        let out = bench.task.step(t, &inputs);
        bench.t_s += TICK_S;
        let moving = out.command.is_some_and(|c| c.linear_mps.abs() > 0.01);
        match (moving, stopped_at) {
            (false, None) if out.state.starts_with("stopped") => stopped_at = Some(t),
            (true, Some(_)) => panic!("drove again at {t} s on a replayed pose: {:?}", out.command),
            _ => {}
        }
    }
    let after = stopped_at.expect("stopped") - began;
    // The pose timeout (0.5 s) after the last fresh pose, plus a tick.
    assert!(after <= 0.5 + 2.0 * TICK_S, "stopped {after} s after the replay began");
}

#[test]
fn a_change_of_the_odometrys_frame_drops_the_goal_and_holds_the_robot() {
    let mut config = node(ControllerConfig::default(), NodeMode::Track);
    config.controller.tracking.waypoints.clear();
    let mut bench = Bench::new(&config);
    bench.step(0.0, |_| 1.0);
    let goal = GoalMsg { xy: [10.0, 0.0], frame_id: "odom" };
    bench.step_with_goal(0.0, |_| 1.0, Some(goal));
    let mut moving = false;
    for _ in 0..300 {
        let out = bench.step(0.5, |_| 1.0);
        moving |= out.command.is_some_and(|c| c.linear_mps > 0.3);
    }
    assert!(moving, "drove to the goal");
    bench.frame = "map";
    let out = bench.step(0.5, |_| 1.0);
    assert!(out.notices.iter().any(|n| *n == Notice::FrameChanged), "{:?}", out.notices);
    let held: Vec<_> = (0..100).map(|_| bench.step(0.5, |_| 1.0)).collect();
    assert!(held.iter().all(|o| o.command == Some(Twist2::default())), "{:?}", held.last());
    assert_eq!(held.last().unwrap().state, "waiting: no goal");
    // A goal in the new frame drives again.
    let goal = GoalMsg { xy: [10.0, 0.0], frame_id: "map" };
    bench.step_with_goal(0.5, |_| 1.0, Some(goal));
    let out = (0..200).map(|_| bench.step(0.5, |_| 1.0)).last().unwrap();
    assert_eq!(out.state, "tracking");
}

#[test]
fn a_pose_jump_stops_the_robot_and_a_new_track_that_holds_is_a_reset() {
    // A pose 10 km off at 0.5 m/s used to be driven on (up to 1.87 m/s, reversing).
    let config = node(ControllerConfig::default(), NodeMode::Track);
    let mut bench = Bench::new(&config);
    let moving = (0..300).map(|_| bench.step(0.5, |_| 1.0)).last().unwrap();
    assert!(moving.command.is_some_and(|c| c.linear_mps > 0.3), "{:?}", moving.command);
    bench.pose_offset_m = 1e4;
    let began = bench.t_s;
    let out = bench.step(0.5, |_| 1.0);
    assert!(out.notices.iter().any(|n| matches!(n, Notice::PoseJump(m) if *m > 9999.0)), "{:?}", out.notices);
    let (mut stopped_at, mut reset_at) = (None, None);
    for _ in 0..300 {
        let t = bench.t_s;
        let out = bench.step(0.5, |_| 1.0);
        let speed = out.command.map_or(0.0, |c| c.linear_mps.abs());
        if stopped_at.is_none() && speed == 0.0 {
            stopped_at = Some(t - began);
        } else if stopped_at.is_some() {
            assert!(speed <= 0.01, "drove at {speed} m/s at {t} s after the jump");
        }
        if out.notices.iter().any(|n| *n == Notice::OdometryReset) {
            reset_at = Some(t - began);
        }
    }
    let stopped = stopped_at.expect("stopped");
    // The pose timeout (0.5 s) after the last good pose, plus a tick.
    assert!(stopped <= 0.5 + 2.0 * TICK_S, "stopped {stopped} s after the jump");
    let reset = reset_at.expect("the new track was taken as a reset");
    assert!((1.0..1.1).contains(&reset), "reset {reset} s after the jump");
    // The path, in the old odometry, is gone: the robot holds until a goal.
    let out = bench.step(0.5, |_| 1.0);
    assert_eq!(out.state, "waiting: no goal");
    // The jump and the probation's poses (1 s at 100 Hz; one more where the sum of ticks
    // falls just short of it).
    assert!((100..=101).contains(&out.status.counts.rejected_pose), "{:?}", out.status.counts);
}

#[test]
fn a_later_change_of_the_imus_rate_is_told_and_a_flood_once() {
    // 100 Hz for 6 s, a flood of 5 kHz (50 a step) for 10 s, 100 Hz for 6 s, then 130 Hz: the
    // rate used to be checked once, at start, so neither the flood nor 130 Hz was told.
    let mut config = node(ControllerConfig::default(), NodeMode::Track);
    config.controller.ratio.fs_hz = 100.0;
    let mut task = NodeTask::new(&config).unwrap();
    let mut told = Vec::new();
    let rate_at = |t: f64| match t {
        t if t < 6.0 => 100.0,
        t if t < 16.0 => 5000.0,
        t if t < 22.0 => 100.0,
        t if t < 30.0 => 130.0,
        _ => 100.0,
    };
    let mut next_s = 0.0;
    let mut x_m = 0.0;
    let mut warned_at_130 = false;
    for step in 0..3600u64 {
        let t = step as f64 * TICK_S;
        let mut imu = Vec::new();
        while next_s <= t + 1e-9 {
            // A few mg of noise: one value repeated is a frozen IMU, which holds the robot.
            let z = 9.81 + 0.01 * (next_s * 7919.0).sin();
            imu.push(ImuMsg { stamp_s: 1000.0 + next_s, accel_mps2: [0.0, 0.0, z] });
            next_s += 1.0 / rate_at(next_s);
        }
        // The robot follows the command (odometry that stands while the robot is told to drive
        // holds it: another test's finding).
        let odom = [OdomMsg { stamp_s: 1000.0 + t, pose: Pose2::new(x_m, 0.0, 0.0), speed_mps: 0.0 }];
        let inputs = Inputs { imu: &imu, odom: &odom, odom_frame: Some("odom"), ..Inputs::default() };
        let out = task.step(t, &inputs);
        x_m += out.command.map_or(0.0, |c| c.linear_mps) * TICK_S;
        for n in out.notices.iter() {
            if let Notice::Rate { measured_hz, .. } = n {
                told.push((t, *measured_hz));
            }
        }
        if step == 2900 {
            warned_at_130 = task.health(t, 0).message.contains("the IMU arrives at");
        }
    }
    // The diagnostics' warning follows the rate: said at 130 Hz, gone once it is back at 100.
    assert!(warned_at_130);
    let health = task.health(36.0, 0);
    assert!(!health.message.contains("the IMU arrives at"), "{}", health.message);
    // A block that spans a change measures a mix, which may be told as well: at most one
    // notice a block, and the flood's own rate told once while it lasts.
    let flood: Vec<_> = told.iter().filter(|(t, hz)| (6.0..16.0).contains(t) && *hz > 4000.0).collect();
    assert_eq!(flood.len(), 1, "{told:?}");
    assert!(flood[0].0 < 9.0, "{told:?}");
    assert!(told.iter().any(|(t, hz)| *t > 22.0 && (hz / 130.0 - 1.0).abs() < 0.05), "{told:?}");
    assert!(told.len() <= 5, "{told:?}");
}

#[test]
fn a_clock_that_stands_gets_a_stop_once_in_both_modes() {
    // With use_sim_time, a /clock that stood left the last command (1.05 m/s) in place: the
    // adapter's clock now gives one tick with `clock_stalled` once it has stood longer than
    // the watchdog allows in wall time.
    for mode in [NodeMode::Track, NodeMode::Limit] {
        let config = node(ControllerConfig::default(), mode);
        let mut bench = Bench::new(&config);
        let out = (0..300).map(|_| bench.step(0.5, |_| 1.0)).last().unwrap();
        match mode {
            NodeMode::Track => assert!(out.command.is_some_and(|c| c.linear_mps > 0.3), "{out:?}"),
            NodeMode::Limit => {}
        }
        let inputs = Inputs { clock_stalled: true, odom_frame: Some("odom"), ..Inputs::default() };
        let stalled = bench.task.step(bench.t_s, &inputs);
        assert_eq!(stalled.notices.iter().filter(|n| **n == Notice::ClockStalled).count(), 1);
        match mode {
            NodeMode::Track => assert_eq!(stalled.command, Some(Twist2::default())),
            NodeMode::Limit => {
                assert_eq!(stalled.speed_limit_mps, Some(config.ros.stop_limit_mps), "{stalled:?}");
            }
        }
        // The clock moves again: control resumes, and a later stall is told again.
        let out = (0..100).map(|_| bench.step(0.5, |_| 1.0)).last().unwrap();
        assert!(out.notices.iter().all(|n| *n != Notice::ClockStalled));
        if mode == NodeMode::Track {
            assert!(out.command.is_some_and(|c| c.linear_mps > 0.3), "{out:?}");
        }
        let again = bench.task.step(bench.t_s, &inputs);
        assert!(again.notices.iter().any(|n| *n == Notice::ClockStalled));
    }
}

#[test]
fn a_frozen_odometry_driver_with_no_good_stamp_stops_the_robot() {
    // One cached message republished at 50 Hz, stamped 0, -5 s or with nanoseconds out of
    // range (NaN here): the node took each as fresh at its arrival and drove 4.8 m while the
    // odometry stood at x = 0.05.
    for stamp in [0.0, -5.0, f64::NAN] {
        let config = node(ControllerConfig::default(), NodeMode::Track);
        let mut bench = Bench::new(&config);
        let moving = (0..300).map(|_| bench.step(0.5, |_| 1.0)).last().unwrap();
        assert!(moving.command.is_some_and(|c| c.linear_mps > 0.3));
        let cached = OdomMsg { stamp_s: stamp, pose: Pose2::new(0.05, 0.0, 0.0), speed_mps: 0.5 };
        let (began, mut stopped_at) = (bench.t_s, None);
        for k in 0..300 {
            let t = bench.t_s;
            let imu = [ImuMsg {
                stamp_s: 2000.0 + t,
                accel_mps2: [0.0, 0.0, 9.81 + 0.3 * (f64::from(k) * 1.7).sin()],
            }];
            let inputs = Inputs { imu: &imu, odom: &[cached], odom_frame: Some("odom"), ..Inputs::default() };
            let out = bench.task.step(t, &inputs);
            bench.t_s += TICK_S;
            let speed = out.command.map_or(0.0, |c| c.linear_mps.abs());
            match stopped_at {
                None if speed == 0.0 => stopped_at = Some(t - began),
                Some(_) => assert!(speed <= 0.01, "stamp {stamp}: drove at {speed} m/s at {t} s"),
                None => {}
            }
        }
        let after = stopped_at.unwrap_or_else(|| panic!("stamp {stamp}: never stopped"));
        assert!(after <= 0.5 + 2.0 * TICK_S, "stamp {stamp}: stopped {after} s after the freeze");
    }
}

#[test]
fn frames_compare_as_tf2_compares_them() {
    // `/odom` is `odom` (no frame change, the goal kept); `//odom` is neither.
    let mut config = node(ControllerConfig::default(), NodeMode::Track);
    config.controller.tracking.waypoints.clear();
    let mut bench = Bench::new(&config);
    bench.step(0.0, |_| 1.0);
    bench.step_with_goal(0.0, |_| 1.0, Some(GoalMsg { xy: [10.0, 0.0], frame_id: "/odom" }));
    bench.frame = "/odom";
    let out = bench.step(0.5, |_| 1.0);
    assert!(out.notices.iter().all(|n| *n != Notice::FrameChanged), "{:?}", out.notices);
    let refused = bench.task.goals_refused();
    bench.step_with_goal(0.5, |_| 1.0, Some(GoalMsg { xy: [10.0, 0.0], frame_id: "//odom" }));
    assert_eq!(bench.task.goals_refused(), refused + 1);
}

#[test]
fn odometry_that_stands_while_the_robot_is_told_to_drive_holds_it_until_a_new_goal() {
    // A driver republishing one pose, freshly stamped, twist zero: every pose fresh, finite and
    // no jump. The robot drove on blind (14.8 m past its goal in 25 s over DDS).
    let mut bench = Bench::new(&node(ControllerConfig::default(), NodeMode::Track));
    for _ in 0..300 {
        assert_ne!(bench.step(0.5, |_| 0.3).state, "stopped: odometry-stuck");
    }
    bench.pose_offset_m = 0.5 * bench.t_s;
    let frozen_at = bench.t_s;
    let (mut stopped_at, mut told) = (None, 0);
    for _ in 0..400 {
        let out = bench.step(0.0, |_| 0.3);
        told += out.notices.iter().filter(|n| matches!(n, Notice::NoProgress(_))).count();
        if out.state == "stopped: odometry-stuck" && stopped_at.is_none() {
            stopped_at = Some(bench.t_s - frozen_at);
        }
        if stopped_at.is_some() {
            assert_eq!(out.command, Some(Twist2::default()));
        }
    }
    // Caught once the last 2 s hold less than a quarter of what was commanded: within 2.1 s.
    let stopped = stopped_at.expect("stopped");
    assert!((1.0..=2.2).contains(&stopped), "stopped {stopped} s after the freeze");
    assert_eq!(told, 1);
    // A new goal re-arms it: the robot drives, and is held again 2 s later.
    let goal = GoalMsg { xy: [50.0, 0.0], frame_id: "odom" };
    assert_eq!(bench.step_with_goal(0.0, |_| 0.3, Some(goal)).state, "tracking");
    let states: Vec<_> = (0..300).map(|_| bench.step(0.0, |_| 0.3).state).collect();
    assert_eq!(states.last(), Some(&"stopped: odometry-stuck"));
}

#[test]
fn imu_messages_without_an_acceleration_are_rejected_and_told_once() {
    // What the bridge makes of covariance[0] = -1: NaN values, counted for the notice.
    let mut task = NodeTask::new(&node(ControllerConfig::default(), NodeMode::Track)).unwrap();
    let mut told = 0;
    let mut last = None;
    for step in 0..200u32 {
        let t = f64::from(step) * TICK_S;
        let imu = [ImuMsg { stamp_s: 1000.0 + t, accel_mps2: [f64::NAN; 3] }];
        let odom = [OdomMsg { stamp_s: 1000.0 + t, pose: Pose2::new(0.0, 0.0, 0.0), speed_mps: 0.0 }];
        let inputs = Inputs {
            imu: &imu,
            imu_unprovided: 1,
            odom: &odom,
            odom_frame: Some("odom"),
            ..Inputs::default()
        };
        let out = task.step(t, &inputs);
        told += out.notices.iter().filter(|n| matches!(n, Notice::ImuUnprovided)).count();
        last = Some(out);
    }
    assert_eq!(told, 1);
    let out = last.unwrap();
    assert_eq!(out.state, "stopped: imu-stale");
    assert_eq!(out.status.counts.rejected_imu, 200);
}

#[test]
fn non_finite_imu_data_hold_the_robot_until_a_good_window_comes_back() {
    // Three seconds of NaN from a 60 Hz IMU that goes on sending, then good data: the samples
    // are rejected and counted, the IMU is stale; once it speaks again the robot waits for a
    // window that gives a ratio (`imu-unusable`), then drives.
    let mut bench = Bench::new(&node(ControllerConfig::default(), NodeMode::Track));
    let mut states: Vec<&str> = Vec::new();
    let mut rejected = 0;
    for step in 0..600 {
        bench.gravity = if step < 300 { f64::NAN } else { crate::common::G };
        let out = bench.step(0.0, |_| 0.3);
        rejected = out.status.counts.rejected_imu;
        if states.last() != Some(&out.state) {
            states.push(out.state);
        }
        if step < 300 {
            assert_eq!(out.command.map(|c| c.linear_mps), Some(0.0), "step {step}: {}", out.state);
        }
    }
    let stale = states.iter().position(|s| *s == "stopped: imu-stale");
    let unusable = states.iter().position(|s| *s == "stopped: imu-unusable");
    let tracking = states.iter().rposition(|s| *s == "tracking");
    assert!(stale.is_some() && unusable > stale && tracking > unusable, "{states:?}");
    assert_eq!(rejected, 180, "every NaN sample counted");
}
