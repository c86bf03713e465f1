//! The `.msg` texts, and the `ros2msg` definitions MCAP schemas carry: a type's own text, then
//! every type it depends on, each after a line of `=` and `MSG: package/Type`.

/// The project's own status message, as committed in the repository.
const STATUS_MSG: &str = include_str!("../../../ros/lqri_msgs/msg/Status.msg");

/// (ROS 2 name, `.msg` text). Field types are fully qualified so that any reader resolves them.
const MSGS: &[(&str, &str)] = &[
    ("builtin_interfaces/msg/Time", "int32 sec\nuint32 nanosec\n"),
    ("std_msgs/msg/Header", "builtin_interfaces/Time stamp\nstring frame_id\n"),
    ("geometry_msgs/msg/Vector3", "float64 x\nfloat64 y\nfloat64 z\n"),
    ("geometry_msgs/msg/Point", "float64 x\nfloat64 y\nfloat64 z\n"),
    ("geometry_msgs/msg/Quaternion", "float64 x 0\nfloat64 y 0\nfloat64 z 0\nfloat64 w 1\n"),
    ("geometry_msgs/msg/Pose", "geometry_msgs/Point position\ngeometry_msgs/Quaternion orientation\n"),
    ("geometry_msgs/msg/PoseWithCovariance", "geometry_msgs/Pose pose\nfloat64[36] covariance\n"),
    ("geometry_msgs/msg/Twist", "geometry_msgs/Vector3 linear\ngeometry_msgs/Vector3 angular\n"),
    ("geometry_msgs/msg/TwistWithCovariance", "geometry_msgs/Twist twist\nfloat64[36] covariance\n"),
    ("geometry_msgs/msg/TwistStamped", "std_msgs/Header header\ngeometry_msgs/Twist twist\n"),
    ("geometry_msgs/msg/PoseStamped", "std_msgs/Header header\ngeometry_msgs/Pose pose\n"),
    (
        "sensor_msgs/msg/Imu",
        "std_msgs/Header header\n\
         geometry_msgs/Quaternion orientation\n\
         float64[9] orientation_covariance\n\
         geometry_msgs/Vector3 angular_velocity\n\
         float64[9] angular_velocity_covariance\n\
         geometry_msgs/Vector3 linear_acceleration\n\
         float64[9] linear_acceleration_covariance\n",
    ),
    (
        "nav_msgs/msg/Odometry",
        "std_msgs/Header header\n\
         string child_frame_id\n\
         geometry_msgs/PoseWithCovariance pose\n\
         geometry_msgs/TwistWithCovariance twist\n",
    ),
    ("nav2_msgs/msg/SpeedLimit", "std_msgs/Header header\nbool percentage\nfloat64 speed_limit\n"),
    ("lqri_msgs/msg/Status", STATUS_MSG),
    ("std_msgs/msg/Float64", "float64 data\n"),
    ("rosgraph_msgs/msg/Clock", "builtin_interfaces/Time clock\n"),
    ("diagnostic_msgs/msg/KeyValue", "string key\nstring value\n"),
    (
        "diagnostic_msgs/msg/DiagnosticStatus",
        "byte OK=0\n\
         byte WARN=1\n\
         byte ERROR=2\n\
         byte STALE=3\n\
         byte level\n\
         string name\n\
         string message\n\
         string hardware_id\n\
         diagnostic_msgs/KeyValue[] values\n",
    ),
    (
        "diagnostic_msgs/msg/DiagnosticArray",
        "std_msgs/Header header\ndiagnostic_msgs/DiagnosticStatus[] status\n",
    ),
];

fn own_text(name: &str) -> Option<&'static str> {
    MSGS.iter().find(|(n, _)| *n == name).map(|(_, t)| *t)
}

/// `pkg/Type` in a field line, as `pkg/msg/Type`.
fn dependencies(text: &str) -> Vec<String> {
    text.lines()
        .map(|l| l.split('#').next().unwrap_or("").trim())
        .filter_map(|l| l.split_whitespace().next())
        .map(|ty| ty.split('[').next().unwrap_or(ty))
        .filter_map(|ty| ty.split_once('/').map(|(pkg, name)| format!("{pkg}/msg/{name}")))
        .collect()
}

/// The full `ros2msg` definition of the ROS 2 type `name`, or `None` if it is not one of ours.
pub fn definition_of(name: &str) -> Option<String> {
    let mut out = own_text(name)?.to_owned();
    let mut done = vec![name.to_owned()];
    let mut queue = dependencies(own_text(name)?);
    while let Some(dep) = queue.first().cloned() {
        queue.remove(0);
        if done.contains(&dep) {
            continue;
        }
        let text = own_text(&dep)?;
        out.push_str(&"=".repeat(80));
        out.push('\n');
        out.push_str(&format!("MSG: {}\n", dep.replacen("/msg/", "/", 1)));
        out.push_str(text);
        queue.extend(dependencies(text));
        done.push(dep);
    }
    Some(out)
}
