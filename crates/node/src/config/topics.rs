//! The node's topics: their names, how they resolve under the namespace, and the rules rmw
//! holds names to.

use lqri_core::ConfigError;
use serde::{Deserialize, Serialize};

use super::NodeConfig;

/// Topic names, relative to the namespace (a leading `/` makes one absolute).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Topics {
    /// `sensor_msgs/Imu` in.
    pub imu: String,
    /// `nav_msgs/Odometry` in.
    pub odom: String,
    /// `geometry_msgs/PoseStamped` goals in, in the odometry's frame.
    pub goal: String,
    /// The command out.
    pub cmd_vel: String,
    /// `nav2_msgs/SpeedLimit` out (limit mode).
    pub speed_limit: String,
    /// `nav2_msgs/SpeedLimit` in (limit mode), from another source such as Nav2's speed
    /// filter remapped here: the node publishes the lower of its own and this one. Empty:
    /// none.
    pub speed_limit_in: String,
    /// `lqri_msgs/Status` out.
    pub status: String,
    /// `std_msgs/Float64` out: the measure (`r`, or `a_w`) of each completed window.
    pub ratio: String,
    /// `std_msgs/Float64` out: the vertical `a_w` of each completed window, m/s² (ISO 2631-1,
    /// Wk), whichever the measure.
    pub comfort: String,
    /// `std_msgs/Float64` out: `V_max`, m/s, every tick.
    pub v_max: String,
    /// `diagnostic_msgs/DiagnosticArray` out, once a second.
    pub diagnostics: String,
    /// `rosgraph_msgs/Clock` in, with `ros.use_sim_time`.
    pub clock: String,
}

impl Default for Topics {
    fn default() -> Self {
        // A stock Clearpath J100's topics under its namespace: the platform IMU is
        // `platform/sensors/imu_0/data` (the output of the imu_filter_madgwick node that
        // clearpath_generator_robot's launch generator starts for the J100;
        // `sensors/imu_0` is the first add-on IMU), the EKF's odometry is
        // `platform/odom/filtered`, and `cmd_vel` is the external input of Clearpath's
        // twist_mux (clearpath_control/config/twist_mux.yaml). The goal is the node's own:
        // Nav2's bt_navigator subscribes to `goal_pose`.
        Self {
            imu: "platform/sensors/imu_0/data".into(),
            odom: "platform/odom/filtered".into(),
            goal: "lqri/goal".into(),
            cmd_vel: "cmd_vel".into(),
            speed_limit: "speed_limit".into(),
            speed_limit_in: String::new(),
            status: "lqri/status".into(),
            ratio: "lqri/ratio".into(),
            comfort: "lqri/comfort".into(),
            v_max: "lqri/v_max".into(),
            diagnostics: "/diagnostics".into(),
            clock: "/clock".into(),
        }
    }
}

/// How many topics the node has ([`NodeConfig::topics`]).
pub const TOPICS: usize = 12;

impl NodeConfig {
    /// The node's topics by field name (under `ros.topics`).
    pub fn topics(&self) -> [(&'static str, &str); TOPICS] {
        let t = &self.ros.topics;
        [
            ("imu", t.imu.as_str()),
            ("odom", t.odom.as_str()),
            ("goal", t.goal.as_str()),
            ("cmd_vel", t.cmd_vel.as_str()),
            ("speed_limit", t.speed_limit.as_str()),
            ("speed_limit_in", t.speed_limit_in.as_str()),
            ("status", t.status.as_str()),
            ("ratio", t.ratio.as_str()),
            ("comfort", t.comfort.as_str()),
            ("v_max", t.v_max.as_str()),
            ("diagnostics", t.diagnostics.as_str()),
            ("clock", t.clock.as_str()),
        ]
    }

    /// The node's topics by field name, mutable (for remapping).
    pub fn topics_mut(&mut self) -> [(&'static str, &mut String); TOPICS] {
        let t = &mut self.ros.topics;
        [
            ("imu", &mut t.imu),
            ("odom", &mut t.odom),
            ("goal", &mut t.goal),
            ("cmd_vel", &mut t.cmd_vel),
            ("speed_limit", &mut t.speed_limit),
            ("speed_limit_in", &mut t.speed_limit_in),
            ("status", &mut t.status),
            ("ratio", &mut t.ratio),
            ("comfort", &mut t.comfort),
            ("v_max", &mut t.v_max),
            ("diagnostics", &mut t.diagnostics),
            ("clock", &mut t.clock),
        ]
    }

    /// The node's name, namespace and topics, by the rules rmw applies to them.
    pub(super) fn validate_names(&self) -> Result<(), ConfigError> {
        let r = &self.ros;
        // rmw's node name rule: letters, digits and _, not starting with a digit.
        if r.node_name.is_empty()
            || r.node_name.len() > 255
            || !r.node_name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_')
            || r.node_name.starts_with(|c: char| c.is_ascii_digit())
        {
            return Err(ConfigError::new(
                "ros.node_name",
                &r.node_name,
                "letters, digits and _, not starting with a digit, at most 255 of them (rmw's limit)",
            ));
        }
        // The one optional topic is left out when empty.
        let named = std::iter::once(("namespace".to_owned(), r.namespace.as_str())).chain(
            self.topics()
                .into_iter()
                .filter(|(f, n)| !(*f == "speed_limit_in" && n.is_empty()))
                .map(|(f, n)| (format!("topics.{f}"), n)),
        );
        for (field, name) in named {
            let ok = name.split('/').filter(|p| !p.is_empty()).all(|p| {
                p.chars().all(|c| c.is_ascii_alphanumeric() || c == '_')
                    && !p.starts_with(|c: char| c.is_ascii_digit())
            }) && !name.contains("//")
                && (field == "namespace" || (!name.trim_matches('/').is_empty() && !name.ends_with('/')));
            if !ok {
                return Err(ConfigError::new(
                    format!("ros.{field}"),
                    name,
                    "ROS names: segments of letters, digits and _, not starting with a digit, separated by /",
                ));
            }
        }
        let topics: Vec<(&str, &str)> = self.topics().into_iter().filter(|(_, n)| !n.is_empty()).collect();
        for (i, (field, name)) in topics.iter().enumerate() {
            // rmw refuses a full topic name over RMW_TOPIC_MAX_NAME_LENGTH = 255 − 8 characters
            // (8 reserved for the DDS prefixes; rmw/validate_full_topic_name.h).
            let full = self.resolve(name);
            if full.len() > 247 {
                return Err(ConfigError::new(
                    format!("ros.topics.{field}"),
                    format!("{} characters under the namespace", full.len()),
                    "a full topic name of at most 247 characters (namespace included)",
                ));
            }
            // Topics every ROS 2 node shares, of a fixed type: /diagnostics remapped onto
            // /rosout was taken, and its DiagnosticArray published where every node's log goes.
            if let Some((_, kind, _)) =
                RESERVED_TOPICS.iter().find(|(n, _, owner)| *n == full && *owner != Some(*field))
            {
                return Err(ConfigError::new(
                    format!("ros.topics.{field}"),
                    *name,
                    format!("a topic of its own, not {full} (every node's {kind})"),
                ));
            }
            // One name for two of the node's topics would join a publisher and a subscriber,
            // or two message types, on one topic.
            if let Some((other, _)) = topics.iter().take(i).find(|(_, n)| self.resolve(n) == full) {
                return Err(ConfigError::new(
                    format!("ros.topics.{field}"),
                    *name,
                    format!("a topic of its own: ros.topics.{other} is {full}"),
                ));
            }
        }
        Ok(())
    }

    /// The full name of `topic` under the namespace: `/ns/topic`, or `topic` itself when it
    /// is absolute.
    pub fn resolve(&self, topic: &str) -> String {
        resolve_name(&self.ros.namespace, topic)
    }
}

/// Topics of a fixed type that every ROS 2 node, or tf2, shares: none of the node's own may be
/// one of them, but for the field that is that topic (the clock it reads, the diagnostics it
/// publishes). `-r cmd_vel:=/clock` published TwistStamped where every node reads its time.
const RESERVED_TOPICS: [(&str, &str, Option<&str>); 6] = [
    ("/rosout", "rcl_interfaces/msg/Log", None),
    ("/parameter_events", "rcl_interfaces/msg/ParameterEvent", None),
    ("/tf", "tf2_msgs/msg/TFMessage", None),
    ("/tf_static", "tf2_msgs/msg/TFMessage", None),
    ("/clock", "rosgraph_msgs/msg/Clock", Some("clock")),
    ("/diagnostics", "diagnostic_msgs/msg/DiagnosticArray", Some("diagnostics")),
];

/// The full name of `name` under `namespace`: `/ns/name`, or `name` itself when it is
/// absolute.
pub fn resolve_name(namespace: &str, name: &str) -> String {
    if name.starts_with('/') {
        return name.to_owned();
    }
    let ns = namespace.trim_matches('/');
    if ns.is_empty() { format!("/{name}") } else { format!("/{ns}/{name}") }
}
