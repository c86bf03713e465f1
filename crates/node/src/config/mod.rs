//! The node's configuration: ROS 2 wiring apart from the controller's own configuration.

use lqri_core::{ConfigError, ControllerConfig, ValidConfig};
use serde::{Deserialize, Serialize};

mod layers;
mod topics;

pub use layers::is_node_file;
pub use topics::{TOPICS, Topics, resolve_name};

/// What the node does with the controller's output.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum NodeMode {
    /// Track the waypoints and publish the limited command on `cmd_vel`.
    #[default]
    Track,
    /// No tracking: publish `V_max` as a `nav2_msgs/SpeedLimit` for Nav2 to honour.
    Limit,
}

/// The command's message type.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum CmdType {
    /// The distribution's: `ROS_DISTRO` read when the node starts ([`CmdType::resolve`]).
    #[default]
    Auto,
    /// `geometry_msgs/msg/Twist`: what a robot on Humble or Iron takes.
    Twist,
    /// `geometry_msgs/msg/TwistStamped`: what a robot on Jazzy or later takes.
    TwistStamped,
}

/// Distributions whose `diff_drive_controller` and twist_mux take a plain `Twist` (before
/// Jazzy, where ros2_controllers' `use_stamped_vel` defaults to false and then goes away).
const PLAIN_TWIST_DISTROS: [&str; 6] = ["ardent", "bouncy", "crystal", "dashing", "eloquent", "foxy"];
const PLAIN_TWIST_LATER: [&str; 3] = ["galactic", "humble", "iron"];

impl CmdType {
    /// The message type's ROS 2 name.
    pub fn message_name(self) -> &'static str {
        match self {
            CmdType::Auto => "the distribution's command type",
            CmdType::Twist => "geometry_msgs/msg/Twist",
            CmdType::TwistStamped => "geometry_msgs/msg/TwistStamped",
        }
    }

    /// The value the configuration takes for this type.
    pub fn as_str(self) -> &'static str {
        match self {
            CmdType::Auto => "auto",
            CmdType::Twist => "twist",
            CmdType::TwistStamped => "twist-stamped",
        }
    }

    /// The type to publish, with why: `Auto` follows `ros_distro` (the `ROS_DISTRO` of a sourced
    /// ROS 2 shell): Humble, Iron and older take `Twist`, Jazzy and later (and `rolling`, or a
    /// name this table does not know, taken as newer) `TwistStamped`; with no `ROS_DISTRO`,
    /// `Twist`. Any other setting is kept.
    pub fn resolve(self, ros_distro: Option<&str>) -> (CmdType, String) {
        if self != CmdType::Auto {
            return (self, format!("ros.cmd_type = \"{}\"", self.as_str()));
        }
        match ros_distro.map(str::trim).filter(|d| !d.is_empty()) {
            None => (CmdType::Twist, "no ROS_DISTRO set: a Humble robot's type".to_owned()),
            Some(d) => {
                let lower = d.to_ascii_lowercase();
                let plain = PLAIN_TWIST_DISTROS.contains(&lower.as_str())
                    || PLAIN_TWIST_LATER.contains(&lower.as_str());
                let t = if plain { CmdType::Twist } else { CmdType::TwistStamped };
                (t, format!("ROS_DISTRO={d}"))
            }
        }
    }

    /// The other command type, and the setting that picks it.
    pub fn other(self) -> (CmdType, &'static str) {
        match self {
            CmdType::TwistStamped => (CmdType::Twist, "--cmd-type twist (ros.cmd_type = \"twist\")"),
            _ => (CmdType::TwistStamped, "--cmd-type twist-stamped (ros.cmd_type = \"twist-stamped\")"),
        }
    }
}

/// Reliability a subscription asks for.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Reliability {
    /// Best effort: matches reliable and best-effort (sensor data) publishers alike.
    #[default]
    BestEffort,
    /// Reliable: matches reliable publishers only.
    Reliable,
}

pub use lqri_core::J100_TRACK_WIDTH_M;

/// The ROS 2 side of the node.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RosConfig {
    /// Node name.
    pub node_name: String,
    /// Namespace of every relative topic, e.g. `j100_0000` (empty: none).
    pub namespace: String,
    /// Track or limit.
    pub mode: NodeMode,
    /// Message type of the command.
    pub cmd_type: CmdType,
    /// Frame of a `TwistStamped` command.
    pub cmd_frame_id: String,
    /// The `hardware_id` of `/diagnostics` (empty: the namespace, or the node's name when
    /// there is none).
    pub hardware_id: String,
    /// Controller rate on the node's clock, Hz.
    pub tick_hz: f64,
    /// Reliability of the IMU and odometry subscriptions.
    pub sensor_reliability: Reliability,
    /// Limit mode: the limit published while the watchdog holds the robot, m/s. Nav2 reads
    /// a limit of 0 as "no limit", so a stop is a small positive limit.
    pub stop_limit_mps: f64,
    /// Limit mode: `SpeedLimit` messages per second (and on every fall of `V_max`, and every
    /// rise of 5 mm/s).
    pub limit_rate_hz: f64,
    /// Limit mode: the base speed of Nav2's controller, m/s (DWB's `max_speed_xy`, Regulated
    /// Pure Pursuit's `desired_linear_vel`, MPPI's `vx_max`). The published limit stays 1 mm/s
    /// below it: DWB ignores an absolute limit at or above its base speed and keeps the
    /// previous one (after a stop, 0.01 m/s for good), while Regulated Pure Pursuit and MPPI
    /// take a limit above their base speed as a faster speed. The default is nav2_bringup's
    /// DWB `max_speed_xy`; set it to your controller's.
    pub nav2_max_speed_mps: f64,
    /// Follow `/clock` (`rosgraph_msgs/Clock`) instead of the machine's clock, as a ROS 2
    /// node does with the parameter `use_sim_time` (Gazebo, `ros2 bag play --clock`). The
    /// node ticks as simulated time advances and waits while it stands still.
    pub use_sim_time: bool,
    /// Topics.
    pub topics: Topics,
}

impl Default for RosConfig {
    fn default() -> Self {
        Self {
            node_name: "lqri".into(),
            namespace: String::new(),
            mode: NodeMode::Track,
            cmd_type: CmdType::Auto,
            cmd_frame_id: "base_link".into(),
            hardware_id: String::new(),
            tick_hz: 100.0,
            sensor_reliability: Reliability::BestEffort,
            stop_limit_mps: 0.01,
            limit_rate_hz: 10.0,
            nav2_max_speed_mps: 0.26,
            use_sim_time: false,
            topics: Topics::default(),
        }
    }
}

/// The node's whole configuration file: `[ros]` and `[controller]` (the tables of
/// `lqri config --print-default` under `controller.`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct NodeConfig {
    /// ROS 2 wiring.
    pub ros: RosConfig,
    /// The controller.
    pub controller: ControllerConfig,
}

impl Default for NodeConfig {
    /// A stock J100: its topics, and its effective track width in the controller. No
    /// waypoint: the node holds the robot until a goal comes (`lqri/goal`, or `--goal`).
    fn default() -> Self {
        let mut controller = ControllerConfig {
            vehicle: lqri_core::config::VehicleConfig::j100(),
            ..ControllerConfig::default()
        };
        controller.tracking.waypoints = Vec::new();
        Self { ros: RosConfig::default(), controller }
    }
}

impl NodeConfig {
    /// Sets the controller's discretisation period from the node's tick: in a node the control
    /// period has one home, `ros.tick_hz` (`-p ros.tick_hz:=50` used to be refused for
    /// `controller.lqr.dt_s`). A `dt_s` set to neither the library's default nor the tick's
    /// period is refused, naming the field to set instead.
    pub fn derive_period(&mut self) -> Result<(), ConfigError> {
        let r = self.ros.tick_hz;
        if !(r.is_finite() && r > 0.0) {
            return Ok(()); // `validate` names the tick.
        }
        let (tick_s, dt_s) = (1.0 / r, self.controller.lqr.dt_s);
        let default_s = ControllerConfig::default().lqr.dt_s;
        let close = |a: f64, b: f64| (a - b).abs() <= 1e-9 * b.max(1.0);
        if !close(dt_s, tick_s) && !close(dt_s, default_s) {
            return Err(ConfigError::new(
                "controller.lqr.dt_s",
                dt_s,
                format!(
                    "only 1/ros.tick_hz (now {tick_s} s): in a node the tick sets it; set ros.tick_hz instead"
                ),
            ));
        }
        self.controller.lqr.dt_s = tick_s;
        Ok(())
    }

    /// Checks every field, naming the first at fault; the controller's part validated is what
    /// the controller is built from.
    pub fn validate(&self) -> Result<ValidConfig, ConfigError> {
        self.validate_rates()?;
        self.validate_names()?;
        self.controller.validate().map_err(|e| ConfigError { field: format!("controller.{}", e.field), ..e })
    }

    /// The node's rates and limits, and the controller settings that must agree with them.
    fn validate_rates(&self) -> Result<(), ConfigError> {
        let r = &self.ros;
        if r.mode == NodeMode::Track && !r.topics.speed_limit_in.is_empty() {
            return Err(ConfigError::new(
                "ros.topics.speed_limit_in",
                &r.topics.speed_limit_in,
                "empty in track mode: another source's speed limit is combined in limit mode only",
            ));
        }
        if !(r.tick_hz.is_finite() && (1.0..=1000.0).contains(&r.tick_hz)) {
            return Err(ConfigError::new("ros.tick_hz", r.tick_hz, "[1, 1000] Hz"));
        }
        // At least a millimetre a second: 5e-324 (a denormal) was taken, a limit that a
        // controller's arithmetic (a percentage, a division) can round to 0, Nav2's no limit.
        if !(r.stop_limit_mps.is_finite() && (0.001..=0.1).contains(&r.stop_limit_mps)) {
            return Err(ConfigError::new(
                "ros.stop_limit_mps",
                r.stop_limit_mps,
                "[0.001, 0.1] m/s (0 is no limit in Nav2)",
            ));
        }
        if !(r.limit_rate_hz.is_finite() && r.limit_rate_hz > 0.0 && r.limit_rate_hz <= r.tick_hz) {
            return Err(ConfigError::new("ros.limit_rate_hz", r.limit_rate_hz, "(0, ros.tick_hz] Hz"));
        }
        if !(r.nav2_max_speed_mps.is_finite() && (0.05..=20.0).contains(&r.nav2_max_speed_mps)) {
            return Err(ConfigError::new("ros.nav2_max_speed_mps", r.nav2_max_speed_mps, "[0.05, 20] m/s"));
        }
        // The controller's clock is the node's tick: its discretisation and rate limits assume
        // it, the watchdog needs a few ticks per timeout, and the IMU's queue holds 64 samples
        // a tick.
        let c = &self.controller;
        let tick_s = 1.0 / r.tick_hz;
        if (c.lqr.dt_s - tick_s).abs() > 1e-9 * tick_s.max(1.0) {
            return Err(ConfigError::new(
                "controller.lqr.dt_s",
                c.lqr.dt_s,
                format!("the node's tick, 1/ros.tick_hz = {tick_s} s"),
            ));
        }
        // Named as the timeout's error: the tick is structural, the timeout the setting a user
        // turns (live, even).
        for (field, timeout) in [
            ("controller.watchdog.pose_timeout_s", c.watchdog.pose_timeout_s),
            ("controller.watchdog.imu_timeout_s", c.watchdog.imu_timeout_s),
        ] {
            if r.tick_hz * timeout < 2.0 {
                return Err(ConfigError::new(
                    field,
                    timeout,
                    format!(
                        "at least two ticks of ros.tick_hz = {} Hz: {} s or more",
                        r.tick_hz,
                        2.0 / r.tick_hz
                    ),
                ));
            }
        }
        if c.ratio.fs_hz / r.tick_hz > 32.0 {
            return Err(ConfigError::new(
                "controller.ratio.fs_hz",
                c.ratio.fs_hz,
                format!(
                    "at most 32 IMU samples a tick: {} Hz at ros.tick_hz = {} Hz",
                    32.0 * r.tick_hz,
                    r.tick_hz
                ),
            ));
        }
        Ok(())
    }

    /// The `hardware_id` `/diagnostics` reports: the setting, else the namespace, else the
    /// node's name.
    pub fn hardware_id(&self) -> &str {
        let ns = self.ros.namespace.trim_matches('/');
        if !self.ros.hardware_id.is_empty() {
            &self.ros.hardware_id
        } else if !ns.is_empty() {
            ns
        } else {
            &self.ros.node_name
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn topics_resolve_under_the_namespace() {
        let mut c = NodeConfig::default();
        assert_eq!(c.resolve(&c.ros.topics.imu), "/platform/sensors/imu_0/data");
        c.ros.namespace = "j100_0042".into();
        assert_eq!(c.resolve(&c.ros.topics.odom), "/j100_0042/platform/odom/filtered");
        assert_eq!(c.resolve("/diagnostics"), "/diagnostics");
        c.validate().unwrap();
    }

    #[test]
    fn the_defaults_are_a_stock_j100s() {
        // Clearpath's J100 on its ROS 2 stack (clearpath_robot's launch generator, its
        // twist_mux and control configurations): the names a node must find there.
        let mut c = NodeConfig::default();
        c.ros.namespace = "j100_0000".into();
        assert_eq!(c.resolve(&c.ros.topics.imu), "/j100_0000/platform/sensors/imu_0/data");
        assert_eq!(c.resolve(&c.ros.topics.odom), "/j100_0000/platform/odom/filtered");
        assert_eq!(c.resolve(&c.ros.topics.cmd_vel), "/j100_0000/cmd_vel");
        assert_eq!(c.resolve(&c.ros.topics.speed_limit), "/j100_0000/speed_limit");
        assert_eq!(c.resolve(&c.ros.topics.goal), "/j100_0000/lqri/goal");
        assert_eq!(c.resolve(&c.ros.topics.diagnostics), "/diagnostics");
        assert_eq!(c.resolve(&c.ros.topics.clock), "/clock");
        assert_eq!(c.ros.node_name, "lqri");
        assert!((c.controller.vehicle.track_width_m - 0.563385).abs() < 1e-12);
        // Nowhere to drive until a goal comes.
        assert!(c.controller.tracking.waypoints.is_empty());
        c.validate().unwrap();
    }

    #[test]
    fn the_command_type_follows_the_distribution() {
        for (distro, want) in [
            (Some("jazzy"), CmdType::TwistStamped),
            (Some("kilted"), CmdType::TwistStamped),
            (Some("rolling"), CmdType::TwistStamped),
            (Some("Humble"), CmdType::Twist),
            (Some("iron"), CmdType::Twist),
            (Some("foxy"), CmdType::Twist),
            (Some(""), CmdType::Twist),
            (None, CmdType::Twist),
        ] {
            assert_eq!(CmdType::Auto.resolve(distro).0, want, "{distro:?}");
        }
        // A setting wins over the distribution.
        assert_eq!(CmdType::Twist.resolve(Some("jazzy")).0, CmdType::Twist);
        assert_eq!(CmdType::TwistStamped.resolve(Some("humble")).0, CmdType::TwistStamped);
        assert_eq!(NodeConfig::default().ros.cmd_type, CmdType::Auto);
    }

    #[test]
    fn the_hardware_id_is_the_robots_namespace() {
        let mut c = NodeConfig::default();
        assert_eq!(c.hardware_id(), "lqri");
        c.ros.namespace = "/j100_0042".into();
        assert_eq!(c.hardware_id(), "j100_0042");
        c.ros.hardware_id = "jackal-7".into();
        assert_eq!(c.hardware_id(), "jackal-7");
    }

    #[test]
    fn bad_fields_are_named() {
        let mut c = NodeConfig::default();
        c.ros.namespace = "9lives".into();
        assert_eq!(c.validate().unwrap_err().field, "ros.namespace");
        let mut c = NodeConfig::default();
        c.ros.stop_limit_mps = 0.0;
        assert_eq!(c.validate().unwrap_err().field, "ros.stop_limit_mps");
        c.ros.stop_limit_mps = 5e-324;
        assert_eq!(c.validate().unwrap_err().field, "ros.stop_limit_mps");
        let mut c = NodeConfig::default();
        c.controller.regulator.ki = f64::NAN;
        assert!(c.validate().unwrap_err().field.starts_with("controller.regulator"));
        let text =
            "[ros]\nmode = \"limit\"\ncmd_type = \"twist-stamped\"\n[controller.regulator]\nr0 = 0.05\n";
        let c: NodeConfig = toml::from_str(text).unwrap();
        assert_eq!(
            (c.ros.mode, c.ros.cmd_type, c.controller.regulator.r0),
            (NodeMode::Limit, CmdType::TwistStamped, 0.05)
        );
        assert!(toml::from_str::<NodeConfig>("[ros]\ntopic = 1\n").is_err());
    }

    #[test]
    fn names_ros_would_refuse_are_refused_here() {
        let mut c = NodeConfig::default();
        c.ros.node_name = "1lqri".into();
        assert_eq!(c.validate().unwrap_err().field, "ros.node_name");
        let mut c = NodeConfig::default();
        c.ros.topics.status = "lqri/status/".into();
        assert_eq!(c.validate().unwrap_err().field, "ros.topics.status");
        // The command published on the IMU's topic, once relative and once absolute.
        let mut c = NodeConfig::default();
        c.ros.namespace = "j100_0042".into();
        c.ros.topics.cmd_vel = format!("/j100_0042/{}", c.ros.topics.imu);
        let e = c.validate().unwrap_err();
        assert_eq!(e.field, "ros.topics.cmd_vel");
        assert!(e.allowed.contains("ros.topics.imu is /j100_0042/"), "{e}");
        let mut c = NodeConfig::default();
        c.ros.namespace = "n".repeat(240);
        assert!(c.validate().unwrap_err().allowed.contains("at most 247 characters"));
    }
}
