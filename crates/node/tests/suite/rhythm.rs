//! A mission's rhythm on the mock clock: legs with stops between them. A kinematic robot
//! follows the node's command (or, in limit mode, a Nav2 that drives at the published limit),
//! its 100 Hz IMU shaken in proportion to its speed (a 15 Hz body mode, 10 m/s² per m/s: `r`
//! reaches the default set point 0.1 at about 0.65 m/s) and a few mg of noise.
// A test file: clippy.toml lets tests unwrap and index, and this marks its helpers as tests
// too (clippy counts only `#[test]` functions and `cfg(test)` items: rust-clippy#13981).
#![cfg(test)]

use std::f64::consts::TAU;

use lqri_core::{ControllerConfig, Pose2};
use lqri_node::task::{GoalMsg, ImuMsg, Inputs, NodeTask, OdomMsg, Outputs};
use lqri_node::{NodeConfig, NodeMode};

const TICK_S: f64 = 0.01;

struct Mission {
    task: NodeTask,
    t_s: f64,
    x_m: f64,
    speed_mps: f64,
    next_imu: u64,
}

impl Mission {
    fn new(mode: NodeMode) -> Self {
        let mut config = NodeConfig { controller: ControllerConfig::default(), ..NodeConfig::default() };
        config.ros.mode = mode;
        config.ros.nav2_max_speed_mps = 2.5;
        config.controller.ratio.fs_hz = 100.0;
        Self { task: NodeTask::new(&config).unwrap(), t_s: 0.0, x_m: 0.0, speed_mps: 0.0, next_imu: 0 }
    }

    /// One tick; `nav2_mps` is the speed Nav2 wants in limit mode (held to the limit).
    fn step(&mut self, goal_x: Option<f64>, nav2_mps: f64) -> Outputs {
        let mut imu = Vec::new();
        while self.next_imu as f64 / 100.0 <= self.t_s {
            let ts = self.next_imu as f64 / 100.0;
            // A real accelerometer's noise (a few mg): an IMU that repeats one value bit for
            // bit is taken as frozen.
            let noise = 0.02 * ((self.next_imu.wrapping_mul(2_654_435_761) % 1000) as f64 / 500.0 - 1.0);
            let z = 9.81 + 10.0 * self.speed_mps.abs() * (TAU * 15.0 * ts).sin() + noise;
            imu.push(ImuMsg { stamp_s: 1000.0 + ts, accel_mps2: [0.0, 0.0, z] });
            self.next_imu += 1;
        }
        let odom = [OdomMsg {
            stamp_s: 1000.0 + self.t_s,
            pose: Pose2::new(self.x_m, 0.0, 0.0),
            speed_mps: self.speed_mps,
        }];
        let goal = goal_x.map(|x| GoalMsg { xy: [x, 0.0], frame_id: "odom" });
        let inputs = Inputs { imu: &imu, odom: &odom, odom_frame: Some("odom"), goal, ..Inputs::default() };
        let out = self.task.step(self.t_s, &inputs);
        self.speed_mps = match (out.command, out.speed_limit_mps) {
            (Some(c), _) => c.linear_mps,
            (None, Some(limit)) => nav2_mps.min(limit),
            (None, None) => self.speed_mps,
        };
        self.x_m += self.speed_mps * TICK_S;
        self.t_s += TICK_S;
        out
    }
}

#[test]
fn after_standing_10_s_the_robot_is_back_at_its_cruise_speed_as_fast_as_it_accelerates() {
    // A robot that stood 10 s at a goal used to crawl at 0.1 m/s for about 3 s and take
    // about 10 s to reach its cruise speed again: the anti-windup pulled the limit down to
    // the floor plus the headroom while nothing was measured.
    let mut m = Mission::new(NodeMode::Track);
    m.step(Some(40.0), 0.0);
    let mut speeds = Vec::new();
    while m.t_s < 25.0 {
        m.step(None, 0.0);
        speeds.push(m.speed_mps);
    }
    // Cruise: the mean of the last 5 s of the first leg (the robot is still on its way).
    let tail = &speeds[speeds.len() - 500..];
    let cruise = tail.iter().sum::<f64>() / tail.len() as f64;
    assert!(cruise > 0.4 && m.x_m < 35.0, "cruise {cruise} m/s at x {} m", m.x_m);
    // Stop where it is (a goal at its position), and stand 10 s.
    let here = m.x_m;
    m.step(Some(here), 0.0);
    let stood_from = m.t_s;
    while m.t_s < stood_from + 10.0 {
        m.step(None, 0.0);
    }
    assert!(m.speed_mps.abs() < 1e-9, "standing: {}", m.speed_mps);
    let v_max_standing = m.task.controller().v_max_mps();
    // The next leg.
    m.step(Some(here + 40.0), 0.0);
    let went = m.t_s;
    let back = loop {
        m.step(None, 0.0);
        if m.speed_mps >= 0.9 * cruise {
            break m.t_s - went;
        }
        assert!(
            m.t_s < went + 30.0,
            "never back at 90 % of {cruise} m/s (V_max {v_max_standing} while standing)"
        );
    };
    let bar = 0.9 * cruise / 1.0 + 1.0;
    println!(
        "cruise {cruise:.3} m/s, V_max standing {v_max_standing:.3} m/s, back at 90 % after {back:.2} s (bar {bar:.2} s)"
    );
    assert!(
        back <= bar,
        "back at 90 % of {cruise:.3} m/s after {back:.2} s, bar {bar:.2} s (V_max standing {v_max_standing:.3})"
    );
}

#[test]
fn in_limit_mode_the_published_limit_holds_while_the_robot_stands() {
    // Nav2 drives at up to 1.5 m/s, then pauses 10 s (a doorway, a new plan): the published
    // limit used to fall from 0.9 to 0.1 m/s while the robot stood.
    let mut m = Mission::new(NodeMode::Limit);
    let mut moving = Vec::new();
    while m.t_s < 20.0 {
        if let Some(l) = m.step(None, 1.5).speed_limit_mps {
            if m.t_s > 15.0 {
                moving.push(l);
            }
        }
    }
    let moving_limit = moving.iter().sum::<f64>() / moving.len() as f64;
    let mut standing = Vec::new();
    while m.t_s < 30.0 {
        if let Some(l) = m.step(None, 0.0).speed_limit_mps {
            standing.push(l);
        }
    }
    let low = standing.iter().copied().fold(f64::INFINITY, f64::min);
    println!("limit {moving_limit:.3} m/s moving, at least {low:.3} m/s standing");
    assert!(moving_limit > 0.3, "{moving_limit}");
    assert!(low >= 0.9 * moving_limit, "limit {moving_limit:.3} m/s moving, down to {low:.3} standing");
}

#[test]
fn quiet_once_there_is_nothing_to_drive_and_zeros_while_a_fault_holds_a_path() {
    // A zero at 100 Hz forever, after arrival and while waiting for a goal, held twist_mux's
    // input and interleaved with anything else on the topic.
    let mut m = Mission::new(NodeMode::Track);
    let mut sent: Vec<(f64, f64)> = Vec::new();
    let mut arrived_at = None;
    m.step(Some(3.0), 0.0);
    while m.t_s < 30.0 {
        let out = m.step(None, 0.0);
        if let Some(c) = out.command {
            sent.push((m.t_s, c.linear_mps));
        }
        if out.state == "arrived" && arrived_at.is_none() {
            arrived_at = Some(m.t_s);
        }
    }
    let arrived = arrived_at.expect("arrived");
    let last = sent.last().copied().unwrap();
    assert!(
        last.0 <= arrived + lqri_node::task::IDLE_ZERO_S + 0.02,
        "published until {} s, arrived at {arrived} s",
        last.0
    );
    assert_eq!(last.1, 0.0);
    assert!(!sent.iter().any(|(t, _)| *t > arrived + 2.0));
    // A new goal drives again; the IMU falls silent mid-path: zeros for as long as it lasts.
    let here = m.x_m;
    m.step(Some(here + 30.0), 0.0);
    let moving = (0..300).map(|_| m.step(None, 0.0)).last().unwrap();
    assert!(moving.command.is_some_and(|c| c.linear_mps > 0.3), "{moving:?}");
    let silent_from = m.t_s;
    let mut held = Vec::new();
    while m.t_s < silent_from + 5.0 {
        // No IMU: the Mission sends IMU samples only up to now, so stop them by skipping ahead.
        m.next_imu = u64::MAX / 2;
        let out = m.step(None, 0.0);
        if m.t_s > silent_from + 0.6 {
            held.push(out.command);
        }
    }
    assert!(
        held.iter().all(|c| *c == Some(lqri_core::Twist2::default())),
        "{:?}",
        held.iter().find(|c| c.is_none())
    );
}

#[test]
fn the_tick_rate_sets_the_control_period() {
    // `-p ros.tick_hz:=50` used to be refused for controller.lqr.dt_s.
    let mut config = NodeConfig::default();
    config.ros.tick_hz = 50.0;
    config.derive_period().unwrap();
    assert_eq!(config.controller.lqr.dt_s, 0.02);
    config.validate().unwrap();
    // A period set to neither the default nor the tick's is refused, naming what to set.
    config.controller.lqr.dt_s = 0.05;
    let e = config.derive_period().unwrap_err();
    assert_eq!(e.field, "controller.lqr.dt_s");
    assert!(e.allowed.contains("set ros.tick_hz"), "{e}");
}
