//! Writing ROS 2 MCAP files: profile `ros2`, schemas in `ros2msg` with the full definitions,
//! messages in CDR, as `ros2 bag record -s mcap` writes them.

use std::collections::BTreeMap;
use std::io::{Seek, Write};

use lqri_msgs::{Message, encode};

use crate::FileError;

/// A topic added to a [`Ros2McapWriter`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Topic {
    channel_id: u16,
}

/// An MCAP writer for ROS 2 messages.
pub struct Ros2McapWriter<W: Write + Seek> {
    writer: mcap::Writer<W>,
    schemas: BTreeMap<&'static str, u16>,
    sequence: u32,
    name: String,
}

impl<W: Write + Seek> Ros2McapWriter<W> {
    /// A writer on `sink` with uncompressed chunks; `name` names it in errors.
    pub fn new(sink: W, name: &str) -> Result<Self, FileError> {
        Self::with_compression(sink, name, None)
    }

    /// A writer on `sink` whose chunks are compressed with `compression` (as `ros2 bag record
    /// --compression-format zstd` or the Python `mcap` writer's default do).
    pub fn with_compression(
        sink: W,
        name: &str,
        compression: Option<mcap::Compression>,
    ) -> Result<Self, FileError> {
        Self::with_options(sink, name, compression, None)
    }

    /// A writer whose chunks hold about `chunk_bytes` (the mcap crate's default when `None`):
    /// a recording that may be cut short keeps all but its last chunk.
    pub fn with_options(
        sink: W,
        name: &str,
        compression: Option<mcap::Compression>,
        chunk_bytes: Option<u64>,
    ) -> Result<Self, FileError> {
        let mut options = mcap::WriteOptions::new().profile("ros2").compression(compression);
        if let Some(bytes) = chunk_bytes {
            options = options.chunk_size(Some(bytes));
        }
        let writer = options.create(sink).map_err(|e| mcap_error(name, &e))?;
        Ok(Self { writer, schemas: BTreeMap::new(), sequence: 0, name: name.to_owned() })
    }

    /// Adds `topic` carrying messages of type `M`.
    pub fn topic<M: Message>(&mut self, topic: &str) -> Result<Topic, FileError> {
        let schema_id = match self.schemas.get(M::NAME) {
            Some(id) => *id,
            None => {
                let id = self
                    .writer
                    .add_schema(M::NAME, "ros2msg", M::definition().as_bytes())
                    .map_err(|e| mcap_error(&self.name, &e))?;
                self.schemas.insert(M::NAME, id);
                id
            }
        };
        let channel_id = self
            .writer
            .add_channel(schema_id, topic, "cdr", &BTreeMap::new())
            .map_err(|e| mcap_error(&self.name, &e))?;
        Ok(Topic { channel_id })
    }

    /// Writes `message` on `topic`, logged and published at `time_ns` (nanoseconds).
    pub fn write<M: Message>(&mut self, topic: Topic, time_ns: u64, message: &M) -> Result<(), FileError> {
        let data = encode(message)
            .map_err(|e| FileError::Mcap { file: self.name.clone(), message: e.to_string() })?;
        self.write_encoded(topic, time_ns, &data)
    }

    /// Writes `bytes`, a message already in CDR (its encapsulation header included), on
    /// `topic` at `time_ns`.
    pub fn write_encoded(&mut self, topic: Topic, time_ns: u64, bytes: &[u8]) -> Result<(), FileError> {
        let header = mcap::records::MessageHeader {
            channel_id: topic.channel_id,
            sequence: self.sequence,
            log_time: time_ns,
            publish_time: time_ns,
        };
        self.sequence = self.sequence.wrapping_add(1);
        self.writer.write_to_known_channel(&header, bytes).map_err(|e| mcap_error(&self.name, &e))
    }

    /// Writes a metadata record `name` (MCAP's key–value record: what wrote the file, and
    /// how it was configured).
    pub fn metadata(&mut self, name: &str, entries: BTreeMap<String, String>) -> Result<(), FileError> {
        let record = mcap::records::Metadata { name: name.to_owned(), metadata: entries };
        self.writer.write_metadata(&record).map_err(|e| mcap_error(&self.name, &e))
    }

    /// Writes the summary and index; the file is complete after this.
    pub fn finish(mut self) -> Result<(), FileError> {
        self.writer.finish().map(|_| ()).map_err(|e| mcap_error(&self.name, &e))
    }
}

fn mcap_error(file: &str, e: &mcap::McapError) -> FileError {
    // The crate's own words for an I/O error hide it ("I/O error from writing, or reading a
    // compression stream"): a full disk must say "No space left on device".
    let message = match e {
        mcap::McapError::Io(io) => io.to_string(),
        other => other.to_string(),
    };
    FileError::Mcap { file: file.to_owned(), message }
}

/// Seconds to MCAP's nanoseconds (negative and non-finite times become 0).
pub fn to_ns(t_s: f64) -> u64 {
    if t_s.is_finite() && t_s > 0.0 { (t_s * 1e9).round() as u64 } else { 0 }
}
