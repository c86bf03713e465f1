//! Opening a log: a CSV or MCAP file told apart by its first bytes, read once (so a pipe or
//! `/dev/stdin` works), and what to say of a ROS 2 bag or a folder given instead.

use std::io::Read;
use std::path::Path;

use crate::csv_log::{CsvColumns, LineLimit};
use crate::error::LogError;
use crate::inputs::MAX_LOG_BYTES;

/// A log opened and recognised.
pub enum OpenLog {
    /// A CSV file: the bytes read to recognise it, then the rest of the file.
    Csv(Box<dyn Read>),
    /// An MCAP file, whole.
    Mcap(Vec<u8>),
}

/// Bytes read to recognise a file: SQLite's 16-byte header, MCAP's 8-byte magic.
const SNIFF_BYTES: usize = 16;

/// Opens `path` once and tells what it is: an MCAP file (read whole), a CSV file (to be
/// streamed), or a ROS 2 bag or folder (an error saying what to do).
pub fn open_log(path: &Path) -> Result<OpenLog, LogError> {
    if let Some(e) = not_a_log(path) {
        return Err(e);
    }
    let file = path.display().to_string();
    let io = |error| LogError::Io { file: file.clone(), error };
    let mut reader = std::fs::File::open(path).map_err(io)?;
    let mut head = Vec::with_capacity(SNIFF_BYTES);
    // A pipe may hand out fewer bytes a read than asked for.
    (&mut reader).take(SNIFF_BYTES as u64).read_to_end(&mut head).map_err(io)?;
    if head.starts_with(b"SQLite format 3\0") {
        return Err(LogError::NotALog { file, what: SQLITE.to_owned() });
    }
    if crate::mcap_in::is_mcap(&head) {
        // A file, or a pipe that may never end: held to the limit of a log either way.
        let rest = MAX_LOG_BYTES.saturating_sub(head.len() as u64);
        let Some(more) = crate::inputs::read_bounded_from(reader, rest).map_err(io)? else {
            let limit = crate::inputs::size_text(MAX_LOG_BYTES);
            return Err(LogError::TooLarge { file, limit, what: "a log read whole (an MCAP file)".into() });
        };
        let mut bytes = head;
        bytes.extend_from_slice(&more);
        return Ok(OpenLog::Mcap(bytes));
    }
    Ok(OpenLog::Csv(Box::new(std::io::Cursor::new(head).chain(reader))))
}

const SQLITE: &str = "a ROS 2 bag in SQLite storage (.db3): convert it to MCAP first, with `ros2 bag convert` \
                      or the mcap CLI's `mcap convert BAG.db3 out.mcap`, and give the .mcap file";

/// What to say of a path that is a rosbag2 folder or another folder rather than a log:
/// `None` for anything else (a ROS 2 bag's SQLite file is recognised by [`open_log`]).
pub fn not_a_log(path: &Path) -> Option<LogError> {
    if !path.is_dir() {
        return None;
    }
    let mcaps: Vec<String> = std::fs::read_dir(path)
        .map(|d| {
            d.flatten()
                .map(|e| e.path())
                .filter(|p| p.extension().is_some_and(|x| x == "mcap"))
                .map(|p| p.display().to_string())
                .collect()
        })
        .unwrap_or_default();
    let what = match (path.join("metadata.yaml").is_file(), mcaps.first()) {
        (true, Some(m)) => format!("a rosbag2 folder with MCAP storage: give its file, {m}"),
        (true, None) => {
            "a rosbag2 folder (SQLite storage): convert it to MCAP first, with `ros2 bag convert` \
                         or the mcap CLI's `mcap convert BAG.db3 out.mcap`, and give the .mcap file"
                .to_owned()
        }
        (false, _) => "a folder, not a log: give a CSV or MCAP file".to_owned(),
    };
    Some(LogError::NotALog { file: path.display().to_string(), what })
}

/// Reads the named columns of a CSV log on disk (or a pipe). An MCAP file or a ROS 2 bag
/// given here is named as such, not parsed as CSV.
pub fn read_csv_file(
    path: &Path,
    time_column: &str,
    signal_columns: &[&str],
) -> Result<CsvColumns, LogError> {
    read_csv_file_optional(path, time_column, signal_columns, &[])
}

/// [`read_csv_file`] with the columns `optional` too, if the header has them all
/// ([`read_csv_optional`](crate::csv_log::read_csv_optional)); the file is read once.
pub fn read_csv_file_optional(
    path: &Path,
    time_column: &str,
    signal_columns: &[&str],
    optional: &[&str],
) -> Result<CsvColumns, LogError> {
    let source = path.display().to_string();
    match open_log(path)? {
        OpenLog::Csv(reader) => crate::csv_log::read_csv_optional(
            LineLimit::new(std::io::BufReader::new(reader)),
            &source,
            time_column,
            signal_columns,
            optional,
        ),
        OpenLog::Mcap(_) => Err(LogError::NotALog {
            file: source,
            what: "an MCAP file, where a CSV log is expected".to_owned(),
        }),
    }
}
