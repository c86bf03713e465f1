//! Senders that lie or misbehave, on the mock clock: what the node must not take as fresh data
//! or drive on.

mod common;

use common::{Bench, TICK_S, node};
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
