//! The parameter services over DDS, as rclcpp's `ParameterService` offers them under the
//! node's name (`/NS/lqri/get_parameters`, `…/list_parameters`, …, rcl_interfaces/srv), and
//! `/parameter_events` (rcl_interfaces/msg/ParameterEvent) for every accepted change. They are
//! served from the node's side thread, never from the control loop: each answer comes from a
//! [`ParamStore`], and an accepted change hands its live settings back to the caller.
//!
//! Our own services rather than `ros2-client`'s: the library describes every parameter as
//! "(description missing, not implemented)" with no range, and serves them from its spinner,
//! which also subscribes `/clock` as `builtin_interfaces/msg/Time` on every node.

use ros2_client::parameters::raw;
use ros2_client::rcl_interfaces::{
    DescribeParametersRequest, DescribeParametersResponse, GetParameterTypesRequest,
    GetParameterTypesResponse, GetParametersRequest, GetParametersResponse, ListParametersRequest,
    ListParametersResponse, ListParametersResult, SetParametersAtomicallyResponse, SetParametersRequest,
    SetParametersResponse,
};
use std::time::{Duration, Instant};

use ros2_client::dds::rustdds::{DomainParticipant, GUID};
use ros2_client::qos::History;
use ros2_client::{
    Message, Name, Node, Parameter, ParameterValue, Publisher, QosProfile, RmwRequestId, Server,
    ServiceMapping, ServiceTypeName,
};

use super::store::{Change, ParamStore};
use crate::error::{NodeError, SetupError};

/// Requests answered from one service in one call, so that a flood cannot hold the thread.
const MAX_REQUESTS: usize = 64;

/// The six services and the event publisher of one node.
pub struct ParamServices {
    get: Endpoint<GetParametersRequest, GetParametersResponse>,
    types: Endpoint<GetParameterTypesRequest, GetParameterTypesResponse>,
    set: Endpoint<SetParametersRequest, SetParametersResponse>,
    set_atomically: Endpoint<SetParametersRequest, SetParametersAtomicallyResponse>,
    list: Endpoint<ListParametersRequest, ListParametersResponse>,
    describe: Endpoint<DescribeParametersRequest, DescribeParametersResponse>,
    events: Publisher<raw::ParameterEvent>,
    participant: DomainParticipant,
    fqn: String,
}

/// How long an answer waits for its client's reply reader to be discovered.
const REPLY_WAIT: Duration = Duration::from_secs(2);

/// One service: its server, the DDS name of its reply topic, and the answers waiting to go.
///
/// A client (rclpy, `ros2 param`) sends its first request as soon as it has matched this
/// server, which can be before this side has discovered the client's reply reader; an answer
/// written then reaches nobody and the call times out. So an answer waits until discovery
/// knows a reader of the reply topic in the client's participant, as rmw_fastrtps's own
/// servers wait for their client (or [`REPLY_WAIT`] at most).
struct Endpoint<Req: Message, Resp: Message> {
    server: Server<Req, Resp>,
    reply_topic: String,
    outbox: Vec<(RmwRequestId, Resp, Instant)>,
}

impl<Req: Message + Clone + 'static, Resp: Message + 'static> Endpoint<Req, Resp> {
    fn new(node: &mut Node, fqn: &str, service: &str, type_name: &str) -> Result<Self, NodeError> {
        let server = server(node, fqn, service, type_name)?;
        Ok(Self { server, reply_topic: format!("rr{fqn}/{service}Reply"), outbox: Vec::new() })
    }

    /// The requests waiting, up to a bound.
    fn requests(&self) -> impl Iterator<Item = (RmwRequestId, Req)> + '_ {
        (0..MAX_REQUESTS).map_while(|_| self.server.receive_request().ok().flatten())
    }

    fn answer(&mut self, id: RmwRequestId, response: Resp) {
        self.outbox.push((id, response, Instant::now() + REPLY_WAIT));
    }

    /// Sends every answer whose client can hear it (or that waited long enough).
    fn flush(&mut self, readers: &[(GUID, String)]) {
        let now = Instant::now();
        let mut kept = Vec::new();
        for (id, response, deadline) in self.outbox.drain(..) {
            let heard = hears(readers, &self.reply_topic, GUID::from(id.writer_gid));
            if heard || now >= deadline {
                let _ = self.server.send_response(id, response);
            } else {
                kept.push((id, response, deadline));
            }
        }
        self.outbox = kept;
    }

    fn waiting(&self) -> bool {
        !self.outbox.is_empty()
    }
}

fn server<Req: Message + Clone + 'static, Resp: Message + 'static>(
    node: &mut Node,
    fqn: &str,
    service: &str,
    type_name: &str,
) -> Result<Server<Req, Resp>, NodeError> {
    // rclcpp's rmw_qos_profile_parameters: reliable, volatile, the last 1000 requests.
    let qos = QosProfile::publisher_default().history(History::KeepLast { depth: 1000 });
    let name = Name::new(fqn, service).map_err(SetupError::name(format!("service {fqn}/{service}")))?;
    // Fast DDS and Cyclone DDS (rmw_fastrtps, rmw_cyclonedds) match requests to replies by
    // the sample identity: the "enhanced" mapping of the RPC over DDS specification.
    node.create_server(
        ServiceMapping::Enhanced,
        &name,
        &ServiceTypeName::new("rcl_interfaces", type_name),
        qos.clone(),
        qos,
    )
    .map_err(SetupError::create(format!("service {fqn}/{service}")))
}

impl ParamServices {
    /// The services of `node`; `events` is its context's `/parameter_events` topic, and
    /// `participant` its DDS participant (whose discovery tells when a client can hear).
    pub fn create(
        node: &mut Node,
        events: &ros2_client::dds::rustdds::Topic,
        participant: DomainParticipant,
    ) -> Result<Self, NodeError> {
        let fqn = node.fully_qualified_name();
        // rclcpp's rmw_qos_profile_parameter_events: reliable, volatile, the last 1000 (a
        // subscriber that comes later must not act on changes made before it).
        let qos = QosProfile::publisher_default().history(History::KeepLast { depth: 1000 });
        let events = node
            .create_publisher::<raw::ParameterEvent>(events, Some(qos))
            .map_err(SetupError::create("/parameter_events"))?;
        Ok(Self {
            get: Endpoint::new(node, &fqn, "get_parameters", "GetParameters")?,
            types: Endpoint::new(node, &fqn, "get_parameter_types", "GetParameterTypes")?,
            set: Endpoint::new(node, &fqn, "set_parameters", "SetParameters")?,
            set_atomically: Endpoint::new(
                node,
                &fqn,
                "set_parameters_atomically",
                "SetParametersAtomically",
            )?,
            list: Endpoint::new(node, &fqn, "list_parameters", "ListParameters")?,
            describe: Endpoint::new(node, &fqn, "describe_parameters", "DescribeParameters")?,
            events,
            participant,
            fqn,
        })
    }

    /// Answers every request waiting (up to a bound per service) from `store`; `stamp_ns` is
    /// the node clock's time for the events. Returns what the accepted changes did, all of them
    /// (the live settings are the last's, which hold every change before it), if any.
    pub fn serve(&mut self, store: &mut ParamStore, stamp_ns: i64) -> Option<Change> {
        let mut last: Option<Change> = None;
        let keep = |c: Change, last: &mut Option<Change>| match last {
            Some(l) => {
                l.changed.extend(c.changed);
                l.live = c.live;
            }
            None => *last = Some(c),
        };
        let got: Vec<_> = self.get.requests().collect();
        for (id, req) in got {
            let values = req.names.iter().map(|n| raw::ParameterValue::from(store.get(n))).collect();
            self.get.answer(id, GetParametersResponse { values });
        }
        let got: Vec<_> = self.types.requests().collect();
        for (id, req) in got {
            let values =
                req.names.iter().map(|n| ParameterValue::to_parameter_type_raw(&store.get(n))).collect();
            self.types.answer(id, GetParameterTypesResponse { values });
        }
        let got: Vec<_> = self.list.requests().collect();
        for (id, req) in got {
            let (names, prefixes) = store.list(&req.prefixes, req.depth);
            self.list.answer(id, ListParametersResponse { result: ListParametersResult { names, prefixes } });
        }
        let got: Vec<_> = self.describe.requests().collect();
        for (id, req) in got {
            let values = req.names.iter().map(|n| store.describe(n)).collect();
            self.describe.answer(id, DescribeParametersResponse { values });
        }
        let got: Vec<_> = self.set.requests().collect();
        for (id, req) in got {
            // Each parameter on its own, as rclcpp's set_parameters: one result each.
            let mut results = Vec::new();
            for p in req.parameter.into_iter().map(Parameter::from) {
                let outcome = self.apply(store, &[(p.name, p.value)], stamp_ns);
                results.push(result_of(outcome.map(|c| keep(c, &mut last))));
            }
            self.set.answer(id, SetParametersResponse { results });
        }
        let got: Vec<_> = self.set_atomically.requests().collect();
        for (id, req) in got {
            let all: Vec<(String, ParameterValue)> =
                req.parameter.into_iter().map(Parameter::from).map(|p| (p.name, p.value)).collect();
            let outcome = self.apply(store, &all, stamp_ns);
            let result = result_of(outcome.map(|c| keep(c, &mut last)));
            self.set_atomically.answer(id, SetParametersAtomicallyResponse { result });
        }
        self.flush();
        last
    }

    /// Sends the answers whose clients can hear them.
    fn flush(&mut self) {
        let waiting = self.get.waiting()
            || self.types.waiting()
            || self.list.waiting()
            || self.describe.waiting()
            || self.set.waiting()
            || self.set_atomically.waiting();
        if !waiting {
            return;
        }
        let readers: Vec<(GUID, String)> = self
            .participant
            .discovered_readers()
            .into_iter()
            .filter(|r| r.subscription_topic_data.topic_name().starts_with("rr"))
            .map(|r| (r.reader_proxy.remote_reader_guid, r.subscription_topic_data.topic_name().clone()))
            .collect();
        self.get.flush(&readers);
        self.types.flush(&readers);
        self.list.flush(&readers);
        self.describe.flush(&readers);
        self.set.flush(&readers);
        self.set_atomically.flush(&readers);
    }

    /// A change applied to `store`, and told on `/parameter_events` when it changed anything.
    fn apply(
        &self,
        store: &mut ParamStore,
        changes: &[(String, ParameterValue)],
        stamp_ns: i64,
    ) -> Result<Change, String> {
        let change = store.set(changes)?;
        if !change.changed.is_empty() {
            let changed_parameters = change
                .changed
                .iter()
                .map(|(name, value)| raw::Parameter { name: name.clone(), value: value.clone().into() })
                .collect();
            let event = raw::ParameterEvent {
                stamp: ros2_client::builtin_interfaces::Time::from_nanos(stamp_ns),
                node: self.fqn.clone(),
                new_parameters: Vec::new(),
                changed_parameters,
                deleted_parameters: Vec::new(),
            };
            let _ = self.events.publish(event);
        }
        Ok(change)
    }
}

/// Whether the client that sent a request identified as `requester` has a reader on
/// `reply_topic` that discovery knows of. rmw_fastrtps clients name their reply reader itself
/// in the request's identity (so that a server can wait for that very reader): then that
/// reader must be known. Other clients name their request writer: then a reader of the reply
/// topic in the same participant is taken as theirs (the participant's other clients share
/// it, so an answer may still go out before a second client's reader matched).
fn hears(readers: &[(GUID, String)], reply_topic: &str, requester: GUID) -> bool {
    if requester.entity_id.entity_kind.is_reader() {
        readers.iter().any(|(g, t)| *g == requester && t == reply_topic)
    } else {
        readers.iter().any(|(g, t)| g.prefix == requester.prefix && t == reply_topic)
    }
}

fn result_of(outcome: Result<(), String>) -> raw::SetParametersResult {
    match outcome {
        Ok(()) => raw::SetParametersResult { successful: true, reason: String::new() },
        Err(reason) => raw::SetParametersResult { successful: false, reason },
    }
}
