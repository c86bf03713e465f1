//! What each parameter means, for `ros2 param describe`: the node's own fields here, the
//! controller's from the comments of its configuration file (one text for both).

/// The `ros.` fields' descriptions (`use_sim_time` is ROS 2's name for `ros.use_sim_time`).
const ROS_DOCS: &[(&str, &str)] = &[
    ("ros.node_name", "The node's name (as -r __node:=NAME)."),
    ("ros.namespace", "The namespace of every relative topic, e.g. j100_0042 (as -r __ns:=/NS)."),
    (
        "ros.mode",
        "track: follow goals and publish the limited command; limit: publish V_max as a nav2_msgs/SpeedLimit.",
    ),
    (
        "ros.cmd_type",
        "The command's type: twist (Humble, Iron) or twist-stamped (Jazzy and later); auto follows ROS_DISTRO.",
    ),
    ("ros.cmd_frame_id", "The header.frame_id of a TwistStamped command."),
    (
        "ros.hardware_id",
        "The hardware_id of /diagnostics (empty: the namespace, or the node's name without one).",
    ),
    ("ros.tick_hz", "The control rate on the node's clock, Hz; it sets the LQR's discretisation period."),
    (
        "ros.sensor_reliability",
        "Reliability of the IMU and odometry subscriptions: best-effort matches every publisher.",
    ),
    (
        "ros.stop_limit_mps",
        "Limit mode: the limit published while the robot is held, m/s (Nav2 reads 0 as no limit).",
    ),
    ("ros.limit_rate_hz", "Limit mode: SpeedLimit messages per second (and at every fall of V_max)."),
    (
        "ros.nav2_max_speed_mps",
        "Limit mode: the base speed of Nav2's controller, m/s; the limit stays 1 mm/s below it.",
    ),
    ("use_sim_time", "Follow /clock (rosgraph_msgs/Clock) instead of the machine's clock."),
    ("ros.topics.imu", "sensor_msgs/Imu in."),
    ("ros.topics.odom", "nav_msgs/Odometry in."),
    ("ros.topics.goal", "geometry_msgs/PoseStamped goals in (track mode), in the odometry's frame."),
    ("ros.topics.cmd_vel", "The command out (track mode)."),
    ("ros.topics.speed_limit", "nav2_msgs/SpeedLimit out (limit mode)."),
    (
        "ros.topics.speed_limit_in",
        "nav2_msgs/SpeedLimit in (limit mode), e.g. Nav2's speed filter: the lower limit is published. Empty: none.",
    ),
    ("ros.topics.status", "lqri_msgs/Status out, every tick."),
    ("ros.topics.ratio", "std_msgs/Float64 out: the measure of each completed window."),
    (
        "ros.topics.comfort",
        "std_msgs/Float64 out: the vertical a_w of each completed window, m/s^2 (ISO 2631-1 Wk), whichever the measure.",
    ),
    ("ros.topics.v_max", "std_msgs/Float64 out: V_max, m/s, every tick."),
    ("ros.topics.diagnostics", "diagnostic_msgs/DiagnosticArray out, once a second."),
    ("ros.topics.clock", "rosgraph_msgs/Clock in, with use_sim_time."),
];

/// The description of the parameter `name`, one line.
pub fn describe(name: &str) -> String {
    if let Some((_, text)) = ROS_DOCS.iter().find(|(n, _)| *n == name) {
        return (*text).to_owned();
    }
    name.strip_prefix("controller.")
        .and_then(|field| lqri_core::ControllerConfig::field_docs().find(|(n, _)| n == field))
        .map(|(_, text)| text.split_whitespace().collect::<Vec<_>>().join(" "))
        .unwrap_or_default()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::NodeConfig;
    use crate::parameters::values::flatten;

    #[test]
    fn every_parameter_is_described() {
        let tree = toml::Value::try_from(NodeConfig::default()).unwrap();
        for (name, _) in flatten(&tree) {
            assert!(!describe(&name).is_empty(), "{name} has no description");
        }
        // And nothing is described that is not a parameter.
        let names: Vec<String> = flatten(&tree).into_iter().map(|(n, _)| n).collect();
        for (name, _) in ROS_DOCS {
            assert!(names.iter().any(|n| n == name), "{name} is described but is no parameter");
        }
    }
}
