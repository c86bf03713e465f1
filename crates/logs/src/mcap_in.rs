//! Reading `sensor_msgs/msg/Imu` samples from a ROS 2 MCAP file.
// A parser of bytes from any file: every access is checked, none indexes.
#![deny(clippy::indexing_slicing)]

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

/// Where an MCAP file's record framing breaks or a record does not parse, if one does: each top-level record is an
/// opcode byte, a little-endian `u64` length and that many bytes, after the 8-byte magic,
/// and the file ends with the magic again. The reader's own errors do not say where in the
/// file they happened; this does, for a truncated or overwritten file.
pub fn framing_fault(bytes: &[u8]) -> Option<String> {
    let mut pos = MCAP_MAGIC.len();
    let end = bytes.len();
    while let Some(rest) = bytes.get(pos..).filter(|r| !r.is_empty()) {
        if rest == MCAP_MAGIC {
            return None;
        }
        let len = rest.get(1..9).and_then(|b| b.try_into().ok()).map(u64::from_le_bytes);
        let (Some(&opcode), Some(len)) = (rest.first(), len) else {
            return Some(format!(
                "the file ends at byte {end} inside the record header at byte offset {pos}"
            ));
        };
        let start = pos + 9;
        let Some(body) = usize::try_from(len)
            .ok()
            .and_then(|l| start.checked_add(l))
            .and_then(|next| bytes.get(start..next))
        else {
            return Some(format!(
                "the record at byte offset {pos} (opcode 0x{opcode:02x}) claims {len} bytes but the file ends at byte {end}"
            ));
        };
        // A chunk's own contents are checked by `integrity_fault`; here only its header must parse.
        if let Err(e) = mcap::parse_record(opcode, body) {
            return Some(format!(
                "the record at byte offset {pos} (opcode 0x{opcode:02x}) does not parse: {e}"
            ));
        }
        pos = start + body.len();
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

/// Every message of an MCAP file in order, with chunk CRCs checked (where the writer stored
/// one) and zstd- or lz4-compressed chunks read. A chunk that claims an impossible size is
/// refused first: the reader would try to allocate it (a fuzzed file asked for 4·10¹⁸ bytes).
pub(crate) fn message_stream(bytes: &[u8]) -> Result<mcap::MessageStream<'_>, String> {
    if let Some(fault) = integrity_fault(bytes) {
        return Err(fault);
    }
    mcap::MessageStream::new_with_options(bytes, mcap::read::Options::ValidateChunkCrcs.into())
        .map_err(|e| e.to_string())
}

/// Largest decompressed chunk accepted, bytes, and the largest ratio to its compressed size.
const MAX_CHUNK_BYTES: u64 = 1 << 30;
const MAX_CHUNK_RATIO: u64 = 2000;

/// The first record that cannot be read safely, as a place in the file: one whose length runs
/// past the end of the file, or a chunk that states a
/// decompressed size its records cannot hold (more than 2000 times and 1 MiB more than their
/// length, or 1 GiB), does not decompress to it, fails its CRC, or holds a record longer than
/// its contents or that does not parse; or a data section that fails the CRC its Data End
/// record states.
pub fn integrity_fault(bytes: &[u8]) -> Option<String> {
    let mut pos = MCAP_MAGIC.len();
    while pos + 9 <= bytes.len() {
        let len = u64::from_le_bytes(bytes.get(pos + 1..pos + 9)?.try_into().ok()?);
        let start = pos + 9;
        let opcode = *bytes.get(pos)?;
        // The reader slices and reserves a record's stated length before it looks at the
        // file's size: a length past the end panicked it (u64::MAX) or reserved 4 GiB.
        let Some(body) =
            usize::try_from(len).ok().and_then(|l| start.checked_add(l)).and_then(|e| bytes.get(start..e))
        else {
            return Some(format!(
                "the record at byte offset {pos} (opcode 0x{opcode:02x}) claims {len} bytes but the file ends at byte {}",
                bytes.len()
            ));
        };
        // Data End: the CRC of every byte before it, where the writer stored one (a file
        // without chunks has no other check on its messages).
        if opcode == 0x0f
            && let Some(saved) = body.get(..4).and_then(|b| b.try_into().ok()).map(u32::from_le_bytes)
            && saved != 0
        {
            let computed = crc32fast::hash(bytes.get(..pos)?);
            if saved != computed {
                return Some(format!(
                    "the data section (bytes 0 to {pos}) fails its CRC: stored {saved:08x}, computed {computed:08x}"
                ));
            }
        }
        if opcode == 0x06
            && let Some(fault) = chunk_fault(pos, body)
        {
            return Some(fault);
        }
        pos = start + body.len();
    }
    None
}

/// The chunk record at byte offset `pos`, whose body is `body`: a fault if its header, its
/// stated size, its decompression, its CRC or its records are not what they must be.
fn chunk_fault(pos: usize, body: &[u8]) -> Option<String> {
    let fault = |what: String| Some(format!("the chunk at byte offset {pos} {what}"));
    let u64_at = |at: usize| body.get(at..at + 8).and_then(|b| b.try_into().ok()).map(u64::from_le_bytes);
    let Some(name_len) = body.get(28..32).and_then(|b| b.try_into().ok()).map(u32::from_le_bytes) else {
        return fault("is cut inside its header".into());
    };
    let name_len = name_len as usize;
    let (Some(size), Some(compression)) = (u64_at(16), body.get(32..32usize.saturating_add(name_len))) else {
        return fault("is cut inside its header".into());
    };
    // What the records can really hold: the bytes present after the header.
    let present = body.len().saturating_sub(40 + name_len) as u64;
    let bad = if compression.is_empty() {
        size > present
    } else {
        size > MAX_CHUNK_BYTES || size > present.saturating_mul(MAX_CHUNK_RATIO).saturating_add(1 << 20)
    };
    if bad {
        return fault(format!("claims {size} bytes decompressed from {present} bytes of records"));
    }
    // The reader trusts the chunk's contents: a record length inside it, once
    // decompressed, is allocated as it stands. Decode the chunk here first and hold it
    // to its stated size, its CRC and record framing.
    if !matches!(compression, b"" | b"zstd" | b"lz4") {
        return fault(format!(
            "is compressed with `{}`, which this reader does not know (it reads zstd, lz4 and none)",
            String::from_utf8_lossy(compression)
        ));
    }
    let records = body.get(40 + name_len..).unwrap_or(&[]);
    let plain = if compression.is_empty() {
        records.get(..usize::try_from(size).ok()?).map(<[u8]>::to_vec)
    } else {
        decompress_bounded(compression, records, size)
    };
    let Some(plain) = plain else {
        return fault("does not decompress to the size it states".into());
    };
    let saved = body.get(24..28).and_then(|b| b.try_into().ok()).map(u32::from_le_bytes).unwrap_or(0);
    if saved != 0 && saved != crc32fast::hash(&plain) {
        return fault(format!("fails its CRC: stored {saved:08x}, computed {:08x}", crc32fast::hash(&plain)));
    }
    if let Some(what) = inner_record_fault(&plain) {
        return fault(what);
    }
    None
}

/// `records` decompressed, if they decompress to exactly `size` bytes (reading at most one
/// more), with a codec this reader knows.
fn decompress_bounded(compression: &[u8], records: &[u8], size: u64) -> Option<Vec<u8>> {
    use std::io::Read;
    let mut out = Vec::new();
    match compression {
        b"zstd" => {
            zstd::stream::read::Decoder::new(records).ok()?.take(size + 1).read_to_end(&mut out).ok()?
        }
        b"lz4" => lz4::Decoder::new(records).ok()?.take(size + 1).read_to_end(&mut out).ok()?,
        _ => return None,
    };
    (out.len() as u64 == size).then_some(out)
}

/// The first record in a chunk's contents whose length runs past their end or whose fields do
/// not parse, as words naming its offset in the contents.
fn inner_record_fault(plain: &[u8]) -> Option<String> {
    let mut pos = 0;
    while pos < plain.len() {
        let len = plain.get(pos + 1..pos + 9).and_then(|b| b.try_into().ok()).map(u64::from_le_bytes);
        let Some(next) = len.and_then(|l| usize::try_from(l).ok()).and_then(|l| (pos + 9).checked_add(l))
        else {
            return Some(format!(
                "holds a record at offset {pos} of its contents longer than the rest of them"
            ));
        };
        let Some(body) = plain.get(pos + 9..next) else {
            return Some(format!(
                "holds a record at offset {pos} of its contents longer than the rest of them"
            ));
        };
        let opcode = plain.get(pos).copied().unwrap_or_default();
        if let Err(e) = mcap::parse_record(opcode, body) {
            return Some(format!(
                "holds a record at offset {pos} of its contents (opcode 0x{opcode:02x}) that does not parse: {e}"
            ));
        }
        pos = next;
    }
    None
}

/// True when `bytes` start like an MCAP file, or are the start of its magic cut short (a file
/// of a few bytes is an MCAP file cut, not a CSV).
pub fn is_mcap(bytes: &[u8]) -> bool {
    bytes.starts_with(MCAP_MAGIC)
        || (!bytes.is_empty() && bytes.len() < MCAP_MAGIC.len() && MCAP_MAGIC.starts_with(bytes))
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
    let axis_of: Vec<fn(&lqri_msgs::Vector3) -> f64> = axes
        .iter()
        .map(|a| match a.trim_start_matches('a') {
            "x" => Ok((|v: &lqri_msgs::Vector3| v.x) as fn(&lqri_msgs::Vector3) -> f64),
            "y" => Ok((|v: &lqri_msgs::Vector3| v.y) as fn(&lqri_msgs::Vector3) -> f64),
            "z" => Ok((|v: &lqri_msgs::Vector3| v.z) as fn(&lqri_msgs::Vector3) -> f64),
            _ => Err(LogError::Config(lqri_core::ConfigError::new("signal", a, "x, y or z (or ax, ay, az)"))),
        })
        .collect::<Result<_, _>>()?;
    let stream = message_stream(bytes).map_err(|e| err(with_offset(bytes, e.to_string())))?;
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
        for (col, axis) in out.signals.iter_mut().zip(&axis_of) {
            col.push(axis(&imu.linear_acceleration));
        }
    }
    if out.time_s.is_empty() {
        let listed: Vec<String> = topics_seen.iter().map(|(t, s)| format!("{t} ({s})")).collect();
        let seen = if listed.is_empty() {
            "no topic in the file has messages".to_owned()
        } else {
            format!("topics with messages: {}", listed.join(", "))
        };
        return Err(err(match topic {
            Some(t) => format!("no messages on topic {t} ({seen})"),
            None => format!("no {} messages ({seen})", Imu::NAME),
        }));
    }
    Ok(out)
}
