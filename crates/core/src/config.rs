//! The controller's configuration: serde structs whose defaults are the paper's values
//! (SPEC §8), with unknown fields rejected and every value validated with its field's name
//! and allowed range.

use serde::{Deserialize, Serialize};

use crate::error::{ConfigError, field_path as join};
use crate::ratio::{RatioConfig, validate_weights};
use crate::regulator::RegulatorConfig;
use crate::schedule::LqrConfig;
use crate::tracking::TrackingConfig;

/// Closed loop (the LQR-I controller) or the paper's open-loop baseline.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Mode {
    /// `V_max` from the integral regulator (eq. 6).
    #[default]
    ClosedLoop,
    /// `V_max = V0` fixed: same path and tracking, no regulator (paper §5's baseline).
    OpenLoop,
}

impl Mode {
    /// The name used in configuration files and reports.
    pub fn as_str(self) -> &'static str {
        match self {
            Mode::ClosedLoop => "closed-loop",
            Mode::OpenLoop => "open-loop",
        }
    }
}

/// Vehicle geometry.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct VehicleConfig {
    /// Track width `w`, m (Jackal: 0.4).
    pub track_width_m: f64,
}

impl Default for VehicleConfig {
    fn default() -> Self {
        Self { track_width_m: 0.4 }
    }
}

/// A body-frame IMU axis.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Axis {
    /// Forward.
    X,
    /// Left.
    Y,
    /// Up (normal to the vehicle's plane; gravity included).
    Z,
}

impl Axis {
    /// Index into `[a_x, a_y, a_z]`.
    pub fn index(self) -> usize {
        match self {
            Axis::X => 0,
            Axis::Y => 1,
            Axis::Z => 2,
        }
    }
}

/// One acceleration signal of the ratio and its spectrum weight `β`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SignalConfig {
    /// Which axis of the linear acceleration.
    pub axis: Axis,
    /// Spectrum weight `β > 0`; the weights of all signals sum to 1.
    pub weight: f64,
}

/// Which IMU signals feed the ratio.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ImuConfig {
    /// Signals combined as `α = Σ βᵢ α⁽ⁱ⁾` (default: `z` alone).
    pub signals: Vec<SignalConfig>,
}

impl Default for ImuConfig {
    fn default() -> Self {
        Self { signals: vec![SignalConfig { axis: Axis::Z, weight: 1.0 }] }
    }
}

/// Limits on how old sensor data may be before the robot is stopped.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct WatchdogConfig {
    /// Largest age of the last good pose, s, before the command goes to zero.
    pub pose_timeout_s: f64,
    /// Largest age of the last good IMU sample, s, before the command goes to zero
    /// (closed loop only: the open loop does not use the IMU).
    pub imu_timeout_s: f64,
}

impl Default for WatchdogConfig {
    fn default() -> Self {
        // The Jackal's own cmd_vel timeout.
        Self { pose_timeout_s: 0.5, imu_timeout_s: 0.5 }
    }
}

/// Everything the LQR-I controller needs.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ControllerConfig {
    /// Closed loop or open-loop baseline.
    pub mode: Mode,
    /// Vehicle geometry.
    pub vehicle: VehicleConfig,
    /// LQR weights, horizon and relinearisation period.
    pub lqr: LqrConfig,
    /// Waypoints and reach tolerance.
    pub tracking: TrackingConfig,
    /// Windowing and spectrum of the high-frequency content ratio.
    pub ratio: RatioConfig,
    /// IMU signals of the ratio.
    pub imu: ImuConfig,
    /// The speed regulator.
    pub regulator: RegulatorConfig,
    /// Sensor timeouts.
    pub watchdog: WatchdogConfig,
}

impl ControllerConfig {
    /// Checks every field, naming the first one at fault as `table.field`.
    pub fn validate(&self) -> Result<(), ConfigError> {
        if !(self.vehicle.track_width_m.is_finite() && self.vehicle.track_width_m > 0.0) {
            return Err(ConfigError::new(
                "vehicle.track_width_m",
                self.vehicle.track_width_m,
                "a finite length above 0 m",
            ));
        }
        self.lqr.validate("lqr")?;
        self.tracking.validate("tracking")?;
        self.ratio.validate("ratio")?;
        let weights: Vec<f64> = self.imu.signals.iter().map(|s| s.weight).collect();
        validate_weights(&weights, "imu.signals.weight")?;
        self.regulator.validate("regulator")?;
        for (name, v) in
            [("pose_timeout_s", self.watchdog.pose_timeout_s), ("imu_timeout_s", self.watchdog.imu_timeout_s)]
        {
            if !(v.is_finite() && v > 0.0) {
                return Err(ConfigError::new(join("watchdog", name), v, "a finite time above 0 s"));
            }
        }
        Ok(())
    }

    /// The configuration as TOML with a comment on every field: what it means, its unit and
    /// where its default comes from. Parsing the text gives `self` back.
    pub fn to_commented_toml(&self) -> String {
        crate::config_text::commented_toml(self)
    }
}
