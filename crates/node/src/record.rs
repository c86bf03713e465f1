//! `lqri node --record FILE.mcap`: every message the node takes and sends, in an MCAP file
//! as `ros2 bag record -s mcap` writes one (profile `ros2`, `ros2msg` schemas, CDR), with a
//! metadata record `lqri` (version, configuration) and wall-clock log times. The control
//! loop only encodes a message and hands it to a bounded queue; a thread of its own writes
//! the file, so a slow disk costs dropped (and counted) records, never a late tick. Recording
//! is opt-in: encoding allocates, which the node without `--record` never does per tick.

use std::collections::BTreeMap;
use std::fs::File;
use std::io::BufWriter;
use std::path::Path;
use std::sync::mpsc::{Receiver, SyncSender, TrySendError, sync_channel};
use std::thread::JoinHandle;

use lqri_files::{FileError, Ros2McapWriter, Topic};
use lqri_msgs::{Message, encode};

use crate::error::NodeError;

/// Chunk size of a recording, bytes: a node killed outright (SIGKILL, power) loses its last
/// chunk, about a third of a second of a 100 Hz node, and the summary.
const CHUNK_BYTES: u64 = 64 * 1024;

/// Records waiting for the writer at most: about 4 s of a 100 Hz node with a 200 Hz IMU.
const QUEUE: usize = 8192;

type Writer = Ros2McapWriter<BufWriter<File>>;

struct Entry {
    topic: Topic,
    time_ns: u64,
    bytes: Vec<u8>,
}

/// A recording being set up: topics are added before it starts.
pub struct RecorderSetup {
    writer: Writer,
    name: String,
    /// Where the writer says that it stopped, when it does.
    log: Option<crate::log::Log>,
}

impl RecorderSetup {
    /// A new MCAP file at `path` (refused if it exists: a recording is never overwritten),
    /// with the metadata record `lqri` holding `metadata`.
    pub fn create(path: &Path, metadata: BTreeMap<String, String>) -> Result<Self, NodeError> {
        let name = path.display().to_string();
        let failed = |e: String| NodeError::Record { file: name.clone(), message: e };
        let file = File::options().write(true).create_new(true).open(path).map_err(|e| {
            failed(if e.kind() == std::io::ErrorKind::AlreadyExists {
                "exists: a recording is never overwritten, give a new name".into()
            } else {
                e.to_string()
            })
        })?;
        let mut writer = Ros2McapWriter::with_options(BufWriter::new(file), &name, None, Some(CHUNK_BYTES))
            .map_err(|e| failed(e.to_string()))?;
        writer.metadata("lqri", metadata).map_err(|e| failed(e.to_string()))?;
        Ok(Self { writer, name, log: None })
    }

    /// The writer tells `log` at once when it stops early (a full disk), not only the report
    /// at exit: a node that runs for hours loses its recording from then on.
    pub fn telling(self, log: crate::log::Log) -> Self {
        Self { log: Some(log), ..self }
    }

    /// Adds the topic `full_name` carrying `M`.
    pub fn topic<M: Message>(&mut self, full_name: &str) -> Result<Topic, NodeError> {
        self.writer
            .topic::<M>(full_name)
            .map_err(|e| NodeError::Record { file: self.name.clone(), message: e.to_string() })
    }

    /// Starts the writing thread.
    pub fn start(self) -> Result<Recorder, NodeError> {
        let (tx, rx) = sync_channel::<Entry>(QUEUE);
        let Self { writer, name, log } = self;
        let file = name.clone();
        let thread = std::thread::Builder::new()
            .name("lqri-record".into())
            .spawn(move || {
                let (written, error) = write_all(writer, &rx);
                if let (Some(log), Some(e)) = (log, &error) {
                    let since = std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH);
                    let stamp_ns = since.map_or(0, |d| i64::try_from(d.as_nanos()).unwrap_or(i64::MAX));
                    log.text(
                        crate::log::Level::Error,
                        stamp_ns,
                        format!(
                            "recording {file}: {}; the recording stopped there, after {written} messages \
                             (the node goes on)",
                            describe(e)
                        ),
                    );
                }
                (written, error)
            })
            .map_err(|e| NodeError::Record { file: name.clone(), message: format!("writer thread: {e}") })?;
        Ok(Recorder { tx, thread, dropped: 0, name })
    }
}

/// Writes what comes until the queue closes or the first write fails (a full disk): then
/// the queue is dropped, so what follows counts as dropped, and the error is kept for the
/// report rather than losing the report to it.
fn write_all(mut writer: Writer, rx: &Receiver<Entry>) -> (u64, Option<FileError>) {
    let mut written = 0;
    while let Ok(e) = rx.recv() {
        if let Err(error) = writer.write_encoded(e.topic, e.time_ns, &e.bytes) {
            return (written, Some(error));
        }
        written += 1;
    }
    (written, writer.finish().err())
}

/// A writer's error in a sentence.
fn describe(error: &FileError) -> String {
    match error {
        FileError::Mcap { message, .. } => message.clone(),
        other => other.to_string(),
    }
}

/// A running recording.
pub struct Recorder {
    tx: SyncSender<Entry>,
    thread: JoinHandle<(u64, Option<FileError>)>,
    dropped: u64,
    name: String,
}

/// What a recording wrote.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RecordReport {
    /// The file.
    pub file: String,
    /// Messages written.
    pub written: u64,
    /// Messages dropped because the writer fell behind (or could not encode them, or had
    /// failed).
    pub dropped: u64,
    /// Why the writer stopped early, if it did (a full disk): the file holds what came before.
    pub error: Option<String>,
}

impl Recorder {
    /// Queues `message` on `topic` at `time_ns` (wall clock); never blocks.
    pub fn record<M: Message>(&mut self, topic: Topic, time_ns: u64, message: &M) {
        let Ok(bytes) = encode(message) else {
            self.dropped += 1;
            return;
        };
        match self.tx.try_send(Entry { topic, time_ns, bytes }) {
            Ok(()) => {}
            Err(TrySendError::Full(_) | TrySendError::Disconnected(_)) => self.dropped += 1,
        }
    }

    /// Closes the queue, waits for the writer and completes the file (summary and index).
    pub fn finish(self) -> Result<RecordReport, NodeError> {
        let Self { tx, thread, dropped, name } = self;
        drop(tx);
        let failed = |message: String| NodeError::Record { file: name.clone(), message };
        let (written, error) = thread.join().map_err(|_| failed("the writer thread failed".into()))?;
        let error = error.as_ref().map(describe);
        Ok(RecordReport { file: name.clone(), written, dropped, error })
    }
}
