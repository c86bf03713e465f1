//! What the DDS loop used to decide for itself, decided by the task and checked here on the
//! mock clock: when `/diagnostics` is due, when `lqri/ratio` is published, and what the log
//! says of a goal refused for its frame.
// A test file: clippy.toml lets tests unwrap and index, and this marks its helpers as tests
// too (clippy counts only `#[test]` functions and `cfg(test)` items: rust-clippy#13981).
#![cfg(test)]

use crate::common::{Bench, TICK_S, node};
use lqri_core::ControllerConfig;
use lqri_node::NodeMode;
use lqri_node::task::{GoalMsg, GoalRefusal, Notice};

#[test]
fn diagnostics_are_due_a_second_after_the_start_then_once_a_second_and_on_the_last_step() {
    let mut bench = Bench::new(&node(ControllerConfig::default(), NodeMode::Track));
    let mut due = Vec::new();
    for _ in 0..350 {
        let t = bench.t_s;
        bench.step(0.3, |_| 0.3);
        if bench.task.diagnostics(t, false, 0).is_some() {
            due.push(t);
        }
    }
    assert_eq!(due.len(), 3, "{due:?}");
    for (k, t) in due.iter().enumerate() {
        assert!((t - (k + 1) as f64).abs() <= TICK_S + 1e-9, "report {k} at {t} s");
    }
    // The last step reports at once.
    let t = bench.t_s;
    bench.step(0.3, |_| 0.3);
    assert!(bench.task.diagnostics(t, true, 0).is_some());
    assert!(bench.task.diagnostics(t + TICK_S, false, 0).is_none(), "the period starts again");
}

#[test]
fn after_the_clock_goes_back_the_diagnostics_come_at_once_not_when_it_catches_up() {
    let mut task =
        lqri_node::task::NodeTask::new(&node(ControllerConfig::default(), NodeMode::Track)).unwrap();
    assert!(task.diagnostics(100.0, false, 0).is_none());
    assert!(task.diagnostics(101.0, false, 0).is_some());
    // A simulation restarted at 0 s: the next report was due at 102 s.
    assert!(task.diagnostics(0.0, false, 0).is_some());
    assert!(task.diagnostics(0.5, false, 0).is_none());
    assert!(task.diagnostics(1.0, false, 0).is_some());
}

#[test]
fn the_ratio_goes_out_once_per_completed_window() {
    let mut bench = Bench::new(&node(ControllerConfig::default(), NodeMode::Track));
    let mut given = Vec::new();
    for _ in 0..1000 {
        let out = bench.step(0.3, |_| 0.3);
        if let Some(r) = out.ratio {
            given.push((r, out.status.counts.completed_windows, out.status.last_ratio));
        }
    }
    // Ten seconds of 1 s windows: one ratio each, the window's own.
    assert!((9..=10).contains(&given.len()), "{} ratios", given.len());
    for (k, (r, windows, last)) in given.iter().enumerate() {
        assert_eq!(*windows, k as u64 + 1);
        assert_eq!(Some(*r), *last);
    }
}

#[test]
fn a_goal_refused_for_its_frame_is_told_with_both_frames() {
    let mut config = node(ControllerConfig::default(), NodeMode::Track);
    config.controller.tracking.waypoints = Vec::new();
    let mut bench = Bench::new(&config);
    bench.step(0.0, |_| 0.0);
    let out = bench.step_with_goal(0.0, |_| 0.0, Some(GoalMsg { xy: [3.0, 0.0], frame_id: "map" }));
    let refused = Notice::GoalRefused(GoalRefusal::ForeignFrame);
    let notice = out.notices.iter().find(|n| **n == refused).expect("refused");
    let text = bench.task.notice_text(notice).expect("a text of its own");
    assert!(text.contains("the goal is in \"map\", the odometry in \"odom\""), "{text}");
    assert_eq!(bench.task.notice_text(&Notice::GoalPending), None, "its fixed text says it");
}

#[test]
fn a_goal_held_for_the_odometry_does_not_replace_a_newer_one() {
    use lqri_node::task::{ImuMsg, Inputs};
    let mut config = node(ControllerConfig::default(), NodeMode::Track);
    config.controller.tracking.waypoints = Vec::new();
    let mut bench = Bench::new(&config);
    // Goal A before any odometry: held.
    let imu: [ImuMsg; 0] = [];
    let early =
        Inputs { imu: &imu, goal: Some(GoalMsg { xy: [3.0, 0.0], frame_id: "odom" }), ..Inputs::default() };
    assert!(bench.task.step(0.0, &early).notices.iter().any(|n| *n == Notice::GoalPending));
    // Goal B in the tick the odometry first comes: taken.
    let out = bench.step_with_goal(0.0, |_| 0.0, Some(GoalMsg { xy: [1.0, 0.0], frame_id: "odom" }));
    assert!(out.notices.iter().any(|n| *n == Notice::Goal([1.0, 0.0])), "{:?}", out.notices);
    // A, older, must not come back and replace it.
    for _ in 0..10 {
        let out = bench.step(0.0, |_| 0.0);
        assert!(!out.notices.iter().any(|n| *n == Notice::Goal([3.0, 0.0])), "{:?}", out.notices);
    }
}
