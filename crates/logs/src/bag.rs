//! rosbag2 folders (`ros2 bag record`): `metadata.yaml` names the storage and its files. MCAP
//! storage (Jazzy's default) is read file by file; SQLite storage (Humble's default, `.db3`)
//! is read with SQLite itself and handed on as MCAP, so one reader decodes both.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use crate::error::LogError;
use crate::inputs::{MAX_LOG_BYTES, MAX_METADATA_BYTES, read_bounded};

/// How a bag stores its messages.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Storage {
    /// `storage_identifier: mcap`.
    Mcap,
    /// `storage_identifier: sqlite3`.
    Sqlite3,
}

/// A rosbag2 folder.
#[derive(Debug, Clone, PartialEq)]
pub struct Bag {
    /// Its storage.
    pub storage: Storage,
    /// Its storage files, in the order `metadata.yaml` lists them.
    pub files: Vec<PathBuf>,
}

/// True for a folder holding a `metadata.yaml`.
pub fn is_bag(path: &Path) -> bool {
    path.is_dir() && path.join("metadata.yaml").is_file()
}

/// The bag in folder `dir`, from its `metadata.yaml`.
pub fn open_bag(dir: &Path) -> Result<Bag, LogError> {
    let meta = dir.join("metadata.yaml");
    let file = meta.display().to_string();
    let bad = |message: String| LogError::Bag { file: file.clone(), message };
    let bytes = read_bounded(&meta, MAX_METADATA_BYTES, "a bag's metadata.yaml")?;
    let text = String::from_utf8(bytes)
        .map_err(|e| bad(format!("not UTF-8 text (byte {})", e.utf8_error().valid_up_to())))?;
    let docs = lqri_files::yaml::load_plain(&text).map_err(|e| bad(format!("not YAML: {e}")))?;
    let info = &docs.first().ok_or_else(|| bad("empty".into()))?["rosbag2_bagfile_information"];
    let storage = match info["storage_identifier"].as_str() {
        Some("mcap") => Storage::Mcap,
        Some("sqlite3") => Storage::Sqlite3,
        Some(other) => return Err(bad(format!("storage {other}: this reader takes mcap and sqlite3"))),
        None => return Err(bad("no rosbag2_bagfile_information.storage_identifier".into())),
    };
    let files: Vec<PathBuf> = info["relative_file_paths"]
        .as_vec()
        .ok_or_else(|| bad("no rosbag2_bagfile_information.relative_file_paths".into()))?
        .iter()
        .map(|p| {
            p.as_str()
                .map(|p| storage_path(dir, p))
                .ok_or_else(|| bad("a relative file path that is not text".into()))
        })
        .collect::<Result<_, _>>()?;
    if files.is_empty() {
        return Err(bad("no storage file listed".into()));
    }
    if let Some(missing) = files.iter().find(|f| !f.is_file()) {
        return Err(bad(format!("lists {}, which is not a file", missing.display())));
    }
    for (i, f) in files.iter().enumerate() {
        if let Some(earlier) = files.iter().take(i).find(|e| crate::inputs::same_file(f, e)) {
            return Err(bad(format!(
                "lists {} again (as {}): its messages would be read twice",
                earlier.display(),
                f.display()
            )));
        }
    }
    // Each file is read whole in its turn: their sum is held to the one limit of a log.
    let total: u64 = files.iter().map(|f| std::fs::metadata(f).map_or(0, |m| m.len())).sum();
    if total > MAX_LOG_BYTES {
        return Err(LogError::TooLarge {
            file,
            limit: crate::inputs::size_text(MAX_LOG_BYTES),
            what: format!("a log (its {} storage files hold {total} bytes)", files.len()),
        });
    }
    Ok(Bag { storage, files })
}

/// Where a listed storage file is: relative to the bag's folder, or (bags of metadata
/// version 4 and before, which list `BAG/BAG_0.db3`) to the folder above it.
fn storage_path(dir: &Path, listed: &str) -> PathBuf {
    let inside = dir.join(listed);
    match dir.parent() {
        Some(parent) if !inside.is_file() && parent.join(listed).is_file() => parent.join(listed),
        _ => inside,
    }
}

/// What a bag holds for the ratio: its IMU columns and, if asked for, its odometry.
#[derive(Debug, Clone, PartialEq)]
pub struct BagLog {
    /// The IMU's time and signal columns, every storage file's one after the other.
    pub imu: crate::CsvColumns,
    /// Its `nav_msgs/msg/Odometry`, joined across the files, when asked for.
    pub odometry: Option<crate::SpeedTrack>,
}

/// Reads the bag in `dir` as one log, its storage files one after the other: the IMU as
/// [`read_mcap_imu`](crate::read_mcap_imu) reads one file (`imu_topic`, `time`, `signals`),
/// and, if `odometry` is given, the odometry as [`read_mcap_odometry`](crate::read_mcap_odometry)
/// does (`Some(None)`: the first odometry topic). The one reader of bags, for `analyze`, `tune`
/// and `terrain fit`.
pub fn read_bag(
    dir: &Path,
    imu_topic: Option<&str>,
    time: crate::TimeSource,
    signals: &[&str],
    odometry: Option<Option<&str>>,
) -> Result<BagLog, LogError> {
    let bag = open_bag(dir)?;
    let mut imu: Option<crate::CsvColumns> = None;
    let mut tracks = Vec::with_capacity(bag.files.len());
    for file in mcap_files(&bag) {
        let (name, bytes) = file?;
        let part = crate::read_mcap_imu(&bytes, &name, imu_topic, time, signals)?;
        match &mut imu {
            None => imu = Some(crate::CsvColumns { source: dir.display().to_string(), ..part }),
            Some(all) => {
                all.time_s.extend(part.time_s);
                for (column, more) in all.signals.iter_mut().zip(part.signals) {
                    column.extend(more);
                }
            }
        }
        if let Some(topic) = odometry {
            tracks.push(crate::read_mcap_odometry(&bytes, &name, topic)?);
        }
    }
    // `open_bag` refuses a bag that lists no file.
    let imu = imu.ok_or_else(|| LogError::Bag {
        file: dir.join("metadata.yaml").display().to_string(),
        message: "no storage file".into(),
    })?;
    Ok(BagLog { imu, odometry: odometry.map(|_| crate::SpeedTrack::joined(&tracks)) })
}

/// Each storage file of `bag` as MCAP bytes, in order, read one at a time as the iterator
/// is advanced (a bag's files are never all in memory at once).
pub fn mcap_files(bag: &Bag) -> impl Iterator<Item = Result<(String, Vec<u8>), LogError>> + '_ {
    bag.files.iter().map(|path| {
        let name = path.display().to_string();
        let bytes = match bag.storage {
            Storage::Mcap => read_bounded(path, MAX_LOG_BYTES, "a log")?,
            Storage::Sqlite3 => sqlite_as_mcap(path)?,
        };
        Ok((name, bytes))
    })
}

/// The messages of a rosbag2 SQLite file (its `topics` and `messages` tables: rosbag2's
/// `sqlite3` storage plugin) written as an MCAP file in memory, CDR data untouched.
fn sqlite_as_mcap(path: &Path) -> Result<Vec<u8>, LogError> {
    let file = path.display().to_string();
    let bad = |e: &dyn std::fmt::Display| LogError::Bag { file: file.clone(), message: e.to_string() };
    let db = rusqlite::Connection::open_with_flags(path, rusqlite::OpenFlags::SQLITE_OPEN_READ_ONLY)
        .map_err(|e| bad(&e))?;
    let mut writer = mcap::WriteOptions::new()
        .profile("ros2")
        .compression(None)
        .create(std::io::Cursor::new(Vec::new()))
        .map_err(|e| bad(&e))?;
    let mut channels = BTreeMap::new();
    {
        let mut topics = db
            .prepare("SELECT id, name, type, serialization_format FROM topics")
            .map_err(|e| bad(&format!("no rosbag2 topics table ({e})")))?;
        let rows = topics
            .query_map([], |row| {
                Ok((
                    row.get::<_, i64>(0)?,
                    row.get::<_, String>(1)?,
                    row.get::<_, String>(2)?,
                    row.get::<_, String>(3)?,
                ))
            })
            .map_err(|e| bad(&e))?;
        for row in rows {
            let (id, name, type_name, format) = row.map_err(|e| bad(&e))?;
            let schema = writer.add_schema(&type_name, "ros2msg", b"").map_err(|e| bad(&e))?;
            let channel =
                writer.add_channel(schema, &name, &format, &BTreeMap::new()).map_err(|e| bad(&e))?;
            channels.insert(id, channel);
        }
    }
    let mut messages = db
        .prepare("SELECT topic_id, timestamp, data FROM messages ORDER BY timestamp, id")
        .map_err(|e| bad(&format!("no rosbag2 messages table ({e})")))?;
    let mut rows = messages.query([]).map_err(|e| bad(&e))?;
    let mut sequence = 0u32;
    while let Some(row) = rows.next().map_err(|e| bad(&e))? {
        let (topic_id, stamp_ns, data): (i64, i64, Vec<u8>) = (
            row.get(0).map_err(|e| bad(&e))?,
            row.get(1).map_err(|e| bad(&e))?,
            row.get(2).map_err(|e| bad(&e))?,
        );
        let channel_id = *channels.get(&topic_id).ok_or_else(|| {
            bad(&format!("message {sequence} names topic id {topic_id}, not in the topics table"))
        })?;
        let time = u64::try_from(stamp_ns).unwrap_or(0);
        let header =
            mcap::records::MessageHeader { channel_id, sequence, log_time: time, publish_time: time };
        writer.write_to_known_channel(&header, &data).map_err(|e| bad(&e))?;
        sequence = sequence.wrapping_add(1);
    }
    writer.finish().map_err(|e| bad(&e))?;
    Ok(writer.into_inner().into_inner())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn folder(name: &str, metadata: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("lqri-bag-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join("metadata.yaml"), metadata).unwrap();
        dir
    }

    const HEAD: &str = "rosbag2_bagfile_information:\n  version: 5\n";

    #[test]
    fn metadata_faults_are_named() {
        let dir = folder(
            "storage",
            &format!("{HEAD}  storage_identifier: rosbag_v2\n  relative_file_paths:\n    - a.bag\n"),
        );
        assert!(open_bag(&dir).unwrap_err().to_string().contains("storage rosbag_v2"));
        let dir = folder(
            "missing",
            &format!("{HEAD}  storage_identifier: sqlite3\n  relative_file_paths:\n    - gone_0.db3\n"),
        );
        let e = open_bag(&dir).unwrap_err().to_string();
        assert!(e.contains("gone_0.db3") && e.contains("not a file"), "{e}");
        let dir = folder("yaml", "rosbag2_bagfile_information: [\n");
        assert!(open_bag(&dir).unwrap_err().to_string().contains("not YAML"));
    }

    #[test]
    fn an_sqlite_bag_becomes_mcap_with_its_messages() {
        let dir = folder(
            "sqlite",
            &format!("{HEAD}  storage_identifier: sqlite3\n  relative_file_paths:\n    - b_0.db3\n"),
        );
        let db = rusqlite::Connection::open(dir.join("b_0.db3")).unwrap();
        db.execute_batch(
            "CREATE TABLE topics(id INTEGER PRIMARY KEY, name TEXT, type TEXT, serialization_format TEXT, offered_qos_profiles TEXT);
             CREATE TABLE messages(id INTEGER PRIMARY KEY, topic_id INTEGER, timestamp INTEGER, data BLOB);
             INSERT INTO topics VALUES (1, '/x', 'std_msgs/msg/Float64', 'cdr', '');
             INSERT INTO messages VALUES (1, 1, 2000, x'0001000000000000000000000000f03f');
             INSERT INTO messages VALUES (2, 1, 1000, x'00010000000000000000000000000040');",
        )
        .unwrap();
        drop(db);
        let bag = open_bag(&dir).unwrap();
        assert_eq!(bag.storage, Storage::Sqlite3);
        let files: Vec<_> = mcap_files(&bag).collect::<Result<_, _>>().unwrap();
        let (_, bytes) = &files[0];
        let messages: Vec<_> = mcap::MessageStream::new(bytes).unwrap().map(Result::unwrap).collect();
        assert_eq!(messages.len(), 2);
        // In time order, data untouched.
        assert_eq!(messages[0].log_time, 1000);
        assert_eq!(messages[0].channel.topic, "/x");
        assert_eq!(messages[1].data.as_ref(), &[0, 1, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0xf0, 0x3f]);
        let e = mcap_files(&Bag { storage: Storage::Sqlite3, files: vec![dir.join("metadata.yaml")] })
            .next()
            .unwrap()
            .unwrap_err();
        assert!(e.to_string().contains("metadata.yaml"), "{e}");
    }
}
