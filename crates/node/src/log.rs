//! The node's log, off the control path: the control loop hands each line to a bounded queue
//! without waiting, and a writer thread prints it on stderr and publishes it on `/rosout`
//! (`rcl_interfaces/msg/Log`, under the node's logger name, as rcl names it: the namespace's
//! segments and the node's name joined by dots, `j100_0042.lqri`). A full queue, or more than
//! [`MAX_LINES_PER_S`] lines in a second, drops lines and counts them; the count is told once
//! the writer can. A stderr that blocks (a pipe nobody drains) blocks the writer alone.

use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::mpsc::{Receiver, SyncSender, TrySendError, sync_channel};
use std::time::{Duration, Instant};

use crate::graph::OutputMatch;
use crate::notice::Notice;

/// Lines waiting for the writer at most.
const QUEUE: usize = 256;
/// Lines written per second at most; the rest are dropped and counted.
pub const MAX_LINES_PER_S: u32 = 50;

/// Severity, as rcl_interfaces/msg/Log numbers it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Level {
    /// 10.
    Debug = 10,
    /// 20.
    Info = 20,
    /// 30.
    Warn = 30,
    /// 40.
    Error = 40,
    /// 50.
    Fatal = 50,
}

impl Level {
    /// A level as `--log-level` gives it (rcutils' names, any case).
    pub fn parse(text: &str) -> Option<Self> {
        match text.trim().to_ascii_lowercase().as_str() {
            "debug" => Some(Level::Debug),
            "info" => Some(Level::Info),
            "warn" | "warning" => Some(Level::Warn),
            "error" => Some(Level::Error),
            "fatal" => Some(Level::Fatal),
            _ => None,
        }
    }

    /// The level's name as rclcpp prints it.
    pub fn as_str(self) -> &'static str {
        match self {
            Level::Debug => "DEBUG",
            Level::Info => "INFO",
            Level::Warn => "WARN",
            Level::Error => "ERROR",
            Level::Fatal => "FATAL",
        }
    }
}

/// What a line says: a notice of the task (formatted by the writer, so the control loop
/// allocates nothing for it), or a text.
#[derive(Debug, Clone)]
pub enum Say {
    /// A notice.
    Notice(Notice),
    /// A text.
    Text(String),
}

/// One line.
#[derive(Debug, Clone)]
pub struct Line {
    /// Its severity.
    pub level: Level,
    /// The node clock's time, ns since the epoch (the stamp on `/rosout`).
    pub stamp_ns: i64,
    /// What it says.
    pub say: Say,
}

/// Where the writer puts a line: stderr, `/rosout`, a test's list.
pub trait Sink: Send {
    /// Writes one line; a failure is the sink's to swallow.
    fn write(&mut self, level: Level, stamp_ns: i64, text: &str);
}

/// The control loop's end of the log.
#[derive(Debug, Clone)]
pub struct Log {
    tx: Option<SyncSender<Line>>,
    level: Level,
    dropped: Arc<AtomicU64>,
}

/// The writer thread, to be closed at the end.
pub struct Writer {
    done: Receiver<()>,
}

impl Log {
    /// A log at `level` and above, written to `sinks` by a thread of its own.
    pub fn start(level: Level, mut sinks: Vec<Box<dyn Sink>>) -> std::io::Result<(Log, Writer)> {
        let (tx, rx) = sync_channel::<Line>(QUEUE);
        let (done_tx, done) = sync_channel::<()>(1);
        let dropped = Arc::new(AtomicU64::new(0));
        let counted = Arc::clone(&dropped);
        std::thread::Builder::new().name("lqri-log".into()).spawn(move || {
            write_all(&rx, &mut sinks, &counted);
            let _ = done_tx.send(());
        })?;
        Ok((Log { tx: Some(tx), level, dropped }, Writer { done }))
    }

    /// Queues `say` at `level` if the log takes that level; never waits.
    pub fn say(&self, level: Level, stamp_ns: i64, say: Say) {
        let Some(tx) = self.tx.as_ref().filter(|_| level >= self.level) else { return };
        match tx.try_send(Line { level, stamp_ns, say }) {
            Ok(()) => {}
            Err(TrySendError::Full(_) | TrySendError::Disconnected(_)) => {
                self.dropped.fetch_add(1, Ordering::Relaxed);
            }
        }
    }

    /// A text at `level`.
    pub fn text(&self, level: Level, stamp_ns: i64, text: impl Into<String>) {
        if level >= self.level {
            self.say(level, stamp_ns, Say::Text(text.into()));
        }
    }

    /// Lines dropped since the writer last told.
    pub fn dropped(&self) -> u64 {
        self.dropped.load(Ordering::Relaxed)
    }
}

impl Writer {
    /// Waits up to `wait` for the writer to write what is queued (every [`Log`] clone must be
    /// dropped first); true when it did. A writer stuck on a blocked stderr is left behind.
    pub fn close(self, wait: Duration) -> bool {
        self.done.recv_timeout(wait).is_ok()
    }
}

/// The writer: each line to every sink, within the budget; what was dropped is told with the
/// next line written, and at the end.
fn write_all(rx: &Receiver<Line>, sinks: &mut [Box<dyn Sink>], dropped: &AtomicU64) {
    let mut budget = Budget::default();
    let mut last_stamp_ns = 0;
    let tell = |sinks: &mut [Box<dyn Sink>], stamp_ns: i64| {
        let lost = dropped.swap(0, Ordering::Relaxed);
        if lost > 0 {
            let text =
                format!("{lost} log lines dropped (the queue was full, or over {MAX_LINES_PER_S} a second)");
            for sink in sinks.iter_mut() {
                sink.write(Level::Warn, stamp_ns, &text);
            }
        }
    };
    for line in rx {
        if !budget.take(Instant::now()) {
            dropped.fetch_add(1, Ordering::Relaxed);
            continue;
        }
        let text = match &line.say {
            Say::Notice(n) => n.to_string(),
            Say::Text(t) => t.clone(),
        };
        tell(sinks, line.stamp_ns);
        for sink in sinks.iter_mut() {
            sink.write(line.level, line.stamp_ns, &text);
        }
        last_stamp_ns = line.stamp_ns;
    }
    tell(sinks, last_stamp_ns);
}

/// At most [`MAX_LINES_PER_S`] lines in each second.
#[derive(Debug, Default)]
struct Budget {
    since: Option<Instant>,
    used: u32,
}

impl Budget {
    fn take(&mut self, now: Instant) -> bool {
        match self.since {
            Some(t) if now.duration_since(t) < Duration::from_secs(1) => {}
            _ => (self.since, self.used) = (Some(now), 0),
        }
        self.used += 1;
        self.used <= MAX_LINES_PER_S
    }
}

/// A notice's severity in the log.
pub fn level_of(notice: &Notice) -> Level {
    match notice {
        Notice::State(s) if s.starts_with("stopped") => Level::Warn,
        Notice::State(_) | Notice::Goal(_) | Notice::GoalPending => Level::Info,
        Notice::Gravity(_) | Notice::ImuUnprovided => Level::Error,
        Notice::Output(o) if o.verdict == OutputMatch::OtherType => Level::Error,
        Notice::Rate { .. }
        | Notice::GoalRefused(_)
        | Notice::NoOdometry
        | Notice::BadExternalLimit
        | Notice::ClockBack(_)
        | Notice::FrameChanged
        | Notice::PoseJump(_)
        | Notice::OdometryReset
        | Notice::ClockStalled
        | Notice::NoProgress(_)
        | Notice::Output(_) => Level::Warn,
    }
}

/// rcl's logger name of a node: the namespace's segments, then the name, joined by dots.
pub fn logger_name(namespace: &str, name: &str) -> String {
    namespace.split('/').filter(|s| !s.is_empty()).chain(std::iter::once(name)).collect::<Vec<_>>().join(".")
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::Mutex;

    struct Collect(Arc<Mutex<Vec<(Level, String)>>>);

    impl Sink for Collect {
        fn write(&mut self, level: Level, _stamp_ns: i64, text: &str) {
            self.0.lock().unwrap().push((level, text.to_owned()));
        }
    }

    /// A sink that never returns (stderr into a pipe nobody drains), and says when it is stuck.
    struct Stuck(std::sync::mpsc::Sender<()>);

    impl Sink for Stuck {
        fn write(&mut self, _: Level, _: i64, _: &str) {
            let _ = self.0.send(());
            std::thread::sleep(Duration::from_secs(3600));
        }
    }

    #[test]
    fn lines_below_the_level_are_not_written_and_the_rest_are_in_order() {
        let seen = Arc::new(Mutex::new(Vec::new()));
        let (log, writer) = Log::start(Level::Warn, vec![Box::new(Collect(Arc::clone(&seen)))]).unwrap();
        log.text(Level::Info, 0, "hidden");
        log.text(Level::Warn, 0, "first");
        log.say(Level::Error, 0, Say::Notice(Notice::GoalPending));
        drop(log);
        assert!(writer.close(Duration::from_secs(5)));
        let seen = seen.lock().unwrap();
        assert_eq!(seen.len(), 2, "{seen:?}");
        assert_eq!(seen[0], (Level::Warn, "first".to_owned()));
        assert!(seen[1].1.starts_with("goal waits"), "{seen:?}");
    }

    #[test]
    fn a_blocked_sink_never_blocks_the_caller() {
        let (stuck_tx, stuck) = std::sync::mpsc::channel();
        let (log, writer) = Log::start(Level::Info, vec![Box::new(Stuck(stuck_tx))]).unwrap();
        // The writer takes a first line and blocks on it (having told the drops so far: none).
        log.text(Level::Warn, 0, "first");
        stuck.recv_timeout(Duration::from_secs(5)).unwrap();
        let start = Instant::now();
        for k in 0..10_000 {
            log.text(Level::Warn, 0, format!("line {k}"));
        }
        assert!(start.elapsed() < Duration::from_secs(2), "the caller waited {:?}", start.elapsed());
        // The queue holds 256, the writer is stuck on the first: the rest are counted as dropped.
        assert_eq!(log.dropped(), 10_000 - QUEUE as u64, "{}", log.dropped());
        drop(log);
        assert!(!writer.close(Duration::from_millis(50)));
    }

    #[test]
    fn a_flood_is_cut_to_the_budget_and_the_cut_is_told() {
        let seen = Arc::new(Mutex::new(Vec::new()));
        let (log, writer) = Log::start(Level::Info, vec![Box::new(Collect(Arc::clone(&seen)))]).unwrap();
        for k in 0..200 {
            log.text(Level::Info, 0, format!("line {k}"));
        }
        drop(log);
        assert!(writer.close(Duration::from_secs(5)));
        let seen = seen.lock().unwrap();
        // The budget's lines, then the count of the rest (unless the flood spanned a second).
        assert!(seen.len() <= 2 * MAX_LINES_PER_S as usize + 2, "{} lines written", seen.len());
        let (_, last) = seen.last().unwrap();
        assert!(last.ends_with("a second)") && last.contains("log lines dropped"), "{last}");
    }

    #[test]
    fn logger_names_are_rcls() {
        // As rclpy names them (checked with rclpy: Node("lqri", namespace="/j100_0003/sub")).
        assert_eq!(logger_name("/j100_0003/sub", "lqri"), "j100_0003.sub.lqri");
        assert_eq!(logger_name("", "lqri"), "lqri");
        assert_eq!(logger_name("/", "lqri"), "lqri");
    }
}
