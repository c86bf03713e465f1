//! The parameter services over DDS on loopback, answered to a `ros2-client` client in another
//! participant. A reply larger than one datagram (every parameter described) used to reach no
//! client: rustdds wrote a stray byte before a DATA_FRAG's inline QoS, where a service reply
//! carries its request's identity (vendor/rustdds/PATCHED.md). The rclpy peer
//! (scripts/rclpy_peer.py) checks the same against Fast DDS.
// A test file: clippy.toml lets tests unwrap and index, and this marks its helpers as tests
// too (clippy counts only `#[test]` functions and `cfg(test)` items: rust-clippy#13981).
#![cfg(test)]

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use lqri_node::NodeConfig;
use lqri_node::dds::start_node_with;
use lqri_node::parameters::ParamStore;
use lqri_node::parameters::services::ParamServices;
use ros2_client::rcl_interfaces::{
    DescribeParametersRequest, DescribeParametersResponse, ListParametersRequest, ListParametersResponse,
};
use ros2_client::{Message, Name, NodeOptions, QosProfile, ServiceMapping, ServiceTypeName};

/// A domain per test run.
fn domain() -> u16 {
    150 + (std::process::id() % 40) as u16
}

fn options() -> NodeOptions {
    NodeOptions::new().enable_rosout(false).start_parameter_services(false)
}

/// Calls `service` of the node `/lqri` until it answers (requests sent before discovery
/// matched the two are lost, so they are sent again), for at most 20 s.
fn call<Req: Message + Clone + 'static, Resp: Message + 'static>(
    node: &mut ros2_client::Node,
    service: &str,
    type_name: &str,
    request: Req,
) -> Option<Resp> {
    let qos = QosProfile::publisher_default();
    let name = Name::new("/lqri", service).unwrap();
    let client = node
        .create_client::<Req, Resp>(
            ServiceMapping::Enhanced,
            &name,
            &ServiceTypeName::new("rcl_interfaces", type_name),
            qos.clone(),
            qos,
        )
        .unwrap();
    let deadline = Instant::now() + Duration::from_secs(20);
    let mut next_send = Instant::now();
    while Instant::now() < deadline {
        if Instant::now() >= next_send {
            client.send_request(request.clone()).unwrap();
            next_send = Instant::now() + Duration::from_millis(500);
        }
        if let Ok(Some((_, response))) = client.receive_response() {
            return Some(response);
        }
        std::thread::sleep(Duration::from_millis(5));
    }
    None
}

#[test]
fn replies_of_several_datagrams_reach_the_client() {
    let d = domain();
    let config = NodeConfig::default();
    let (context, mut node) = start_node_with(d, "", "lqri", options()).unwrap();
    let mut services =
        ParamServices::create(&mut node, &context.get_parameter_events_topic(), context.domain_participant())
            .unwrap();
    let stop = Arc::new(AtomicBool::new(false));
    let stopped = Arc::clone(&stop);
    let server = std::thread::spawn(move || {
        let mut store = ParamStore::new(&config).unwrap();
        while !stopped.load(Ordering::Relaxed) {
            services.serve(&mut store, 0);
            std::thread::sleep(Duration::from_millis(2));
        }
    });
    let (_ctx, mut tool) = start_node_with(d, "", "tool", options()).unwrap();
    let listed: ListParametersResponse = call(
        &mut tool,
        "list_parameters",
        "ListParameters",
        ListParametersRequest { prefixes: vec![], depth: 0 },
    )
    .expect("list_parameters answered");
    let names = listed.result.names;
    assert!(names.len() > 50, "{} names", names.len());
    // Every descriptor at once: about 10 KB, some 40 fragments.
    let described: DescribeParametersResponse = call(
        &mut tool,
        "describe_parameters",
        "DescribeParameters",
        DescribeParametersRequest { names: names.clone() },
    )
    .expect("describe_parameters of every parameter answered");
    assert_eq!(described.values.len(), names.len());
    assert!(described.values.iter().all(|d| !d.description.is_empty()));
    stop.store(true, Ordering::Relaxed);
    server.join().unwrap();
}
