//! The test bench of the node's task: a robot stepped through it on a mock clock.
// A test file: clippy.toml lets tests unwrap and index, and this marks its helpers as tests
// too (clippy counts only `#[test]` functions and `cfg(test)` items: rust-clippy#13981).
#![cfg(test)]
#![allow(dead_code)]

use lqri_core::{ControllerConfig, Pose2};
use lqri_node::graph::OutputMatch;
use lqri_node::live::LiveSettings;
use lqri_node::task::{GoalMsg, ImuMsg, Inputs, NodeTask, OdomMsg, Outputs};
use lqri_node::{NodeConfig, NodeMode};
use std::f64::consts::TAU;

pub const G: f64 = 9.80665;
pub const TICK_S: f64 = 0.01;

/// A robot driving straight at `speed_mps`, its 60 Hz IMU shaken at 15 Hz with an amplitude
/// `vibration(t)` m/s², stepped through the task at 100 Hz. The IMU's stamps run on a clock
/// 1000 s ahead of the node's.
pub struct Bench {
    pub task: NodeTask,
    pub t_s: f64,
    pub next_imu: u64,
    pub gravity: f64,
    pub imu_on: bool,
    /// Live settings for the next step to take.
    pub live: Option<LiveSettings>,
    /// What discovery says of the output, every step.
    pub output: OutputMatch,
    /// The IMU sends no stamps.
    pub unstamped: bool,
    /// The odometry's frame.
    pub frame: &'static str,
    /// Added to the odometry's x, m (a jump, or a reset of the odometry).
    pub pose_offset_m: f64,
    /// The IMU's stamps are off by up to this many periods (a hash of the sample's number,
    /// the same on every run); the samples themselves are the regular ones.
    pub stamp_jitter_periods: f64,
}

impl Bench {
    pub fn new(config: &NodeConfig) -> Self {
        Self {
            task: NodeTask::new(config).expect("valid"),
            t_s: 0.0,
            next_imu: 0,
            gravity: G,
            imu_on: true,
            live: None,
            output: OutputMatch::Matched,
            unstamped: false,
            frame: "odom",
            pose_offset_m: 0.0,
            stamp_jitter_periods: 0.0,
        }
    }

    pub fn step(&mut self, speed_mps: f64, vibration: impl Fn(f64) -> f64) -> Outputs {
        self.step_with_goal(speed_mps, vibration, None)
    }

    /// A step whose odometry is in `odom`, with a goal if one is given.
    pub fn step_with_goal(
        &mut self,
        speed_mps: f64,
        vibration: impl Fn(f64) -> f64,
        goal: Option<GoalMsg<'_>>,
    ) -> Outputs {
        let mut imu = vec![];
        while self.next_imu as f64 / 60.0 <= self.t_s {
            let ts = self.next_imu as f64 / 60.0;
            if self.imu_on {
                let z = self.gravity + vibration(ts) * (TAU * 15.0 * ts).sin();
                let jitter_s = self.stamp_jitter_periods * spread(self.next_imu) / 60.0;
                let stamp_s = if self.unstamped { 0.0 } else { 1000.0 + ts + jitter_s };
                imu.push(ImuMsg { stamp_s, accel_mps2: [0.0, 0.0, z] });
            }
            self.next_imu += 1;
        }
        let odom = [OdomMsg {
            stamp_s: 1000.0 + self.t_s,
            pose: Pose2::new(speed_mps * self.t_s + self.pose_offset_m, 0.0, 0.0),
            speed_mps,
        }];
        let inputs = Inputs {
            imu: &imu,
            odom: &odom,
            odom_frame: Some(self.frame),
            goal,
            live: self.live.take(),
            output: self.output,
            ..Inputs::default()
        };
        let out = self.task.step(self.t_s, &inputs);
        self.t_s += TICK_S;
        out
    }
}

/// A number in [−1, 1) from `k` (splitmix64's finaliser): jitter that is the same on every run.
fn spread(k: u64) -> f64 {
    let mut z = k.wrapping_add(1).wrapping_mul(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    2.0 * ((z ^ (z >> 31)) as f64 / (u64::MAX as f64 + 1.0)) - 1.0
}

pub fn node(controller: ControllerConfig, mode: NodeMode) -> NodeConfig {
    let mut config = NodeConfig { controller, ..NodeConfig::default() };
    config.ros.mode = mode;
    // A Nav2 whose base speed is above every limit here, so the cap plays no part.
    config.ros.nav2_max_speed_mps = 2.5;
    config.controller.tracking.waypoints = vec![[100.0, 0.0]];
    config
}
