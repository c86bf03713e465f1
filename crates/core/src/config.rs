//! The controller's configuration: serde structs with unknown fields rejected and every value
//! validated with its field's name and allowed range. The defaults are the robot's: the
//! paper's values (SPEC §8) plus a floor and anti-windup on the regulator, a lookahead, a
//! faster relinearisation and rate limits on the command; [`ControllerConfig::paper`] is the
//! paper's alone.

use serde::{Deserialize, Serialize};

use crate::error::{ConfigError, field_path as join};
use crate::lqr::LqrWeights;
use crate::model::DiffDrive;
use crate::ratio::{RatioConfig, validate_weights};
use crate::regulator::RegulatorConfig;
use crate::schedule::{GainPath, LqrConfig, gain_for};
use crate::tracking::TrackingConfig;

/// Standard gravity, m/s² (the value a `sensor_msgs/Imu` driver that removes gravity takes
/// out).
pub const STANDARD_GRAVITY_MPS2: f64 = 9.80665;

/// Closed loop (the LQR-I controller) or the paper's open-loop baseline.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Default, Serialize, Deserialize)]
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
    /// Track width `w`, m, in `[0.05, 20]` (the paper's Jackal: 0.4, the default).
    pub track_width_m: f64,
}

impl Default for VehicleConfig {
    fn default() -> Self {
        Self { track_width_m: 0.4 }
    }
}

/// A stock J100's (Jackal's) track width for the controller's model, m: the
/// `wheel_separation` of Clearpath's J100 controller configuration, 0.37559 m, times its
/// `wheel_separation_multiplier`, 1.5 (clearpath_control/config/j100/control.yaml). The
/// robot's diff_drive_controller turns the command's yaw rate into wheel speeds with this
/// effective width (a skid-steer robot scrubs, so it turns as if its wheels were further
/// apart), and the controller must use the same one for its wheel-speed limit to bound the
/// wheels the robot actually drives. The node's default; the paper's 0.4 is the core's.
pub const J100_TRACK_WIDTH_M: f64 = 0.37559 * 1.5;

impl VehicleConfig {
    /// A stock J100 on Clearpath's ROS 2 stack ([`J100_TRACK_WIDTH_M`]).
    pub fn j100() -> Self {
        Self { track_width_m: J100_TRACK_WIDTH_M }
    }
}

impl VehicleConfig {
    /// Checks the track width; `prefix` is the table it sits in (e.g. `"vehicle"`).
    pub fn validate(&self, prefix: &str) -> Result<(), ConfigError> {
        let w = self.track_width_m;
        if !(w.is_finite() && (0.05..=20.0).contains(&w)) {
            return Err(ConfigError::new(
                crate::error::field_path(prefix, "track_width_m"),
                w,
                "[0.05, 20] m",
            ));
        }
        Ok(())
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
    /// This axis's component of `[a_x, a_y, a_z]`.
    pub fn of(self, accel: [f64; 3]) -> f64 {
        let [x, y, z] = accel;
        match self {
            Axis::X => x,
            Axis::Y => y,
            Axis::Z => z,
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

/// Whether the IMU driver's linear acceleration includes gravity.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Gravity {
    /// Raw accelerometer output, about +g on the vertical axis at rest (REP 145; the
    /// paper's ratio keeps gravity's DC).
    #[default]
    Included,
    /// Gravity removed by the driver: the controller adds `g` back on the z axis before the
    /// ratio.
    Removed,
}

impl Gravity {
    /// The name used in configuration files.
    pub fn as_str(self) -> &'static str {
        match self {
            Gravity::Included => "included",
            Gravity::Removed => "removed",
        }
    }
}

/// Which IMU signals feed the ratio, and what the driver publishes.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ImuConfig {
    /// Signals combined as `α = Σ βᵢ α⁽ⁱ⁾`, one per axis at most (default: `z` alone).
    pub signals: Vec<SignalConfig>,
    /// Whether the driver's linear acceleration includes gravity. Every window's mean vertical
    /// acceleration is checked against it: one that contradicts it stops the robot.
    pub gravity: Gravity,
    /// The accelerometer's range, m/s², in `(0, 10000]`: a reading beyond it on any axis is
    /// no measurement (rejected, counted, its window dropped), and one at it is clipped (the
    /// window is taken as rougher than the set point at once). The default is ±16 g, the
    /// largest range of common MEMS accelerometers.
    pub range_mps2: f64,
}

/// The default accelerometer range, m/s²: ±16 g.
pub const DEFAULT_IMU_RANGE_MPS2: f64 = 16.0 * STANDARD_GRAVITY_MPS2;

impl Default for ImuConfig {
    fn default() -> Self {
        Self {
            signals: vec![SignalConfig { axis: Axis::Z, weight: 1.0 }],
            gravity: Gravity::Included,
            range_mps2: DEFAULT_IMU_RANGE_MPS2,
        }
    }
}

/// Limits on how fast the command may change (against controller-induced vibration: the
/// paper's conclusion). `inf` is no limit (the paper).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CommandConfig {
    /// Largest change of the forward speed command, and of the speed limit it is held to,
    /// m/s²; at least 0.1 (`inf`: no limit). A stop (watchdog, fault) is never slowed by it.
    pub max_accel_mps2: f64,
    /// Largest change of the yaw-rate command, rad/s²; at least 0.1 (`inf`: no limit).
    pub max_yaw_accel_radps2: f64,
}

impl Default for CommandConfig {
    fn default() -> Self {
        // Well within a Jackal's own limits (the simulator's preset: 10 m/s² of traction),
        // gentle for a payload.
        Self { max_accel_mps2: 1.0, max_yaw_accel_radps2: 3.0 }
    }
}

impl CommandConfig {
    /// No limits: the command follows the LQR and eq. 7 at once (the paper).
    pub fn paper() -> Self {
        Self { max_accel_mps2: f64::INFINITY, max_yaw_accel_radps2: f64::INFINITY }
    }
}

/// Limits on how old sensor data may be before the robot is stopped.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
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
    /// Rate limits on the command.
    pub command: CommandConfig,
}

/// Headings at which validation computes the gain, rad: the gain depends on the heading
/// only through `B(θ0)`, so these cover every quadrant and both axes.
const CHECK_HEADINGS_RAD: [f64; 8] = {
    use std::f64::consts::{FRAC_PI_2, FRAC_PI_4, PI};
    [0.0, FRAC_PI_4, FRAC_PI_2, 3.0 * FRAC_PI_4, PI, -3.0 * FRAC_PI_4, -FRAC_PI_2, -FRAC_PI_4]
};

impl ControllerConfig {
    /// The paper's controller (SPEC §2–8): its regulator with no floor and no anti-windup,
    /// each waypoint the target itself, a gain relinearised every 5 s, no limit on how fast
    /// the command changes. The
    /// paper's experiments run with it; [`ControllerConfig::default`] is the robot's.
    pub fn paper() -> Self {
        Self {
            lqr: LqrConfig::paper(),
            tracking: TrackingConfig::paper(),
            regulator: RegulatorConfig::paper(),
            command: CommandConfig::paper(),
            ..Self::default()
        }
    }

    /// Checks every field, naming the first one at fault as `table.field`, and computes the
    /// gain at every quadrant's heading: what passes can be run. The result is what the
    /// controller is built from.
    pub fn validate(&self) -> Result<ValidConfig, ConfigError> {
        self.vehicle.validate("vehicle")?;
        let w = self.vehicle.track_width_m;
        self.lqr.validate("lqr")?;
        self.tracking.validate("tracking")?;
        self.ratio.validate("ratio")?;
        self.validate_signals()?;
        let range = self.imu.range_mps2;
        if !(range.is_finite() && range > 0.0 && range <= 1e4) {
            return Err(ConfigError::new("imu.range_mps2", range, "(0, 10000] m/s²"));
        }
        self.regulator.validate_for("regulator", self.ratio.measure)?;
        for (name, v) in
            [("pose_timeout_s", self.watchdog.pose_timeout_s), ("imu_timeout_s", self.watchdog.imu_timeout_s)]
        {
            if !(v.is_finite() && v > 0.0 && v <= 60.0) {
                return Err(ConfigError::new(join("watchdog", name), v, "(0, 60] s"));
            }
        }
        for (name, v) in [
            ("max_accel_mps2", self.command.max_accel_mps2),
            ("max_yaw_accel_radps2", self.command.max_yaw_accel_radps2),
        ] {
            if v.is_nan() || v < 0.1 {
                return Err(ConfigError::new(join("command", name), v, "at least 0.1 (inf: no limit)"));
            }
        }
        let model =
            DiffDrive::new(w).map_err(|e| ConfigError::new("vehicle.track_width_m", w, e.to_string()))?;
        let weights = self.lqr.weights("lqr")?;
        // On the rotated path every heading's gain is K(0) rotated: finite, and acting on
        // position, where K(0) is.
        let path = self.lqr.gain_path();
        let headings = match path {
            GainPath::Rotated => &CHECK_HEADINGS_RAD[..1],
            GainPath::Resolved => &CHECK_HEADINGS_RAD[..],
        };
        let mut k0 = None;
        for &theta in headings {
            let checked = gain_for(&model, &weights, self.lqr.horizon, self.lqr.dt_s, theta)
                .map_err(|e| e.to_string())
                .and_then(|k| {
                    if !k.iter().all(|v| v.is_finite()) {
                        Err("a non-finite gain".into())
                    } else if k.columns(0, 2).iter().all(|v| v.abs() < 1e-9) {
                        // No weight on position: the robot would never move, and say "tracking".
                        Err("a gain with no term on position".into())
                    } else {
                        Ok(k)
                    }
                });
            match checked {
                Ok(k) => k0 = k0.or(Some(k)),
                Err(why) => {
                    return Err(ConfigError::new(
                        "lqr.q",
                        format!(
                            "{:?} with lqr.r = {:?} ({why} at heading {theta} rad)",
                            self.lqr.q, self.lqr.r
                        ),
                        "weights whose finite-horizon gain is finite, and acts on position, at every heading",
                    ));
                }
            }
        }
        let k0 = k0.filter(|_| path == GainPath::Rotated);
        Ok(ValidConfig { config: self.clone(), model, weights, k0 })
    }

    fn validate_signals(&self) -> Result<(), ConfigError> {
        let signals = &self.imu.signals;
        if signals.is_empty() || signals.len() > 3 {
            return Err(ConfigError::new(
                "imu.signals",
                format!("{} signals", signals.len()),
                "one to three signals, one per axis",
            ));
        }
        for (i, s) in signals.iter().enumerate() {
            if signals.iter().take(i).any(|other| other.axis == s.axis) {
                return Err(ConfigError::new(
                    format!("imu.signals[{i}].axis"),
                    format!("{:?}", s.axis).to_lowercase(),
                    "an axis not already listed",
                ));
            }
        }
        crate::measure::check_fits(self)?;
        let weights: Vec<f64> = signals.iter().map(|s| s.weight).collect();
        validate_weights(&weights, "imu.signals.weight")
    }

    /// The configuration as TOML with a comment on every field: what it means, its unit and
    /// where its default comes from. Parsing the text gives `self` back.
    pub fn to_commented_toml(&self) -> String {
        crate::config_text::commented_toml(self)
    }

    /// Every field's dotted name (`regulator.r0`) with what it means, its unit and its range,
    /// as the commented file says them.
    pub fn field_docs() -> impl Iterator<Item = (String, &'static str)> {
        crate::config_text::field_docs()
    }
}

/// A configuration that passed [`ControllerConfig::validate`]: the only way to build a
/// controller, so that no setting it holds can fail or panic at run time.
#[derive(Debug, Clone)]
pub struct ValidConfig {
    config: ControllerConfig,
    pub(crate) model: DiffDrive,
    pub(crate) weights: LqrWeights<3, 2>,
    /// `K(0)` where the gain is rotated ([`GainPath::Rotated`]).
    pub(crate) k0: Option<nalgebra::Matrix2x3<f64>>,
}

impl ValidConfig {
    /// The settings.
    pub fn get(&self) -> &ControllerConfig {
        &self.config
    }
}

impl std::ops::Deref for ValidConfig {
    type Target = ControllerConfig;

    fn deref(&self) -> &ControllerConfig {
        &self.config
    }
}
