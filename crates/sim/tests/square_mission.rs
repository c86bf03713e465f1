//! A multi-waypoint mission with the robot's default controller: intermediate waypoints are
//! passed at speed (no creeping into each corner) and the limit does not wind up between
//! legs (no burst at the start of the next). The paper's controller fails both.
// A test file: clippy.toml lets tests unwrap and index, and this marks its helpers as tests
// too (clippy counts only `#[test]` functions and `cfg(test)` items: rust-clippy#13981).
#![cfg(test)]

use lqri_core::{ControllerConfig, Mode};
use lqri_sim::{RunResult, Scenario, simulate};

/// The oracle speed of concrete for seed 1 (`lqri experiment paper`: the constant speed
/// whose median r is r0 on the run's own ground), m/s. A regression value of the simulator.
const CONCRETE_ORACLE_MPS: f64 = 0.658;

fn square(controller: ControllerConfig) -> RunResult {
    let mut scenario = Scenario::paper("square", &[(0.0, "concrete")], Mode::ClosedLoop, 4.0, 1);
    scenario.controller = ControllerConfig {
        tracking: lqri_core::tracking::TrackingConfig {
            waypoints: vec![[5.0, 0.0], [5.0, 5.0], [0.0, 5.0], [0.0, 0.0]],
            ..controller.tracking.clone()
        },
        ..controller
    };
    simulate(&scenario.resolve().expect("valid scenario")).expect("runs")
}

/// Seconds below 0.2 m/s before the final approach (the last metre), and the top speed after
/// the first 5 s, m/s.
fn crawl_and_burst(run: &RunResult) -> (f64, f64) {
    let arrival = run.reached_at_s.expect("reaches the last waypoint");
    let final_approach_s = run
        .rows
        .iter()
        .filter(|r| r.t_s < arrival && r.pose.x_m.hypot(r.pose.y_m) > 1.0)
        .map(|r| r.t_s)
        .fold(0.0, f64::max);
    let dt = run.rows[1].t_s - run.rows[0].t_s;
    let crawl = run.rows.iter().filter(|r| r.t_s < final_approach_s && r.speed_mps < 0.2).count() as f64 * dt;
    let burst = run.rows.iter().filter(|r| r.t_s > 5.0).map(|r| r.speed_mps).fold(0.0, f64::max);
    (crawl, burst)
}

#[test]
fn the_default_controller_passes_corners_at_speed_without_bursts() {
    let (crawl, burst) = crawl_and_burst(&square(ControllerConfig::default()));
    eprintln!("default: {crawl:.2} s below 0.2 m/s, top {burst:.3} m/s");
    assert!(crawl <= 1.0, "{crawl:.2} s below 0.2 m/s before the final approach");
    assert!(burst <= 1.5 * CONCRETE_ORACLE_MPS, "top speed {burst:.3} m/s after 5 s");
}

#[test]
fn the_papers_controller_creeps_into_corners_and_bursts_after_them() {
    // What the defaults fix (measured: 5.2 s below 0.2 m/s, bursts to 2.0 m/s).
    let (crawl, burst) = crawl_and_burst(&square(ControllerConfig::paper()));
    assert!(crawl > 3.0 && burst > 1.5, "{crawl:.2} s, {burst:.3} m/s");
}

#[test]
fn each_row_carries_the_controllers_own_state_and_counts() {
    // What an MCAP file's /lqri/status reports: the controller's, not made up from the run.
    let run = square(ControllerConfig::default());
    let statuses: Vec<_> = run.rows.iter().map(|r| r.status.expect("a controller drives")).collect();
    let (state, counts) = statuses.last().copied().unwrap();
    assert_eq!(state, lqri_core::DriveState::Arrived);
    assert_eq!(counts.completed_windows as usize, run.windows.len());
    assert!(statuses.windows(2).all(|w| w[0].1.completed_windows <= w[1].1.completed_windows));
    assert!(statuses.iter().any(|s| s.0 == lqri_core::DriveState::Tracking));
}
