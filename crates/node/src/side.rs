//! The node's side thread: what a ROS 2 node does besides its control loop, kept off it. It
//! serves the parameter services (a change accepted there reaches the loop as one value on a
//! bounded channel), and it asks DDS discovery, twice a second, who subscribes to the output
//! (the verdict reaches the loop as one atomic). The loop never waits for it.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicI64, Ordering};
use std::sync::mpsc::{Receiver, SyncSender, TrySendError, sync_channel};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use ros2_client::dds::rustdds::{DomainParticipant, RTPSEntity};

use crate::config::{CmdType, NodeConfig, NodeMode};
use crate::error::{NodeError, SetupError};
use crate::graph::{SharedMatch, dds_topic, dds_type, judge};
use crate::live::LiveSettings;
use crate::log::{Level, Log};
use crate::parameters::ParamStore;
use crate::parameters::services::ParamServices;

/// How often discovery is asked about the output.
const GRAPH_PERIOD: Duration = Duration::from_millis(500);
/// Changes named in one log line at most.
const SAID: usize = 10;
/// How long the thread sleeps between rounds.
const POLL: Duration = Duration::from_millis(5);

/// The control loop's end of the side thread.
pub struct Side {
    stop: Arc<AtomicBool>,
    handle: Option<JoinHandle<()>>,
    live: Receiver<LiveSettings>,
    output: Arc<SharedMatch>,
    clock_ns: Arc<AtomicI64>,
}

/// The output as discovery names it: its DDS topic, its type and the other command type.
struct Output {
    topic: String,
    ours: String,
    other: Option<String>,
}

fn output_of(config: &NodeConfig) -> Output {
    match config.ros.mode {
        NodeMode::Track => {
            let t = config.ros.cmd_type;
            let other = (t != CmdType::Auto).then(|| dds_type(t.other().0.message_name()));
            Output {
                topic: dds_topic(&config.resolve(&config.ros.topics.cmd_vel)),
                ours: dds_type(t.message_name()),
                other,
            }
        }
        NodeMode::Limit => Output {
            topic: dds_topic(&config.resolve(&config.ros.topics.speed_limit)),
            ours: dds_type("nav2_msgs/msg/SpeedLimit"),
            other: None,
        },
    }
}

impl Side {
    /// Starts the thread for the node of `config` (its command type resolved), serving
    /// `services` and asking `participant`'s discovery; it tells changes on `log`.
    pub fn start(
        config: &NodeConfig,
        services: ParamServices,
        participant: DomainParticipant,
        log: Log,
    ) -> Result<Self, NodeError> {
        let stop = Arc::new(AtomicBool::new(false));
        let output = Arc::new(SharedMatch::default());
        let clock_ns = Arc::new(AtomicI64::new(0));
        let (tx, live) = sync_channel(4);
        let run = Round {
            config: config.clone(),
            services,
            participant,
            log,
            tx,
            output: Arc::clone(&output),
            clock_ns: Arc::clone(&clock_ns),
            stop: Arc::clone(&stop),
        };
        let handle = std::thread::Builder::new()
            .name("lqri-side".into())
            .spawn(move || run.run())
            .map_err(SetupError::thread("side"))?;
        Ok(Self { stop, handle: Some(handle), live, output, clock_ns })
    }

    /// The newest live settings accepted since the last call, if any (never waits).
    pub fn live(&self) -> Option<LiveSettings> {
        let mut newest = None;
        while let Ok(l) = self.live.try_recv() {
            newest = Some(l);
        }
        newest
    }

    /// What discovery says of the output now.
    pub fn output(&self) -> crate::graph::OutputMatch {
        self.output.load()
    }

    /// The node clock's time, ns, for the parameter events' stamps.
    pub fn set_clock_ns(&self, ns: i64) {
        self.clock_ns.store(ns, Ordering::Relaxed);
    }

    /// Stops the thread and waits for it.
    pub fn stop(mut self) {
        self.stop.store(true, Ordering::Relaxed);
        if let Some(h) = self.handle.take() {
            let _ = h.join();
        }
    }
}

/// The thread's state.
struct Round {
    config: NodeConfig,
    services: ParamServices,
    participant: DomainParticipant,
    log: Log,
    tx: SyncSender<LiveSettings>,
    output: Arc<SharedMatch>,
    clock_ns: Arc<AtomicI64>,
    stop: Arc<AtomicBool>,
}

impl Round {
    fn run(mut self) {
        let now_ns = || self.clock_ns.load(Ordering::Relaxed);
        let mut store = match ParamStore::new(&self.config) {
            Ok(s) => s,
            Err(e) => {
                self.log.text(Level::Error, now_ns(), format!("parameters not served: {e}"));
                return;
            }
        };
        let output = output_of(&self.config);
        let own = self.participant.guid().prefix;
        let mut pending: Option<LiveSettings> = None;
        let mut next_look = Instant::now();
        while !self.stop.load(Ordering::Relaxed) {
            if let Some(change) = self.services.serve(&mut store, now_ns()) {
                let said: Vec<String> = change
                    .changed
                    .iter()
                    .take(SAID)
                    .map(|(n, v)| format!("{n} = {}", crate::parameters::values::shown(v)))
                    .collect();
                let more = change.changed.len().saturating_sub(SAID);
                if !said.is_empty() {
                    let more = if more > 0 { format!(" and {more} more") } else { String::new() };
                    self.log.text(
                        Level::Info,
                        now_ns(),
                        format!("parameters set: {}{more}", said.join(", ")),
                    );
                }
                pending = Some(change.live);
            }
            if let Some(live) = pending.take() {
                match self.tx.try_send(live) {
                    Ok(()) | Err(TrySendError::Disconnected(_)) => {}
                    Err(TrySendError::Full(l)) => pending = Some(l),
                }
            }
            if Instant::now() >= next_look {
                next_look = Instant::now() + GRAPH_PERIOD;
                let readers = self.participant.discovered_readers();
                let remote =
                    readers.iter().filter(|r| r.reader_proxy.remote_reader_guid.prefix != own).map(|r| {
                        (
                            r.subscription_topic_data.topic_name().as_str(),
                            r.subscription_topic_data.type_name().as_str(),
                        )
                    });
                self.output.store(judge(remote, &output.topic, &output.ours, output.other.as_deref()));
            }
            std::thread::sleep(POLL);
        }
    }
}
