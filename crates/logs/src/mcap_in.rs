//! Reading `sensor_msgs/msg/Imu` samples from a ROS 2 MCAP file.

use lqri_msgs::{Imu, Message, decode};

use crate::csv_log::CsvColumns;
use crate::error::LogError;

/// The 8 bytes every MCAP file starts with.
pub const MCAP_MAGIC: &[u8; 8] = b"\x89MCAP0\r\n";

/// Which clock stamps a sample.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum TimeSource {
    /// The message's `header.stamp` (the sensor's time).
    #[default]
    Header,
    /// The MCAP log time (when the recorder received it).
    Log,
}

/// Where an MCAP file's record framing breaks, if it does: each top-level record is an
/// opcode byte, a little-endian `u64` length and that many bytes, after the 8-byte magic,
/// and the file ends with the magic again. The reader's own errors do not say where in the
/// file they happened; this does, for a truncated or overwritten file.
pub fn framing_fault(bytes: &[u8]) -> Option<String> {
    let mut pos = MCAP_MAGIC.len();
    let end = bytes.len();
    while pos < end {
        if bytes[pos..].starts_with(MCAP_MAGIC) && pos + MCAP_MAGIC.len() == end {
            return None;
        }
        if end - pos < 9 {
            return Some(format!(
                "the file ends at byte {end} inside the record header at byte offset {pos}"
            ));
        }
        let mut len = [0u8; 8];
        len.copy_from_slice(&bytes[pos + 1..pos + 9]);
        let len = u64::from_le_bytes(len);
        let body = pos as u64 + 9;
        if body.saturating_add(len) > end as u64 {
            return Some(format!(
                "the record at byte offset {pos} (opcode 0x{:02x}) claims {len} bytes but the file ends at byte {end}",
                bytes[pos]
            ));
        }
        pos = (body + len) as usize;
    }
    Some(format!("no closing magic: the file ends at byte {end} after its last whole record"))
}

/// A reader's error with the place its framing breaks, if found.
pub(crate) fn with_offset(bytes: &[u8], message: String) -> String {
    match framing_fault(bytes) {
        Some(place) => format!("{message} ({place})"),
        None => message,
    }
}

/// True when `bytes` start like an MCAP file.
pub fn is_mcap(bytes: &[u8]) -> bool {
    bytes.starts_with(MCAP_MAGIC)
}

/// Reads the linear acceleration `axes` (`x`, `y`, `z`) of the Imu messages on `topic` (or
/// on the first Imu topic) in log order. Samples with a non-finite value are kept (they are
/// rejected and counted downstream). Errors name the file and the message at fault.
pub fn read_mcap_imu(
    bytes: &[u8],
    source: &str,
    topic: Option<&str>,
    time: TimeSource,
    axes: &[&str],
) -> Result<CsvColumns, LogError> {
    let err = |message: String| LogError::Mcap { file: source.to_owned(), message };
    if !is_mcap(bytes) {
        return Err(err("not an MCAP file (no MCAP magic at offset 0)".into()));
    }
    let axis_index: Vec<usize> = axes
        .iter()
        .map(|a| match a.trim_start_matches('a') {
            "x" => Ok(0),
            "y" => Ok(1),
            "z" => Ok(2),
            _ => {
                Err(LogError::Config(lqri_core::ConfigError::new("--signal", a, "x, y or z (or ax, ay, az)")))
            }
        })
        .collect::<Result<_, _>>()?;
    let stream = mcap::MessageStream::new(bytes).map_err(|e| err(with_offset(bytes, e.to_string())))?;
    let mut out = CsvColumns {
        source: source.to_owned(),
        time_s: Vec::new(),
        signals: vec![Vec::new(); axes.len()],
        signal_names: axes.iter().map(|a| (*a).to_owned()).collect(),
    };
    let mut chosen: Option<String> = topic.map(str::to_owned);
    let mut topics_seen: Vec<(String, String)> = Vec::new();
    for (index, message) in stream.enumerate() {
        let message = message.map_err(|e| err(with_offset(bytes, format!("after message {index}: {e}"))))?;
        let ch = &message.channel;
        let schema = ch.schema.as_ref().map_or("", |s| s.name.as_str());
        if !topics_seen.iter().any(|(t, _)| *t == ch.topic) {
            topics_seen.push((ch.topic.clone(), schema.to_owned()));
        }
        let is_imu = schema == Imu::NAME || schema == "sensor_msgs/Imu";
        match &chosen {
            Some(t) if *t != ch.topic => continue,
            Some(_) if !is_imu => {
                return Err(err(format!("topic {} carries {schema}, not {}", ch.topic, Imu::NAME)));
            }
            None if !is_imu => continue,
            None => chosen = Some(ch.topic.clone()),
            Some(_) => {}
        }
        if ch.message_encoding != "cdr" {
            return Err(err(format!("topic {} is encoded as {}, not cdr", ch.topic, ch.message_encoding)));
        }
        let imu: Imu = decode(&message.data).map_err(|e| {
            err(format!("message {index} on {} (log time {} ns): {e}", ch.topic, message.log_time))
        })?;
        out.time_s.push(match time {
            TimeSource::Header => imu.header.stamp.seconds(),
            TimeSource::Log => message.log_time as f64 * 1e-9,
        });
        let a = [imu.linear_acceleration.x, imu.linear_acceleration.y, imu.linear_acceleration.z];
        for (col, &i) in out.signals.iter_mut().zip(&axis_index) {
            col.push(a[i]);
        }
    }
    if out.time_s.is_empty() {
        let listed: Vec<String> = topics_seen.iter().map(|(t, s)| format!("{t} ({s})")).collect();
        return Err(err(match topic {
            Some(t) => format!("no messages on topic {t} (topics: {})", listed.join(", ")),
            None => format!("no {} topic (topics: {})", Imu::NAME, listed.join(", ")),
        }));
    }
    Ok(out)
}
