//! What may change while the node runs, as one value the control loop takes at a tick: the
//! controller's live settings and the node's own. It is `Copy` and holds no heap data, so
//! taking it allocates nothing on the control path.

use lqri_core::{LiveConfig, ValidConfig};

use crate::config::NodeConfig;

/// The parameters that change while the node runs, by their dotted names. Every other one is
/// structural (topics, rates, the window, the model): read-only while running.
pub const LIVE_PARAMETERS: [&str; 16] = [
    "controller.regulator.law",
    "controller.regulator.v0_mps",
    "controller.regulator.v_lim_mps",
    "controller.regulator.r0",
    "controller.regulator.ki",
    "controller.regulator.gain",
    "controller.regulator.slope",
    "controller.regulator.v_min_mps",
    "controller.regulator.windup_headroom_mps",
    "controller.command.max_accel_mps2",
    "controller.command.max_yaw_accel_radps2",
    "controller.watchdog.pose_timeout_s",
    "controller.watchdog.imu_timeout_s",
    "ros.nav2_max_speed_mps",
    "ros.stop_limit_mps",
    "ros.limit_rate_hz",
];

/// Whether the parameter `name` changes while the node runs.
pub fn is_live(name: &str) -> bool {
    LIVE_PARAMETERS.contains(&name)
}

/// The live settings of a validated node configuration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LiveSettings {
    /// The controller's: the regulator, the command's rate limits, the watchdog.
    pub controller: LiveConfig,
    /// Limit mode: Nav2's base speed, m/s.
    pub nav2_max_speed_mps: f64,
    /// Limit mode: the limit published while the robot is held, m/s.
    pub stop_limit_mps: f64,
    /// Limit mode: `SpeedLimit` messages per second.
    pub limit_rate_hz: f64,
}

impl LiveSettings {
    /// The live settings of `config`, whose controller part validated as `valid`.
    pub fn of(config: &NodeConfig, valid: &ValidConfig) -> Self {
        Self {
            controller: LiveConfig::of(valid),
            nav2_max_speed_mps: config.ros.nav2_max_speed_mps,
            stop_limit_mps: config.ros.stop_limit_mps,
            limit_rate_hz: config.ros.limit_rate_hz,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A configuration with the field `name` moved to another valid value.
    fn moved(name: &str) -> NodeConfig {
        let mut c = NodeConfig::default();
        let (r, ros) = (&mut c.controller.regulator, &mut c.ros);
        match name {
            "controller.regulator.law" => r.law = lqri_core::regulator::RegulatorLaw::Paper,
            "controller.regulator.v0_mps" => r.v0_mps = 0.8,
            "controller.regulator.v_lim_mps" => r.v_lim_mps = 1.5,
            "controller.regulator.r0" => r.r0 = 0.05,
            "controller.regulator.ki" => r.ki = 1.0,
            "controller.regulator.gain" => r.gain = 0.5,
            "controller.regulator.slope" => r.slope = 3.0,
            "controller.regulator.v_min_mps" => r.v_min_mps = 0.2,
            "controller.regulator.windup_headroom_mps" => r.windup_headroom_mps = 0.3,
            "controller.command.max_accel_mps2" => c.controller.command.max_accel_mps2 = 2.0,
            "controller.command.max_yaw_accel_radps2" => c.controller.command.max_yaw_accel_radps2 = 2.0,
            "controller.watchdog.pose_timeout_s" => c.controller.watchdog.pose_timeout_s = 0.3,
            "controller.watchdog.imu_timeout_s" => c.controller.watchdog.imu_timeout_s = 0.3,
            "ros.nav2_max_speed_mps" => ros.nav2_max_speed_mps = 0.5,
            "ros.stop_limit_mps" => ros.stop_limit_mps = 0.02,
            "ros.limit_rate_hz" => ros.limit_rate_hz = 5.0,
            other => panic!("no change written for {other}"),
        }
        c
    }

    #[test]
    fn every_live_parameter_reaches_the_live_settings() {
        let base = NodeConfig::default();
        let before = LiveSettings::of(&base, &base.validate().unwrap());
        for name in LIVE_PARAMETERS {
            let c = moved(name);
            let after = LiveSettings::of(&c, &c.validate().unwrap());
            assert_ne!(before, after, "{name} changes nothing the running node takes");
        }
    }
}
