//! What a log argument reads: every file it resolves to (so that no output lands on one, and
//! no log counts twice under two spellings), and reads bounded by a stated limit (so that a
//! pipe, a padded file or a bag listing one file 2 000 times cannot fill the memory).

use std::io::Read;
use std::path::{Path, PathBuf};

use crate::error::LogError;

/// Largest log read whole (an MCAP file, or all the storage files of a bag together), bytes:
/// hours of IMU and odometry are tens of MiB; a bag with cameras is cut to those topics
/// first (`ros2 bag convert` with a topic list, or `mcap filter`).
pub const MAX_LOG_BYTES: u64 = 4 << 30;

/// Largest `metadata.yaml` of a bag, bytes (a real one is a few KiB).
pub const MAX_METADATA_BYTES: u64 = 1 << 20;

/// Every file the log argument `spec` reads: each of `A.csv,B.csv`; a file as given; for a
/// rosbag2 folder its `metadata.yaml` and each storage file it lists (or, when the bag does
/// not open, every file in the folder, as the read will refuse it before any output).
pub fn resolved_files(spec: &str) -> Vec<PathBuf> {
    let mut files = Vec::new();
    for part in spec.split(',') {
        let path = Path::new(part);
        if !crate::bag::is_bag(path) {
            files.push(path.to_path_buf());
            continue;
        }
        files.push(path.join("metadata.yaml"));
        match crate::bag::open_bag(path) {
            Ok(bag) => files.extend(bag.files),
            Err(_) => files.extend(std::fs::read_dir(path).into_iter().flatten().flatten().map(|e| e.path())),
        }
    }
    files
}

/// The rosbag2 folder among the log arguments `specs` that `output` would be written into,
/// if one: a file added to a bag being read is not the bag's, and a later read may take it.
pub fn inside_bag<'a>(output: &Path, specs: impl IntoIterator<Item = &'a str>) -> Option<PathBuf> {
    let parent = output.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
    specs
        .into_iter()
        .flat_map(|spec| spec.split(','))
        .map(Path::new)
        .filter(|p| crate::bag::is_bag(p))
        .find(|bag| same_file(parent, bag))
        .map(Path::to_path_buf)
}

/// True when `a` and `b` are the same file by any paths to them.
pub fn same_file(a: &Path, b: &Path) -> bool {
    lqri_files::overwrites_input(a, [b]).is_some()
}

/// The bytes of `path` (a file, a pipe or a device), at most `limit` of them: a longer one
/// is refused, naming the limit and `what` it is the limit of.
pub fn read_bounded(path: &Path, limit: u64, what: &str) -> Result<Vec<u8>, LogError> {
    let file = path.display().to_string();
    let io = |error| LogError::Io { file: file.clone(), error };
    let reader = std::fs::File::open(path).map_err(io)?;
    let too_large =
        || LogError::TooLarge { file: file.clone(), limit: size_text(limit), what: what.to_owned() };
    if reader.metadata().is_ok_and(|m| m.is_file() && m.len() > limit) {
        return Err(too_large());
    }
    read_bounded_from(reader, limit).map_err(io)?.ok_or_else(too_large)
}

/// What `reader` holds, or `None` if it holds more than `limit` bytes (read no further).
pub fn read_bounded_from(reader: impl Read, limit: u64) -> std::io::Result<Option<Vec<u8>>> {
    let mut bytes = Vec::new();
    reader.take(limit.saturating_add(1)).read_to_end(&mut bytes)?;
    Ok((bytes.len() as u64 <= limit).then_some(bytes))
}

/// `bytes` as a size people read: `4 GiB`, `1 MiB`, `512 KiB`, `100 bytes`.
pub fn size_text(bytes: u64) -> String {
    match bytes {
        b if b >= 1 << 30 && b % (1 << 30) == 0 => format!("{} GiB", b >> 30),
        b if b >= 1 << 20 && b % (1 << 20) == 0 => format!("{} MiB", b >> 20),
        b if b >= 1 << 10 && b % (1 << 10) == 0 => format!("{} KiB", b >> 10),
        b => format!("{b} bytes"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_read_past_its_limit_is_refused_naming_it() {
        let dir = std::env::temp_dir().join(format!("lqri-inputs-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("ten.bin");
        std::fs::write(&path, [7u8; 10]).unwrap();
        assert_eq!(read_bounded(&path, 10, "a test").unwrap().len(), 10);
        let e = read_bounded(&path, 9, "a test").unwrap_err().to_string();
        assert!(e.contains("9 bytes") && e.contains("a test"), "{e}");
        // A pipe has no size: the limit holds as it is read.
        assert_eq!(read_bounded_from(std::io::repeat(1).take(100), 99).unwrap(), None);
        assert_eq!(read_bounded_from(std::io::repeat(1).take(99), 99).unwrap().map(|b| b.len()), Some(99));
    }

    #[test]
    fn sizes_are_written_in_their_largest_whole_unit() {
        assert_eq!(size_text(MAX_LOG_BYTES), "4 GiB");
        assert_eq!(size_text(MAX_METADATA_BYTES), "1 MiB");
        assert_eq!(size_text(1536), "1536 bytes");
    }
}
