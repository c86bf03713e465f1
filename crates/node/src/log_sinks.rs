//! Where the node's log goes: stderr, with the command's prefix, and `/rosout`.

use std::io::Write;

use ros2_client::rosout::{NodeLoggingHandle, RosoutRaw};

use crate::log::{Level, Sink};

/// Lines on stderr, as `PREFIX: text`, control characters escaped (a peer's frame id reaches
/// the text). A write that fails is dropped: the log must not stop the node.
pub struct Stderr {
    /// `lqri node`.
    pub prefix: String,
}

impl Sink for Stderr {
    fn write(&mut self, _level: Level, _stamp_ns: i64, text: &str) {
        let mut err = std::io::stderr().lock();
        let _ = writeln!(err, "{}: {}", self.prefix, lqri_core::error::terminal_safe(text));
    }
}

/// Lines on `/rosout` as `rcl_interfaces/msg/Log`, under the node's logger name.
pub struct Rosout {
    /// The node's `/rosout` writer.
    pub handle: NodeLoggingHandle,
    /// rcl's logger name of the node ([`crate::log::logger_name`]).
    pub logger: String,
}

impl Sink for Rosout {
    fn write(&mut self, level: Level, stamp_ns: i64, text: &str) {
        let level = match level {
            Level::Debug => ros2_client::ros2::LogLevel::Debug,
            Level::Info => ros2_client::ros2::LogLevel::Info,
            Level::Warn => ros2_client::ros2::LogLevel::Warn,
            Level::Error => ros2_client::ros2::LogLevel::Error,
            Level::Fatal => ros2_client::ros2::LogLevel::Fatal,
        };
        let stamp = ros2_client::builtin_interfaces::Time::from_nanos(stamp_ns);
        self.handle.rosout_raw(stamp, level, &self.logger, text, "lqri node", "", 0);
    }
}
