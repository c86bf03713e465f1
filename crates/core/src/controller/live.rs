//! The settings that may change while the controller runs (a set point, a gain, a limit tuned
//! in the field), and how the running controller takes them: from the next tick or window,
//! with its state kept. Everything else (the model, the gain, the windows) is structural: a
//! new controller is built for it.

use crate::config::{CommandConfig, ValidConfig, WatchdogConfig};
use crate::regulator::RegulatorConfig;

use super::LqriController;

/// The live part of a validated configuration. It can only be taken from a [`ValidConfig`],
/// so a running controller is never handed a value that validation would refuse; it holds no
/// heap data, so taking it on the control path allocates nothing.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LiveConfig {
    regulator: RegulatorConfig,
    command: CommandConfig,
    watchdog: WatchdogConfig,
}

impl LiveConfig {
    /// The live settings of `config`.
    pub fn of(config: &ValidConfig) -> Self {
        Self { regulator: config.regulator, command: config.command, watchdog: config.watchdog }
    }

    /// The regulator's settings.
    pub fn regulator(&self) -> &RegulatorConfig {
        &self.regulator
    }
}

impl LqriController {
    /// A new controller on `config` with the live settings `live` from its start: the
    /// regulator starts at the live `V0`, as a node started with them would.
    pub fn restarted(config: &ValidConfig, live: &LiveConfig) -> Self {
        let mut c = Self::new(config);
        c.retune(live);
        c.regulator.reset();
        c.limit_mps = c.target_limit_mps();
        c
    }

    /// Takes new live settings without starting over: the regulator keeps its limit `V_max`
    /// (brought into the new `[V_min, V_lim]`) and goes on from there at the next window with
    /// the new set point, law and gains; the command's rate limits and the watchdog's timeouts
    /// apply from the next tick. A change of `V0` alone moves nothing: `V0` is where a new
    /// controller starts.
    pub fn retune(&mut self, live: &LiveConfig) {
        self.regulator.retune(&live.regulator);
        self.max_accel_mps2 = live.command.max_accel_mps2;
        self.max_yaw_accel_radps2 = live.command.max_yaw_accel_radps2;
        // Data from before the change are judged by the shorter of the two timeouts: raising
        // one while a sensor is silent let the robot drive on its stale data (a 60 s IMU
        // timeout set 1.5 s into a silence drove it at 1 m/s with no IMU).
        self.timeouts = Before {
            imu: self
                .last_good_imu_s
                .map(|t| (t, self.imu_timeout_s.min(self.timeouts.imu_for(t, f64::INFINITY)))),
            pose: self
                .poses
                .last()
                .map(|(t, _)| (t, self.pose_timeout_s.min(self.timeouts.pose_for(t, f64::INFINITY)))),
        };
        self.pose_timeout_s = live.watchdog.pose_timeout_s;
        self.imu_timeout_s = live.watchdog.imu_timeout_s;
    }
}

/// The watchdog's timeouts as they were before a live change, with the stamp of the last
/// sample then: no sample from before a change is fresh for longer than the timeout it came
/// under.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub(super) struct Before {
    imu: Option<(f64, f64)>,
    pose: Option<(f64, f64)>,
}

impl Before {
    /// The IMU timeout for a sample stamped `t_s`, with `now_timeout_s` the current one.
    pub(super) fn imu_for(&self, t_s: f64, now_timeout_s: f64) -> f64 {
        Self::for_sample(self.imu, t_s, now_timeout_s)
    }

    /// The pose timeout for a pose stamped `t_s`.
    pub(super) fn pose_for(&self, t_s: f64, now_timeout_s: f64) -> f64 {
        Self::for_sample(self.pose, t_s, now_timeout_s)
    }

    fn for_sample(before: Option<(f64, f64)>, t_s: f64, now_timeout_s: f64) -> f64 {
        match before {
            Some((last_s, old_s)) if t_s <= last_s => old_s.min(now_timeout_s),
            _ => now_timeout_s,
        }
    }
}
