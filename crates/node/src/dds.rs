//! ROS 2 over DDS with `ros2-client`: the context on a domain, a node on it, topics of the
//! project's own message types, and the QoS profiles.

use std::time::Duration;

use lqri_msgs::Message;
use ros2_client::{
    Context, ContextOptions, MessageTypeName, Name, Node, NodeName, NodeOptions, Publisher, QosProfile,
    Subscription,
    qos::{Durability, History, WhenFull},
};
use serde::Serialize;
use serde::de::DeserializeOwned;

use crate::config::Reliability;
use crate::error::{NodeError, SetupError};

/// The domain from `ROS_DOMAIN_ID` (0 if unset), as ROS 2 itself reads it.
pub fn domain_from_env() -> Result<u16, NodeError> {
    match std::env::var("ROS_DOMAIN_ID") {
        Err(_) => Ok(0),
        Ok(v) if v.trim().is_empty() => Ok(0),
        Ok(v) => v
            .trim()
            .parse::<u16>()
            .ok()
            .filter(|d| *d <= 232)
            .ok_or_else(|| NodeError::Setup(SetupError::DomainId(v.clone()))),
    }
}

/// A node on `domain_id` named `/namespace/name`, with no `/rosout` writer and no parameter
/// services: a peer's or a stand-in robot's.
pub fn start_node(domain_id: u16, namespace: &str, name: &str) -> Result<(Context, Node), NodeError> {
    start_node_with(
        domain_id,
        namespace,
        name,
        NodeOptions::new().enable_rosout(false).start_parameter_services(false),
    )
}

/// A peer's node with `ros2-client`'s spinner running on a thread of its own, for a test that
/// waits for its publishers and subscriptions to match (`get_subscription_count` counts what
/// the spinner saw matched). The spinner also subscribes `/clock` as
/// `builtin_interfaces/msg/Time`: fine for a test's observer, not for the node.
pub fn start_node_spinning(
    domain_id: u16,
    namespace: &str,
    name: &str,
) -> Result<(Context, Node), NodeError> {
    let (context, mut node) = start_node(domain_id, namespace, name)?;
    let spinner = node.spinner().map_err(SetupError::create("spinner"))?;
    std::thread::Builder::new()
        .name("ros2-spinner".into())
        .spawn(move || {
            let _ = futures::executor::block_on(spinner.spin());
        })
        .map_err(SetupError::thread("spinner"))?;
    Ok((context, node))
}

/// A node on `domain_id` named `/namespace/name` with `options`.
///
/// No `ros2-client` spinner runs: it would subscribe `/clock` as `builtin_interfaces/msg/Time`
/// on every node (a second type on the topic beside Gazebo's `rosgraph_msgs/msg/Clock`), and
/// the node needs none of what else it does. DDS discovery runs on the participant's own
/// threads, the graph information (`ros_discovery_info`) is published as entities are made,
/// and the node serves its parameters itself ([`crate::parameters::services`]).
pub fn start_node_with(
    domain_id: u16,
    namespace: &str,
    name: &str,
    options: NodeOptions,
) -> Result<(Context, Node), NodeError> {
    let context = Context::with_options(ContextOptions::new().domain_id(domain_id))
        .map_err(SetupError::create(format!("DDS participant on domain {domain_id}")))?;
    let ns = format!("/{}", namespace.trim_matches('/'));
    let node_name = NodeName::new(&ns, name).map_err(SetupError::name(format!("node name {ns}/{name}")))?;
    let node = context
        .new_node(node_name, options)
        .map_err(|source| SetupError::Node { what: format!("node {ns}/{name}"), source })?;
    Ok((context, node))
}

/// How a subscription or publisher behaves.
#[derive(Debug, Clone, Copy)]
pub enum Qos {
    /// Sensor data in: as configured, keeping the last `depth` samples between reads.
    Sensor(Reliability, usize),
    /// Commands and state out: reliable, volatile.
    Command,
    /// The speed limit: reliable and transient-local, so that a late-joining Nav2 gets the
    /// current limit.
    Latched,
    /// Sensor data out (the stand-in robot's IMU): best effort, as IMU drivers publish.
    SensorOut,
}

impl Qos {
    fn profile(self) -> QosProfile {
        let base = QosProfile::subscription_default();
        match self {
            Qos::Sensor(Reliability::BestEffort, depth) => base.history(History::KeepLast { depth }),
            Qos::Sensor(Reliability::Reliable, depth) => {
                base.reliability_reliable(WhenFull::DEFAULT).history(History::KeepLast { depth })
            }
            Qos::Command => {
                base.reliability_reliable(WhenFull::DEFAULT).history(History::KeepLast { depth: 10 })
            }
            Qos::Latched => base
                .reliability_reliable(WhenFull::DEFAULT)
                .durability(Durability::TransientLocal)
                .history(History::KeepLast { depth: 1 }),
            Qos::SensorOut => base.history(History::KeepLast { depth: 10 }),
        }
    }
}

fn topic_of<M: Message>(
    node: &Node,
    full_name: &str,
    qos: Qos,
) -> Result<ros2_client::dds::rustdds::Topic, NodeError> {
    let name = Name::parse(full_name).map_err(SetupError::name(format!("topic {full_name}")))?;
    let mut parts = M::NAME.split('/');
    let (package, _, type_name) = (parts.next().unwrap_or(""), parts.next(), parts.next().unwrap_or(""));
    node.create_topic(&name, MessageTypeName::new(package, type_name), &qos.profile())
        .map_err(SetupError::create(format!("topic {full_name} ({})", M::NAME)))
}

/// A subscription to `full_name` carrying `M`.
pub fn subscribe<M: Message + DeserializeOwned + 'static>(
    node: &mut Node,
    full_name: &str,
    qos: Qos,
) -> Result<Subscription<M>, NodeError> {
    let topic = topic_of::<M>(node, full_name, qos)?;
    node.create_subscription::<M>(&topic, Some(qos.profile()))
        .map_err(SetupError::create(format!("subscription to {full_name}")))
}

/// A publisher on `full_name` carrying `M`.
pub fn advertise<M: Message + Serialize>(
    node: &mut Node,
    full_name: &str,
    qos: Qos,
) -> Result<Publisher<M>, NodeError> {
    let topic = topic_of::<M>(node, full_name, qos)?;
    node.create_publisher::<M>(&topic, Some(qos.profile()))
        .map_err(SetupError::create(format!("publisher on {full_name}")))
}

/// Everything waiting on `sub`, handed to `each` in arrival order; returns how many
/// messages could not be decoded (dropped and counted, never fatal). Stops after `max`
/// messages so that a flood cannot starve the control loop.
pub fn drain<M: DeserializeOwned + 'static>(
    sub: &Subscription<M>,
    max: usize,
    mut each: impl FnMut(M),
) -> u64 {
    let mut bad = 0;
    for _ in 0..max {
        match sub.take() {
            Ok(Some((message, _info))) => each(message),
            Ok(None) => break,
            Err(_) => bad += 1,
        }
    }
    bad
}

/// Gives reliable writers a moment to deliver the last messages before the participant is
/// dropped.
pub fn linger() {
    std::thread::sleep(Duration::from_millis(200));
}
