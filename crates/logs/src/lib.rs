//! IMU logs in, high-frequency content ratios out: the adapter between recorded data and the
//! pure core.

pub mod analyze;
pub mod csv_log;
pub mod error;
pub mod files;
pub mod mcap_in;
pub mod mcap_out;
pub mod speed;

pub use analyze::{Analysis, TimingReport, WindowRatio, analyze, median_rate_hz};
pub use csv_log::{CsvColumns, read_csv};
pub use error::LogError;
pub use mcap_in::{TimeSource, is_mcap, read_mcap_imu};
pub use mcap_out::{Ros2McapWriter, Topic};
pub use speed::{SpeedTrack, read_mcap_odometry, read_wheels_csv};

/// What to say of a path that is a ROS 2 bag (a rosbag2 folder or its SQLite `.db3` file) or
/// a folder, rather than a CSV or MCAP log: `None` for anything else.
pub fn not_a_log(path: &std::path::Path) -> Option<LogError> {
    let file = path.display().to_string();
    let what = if path.is_dir() {
        let mcaps: Vec<String> = std::fs::read_dir(path)
            .map(|d| {
                d.flatten()
                    .map(|e| e.path())
                    .filter(|p| p.extension().is_some_and(|x| x == "mcap"))
                    .map(|p| p.display().to_string())
                    .collect()
            })
            .unwrap_or_default();
        match (path.join("metadata.yaml").is_file(), mcaps.first()) {
            (true, Some(m)) => format!("a rosbag2 folder with MCAP storage: give its file, {m}"),
            (true, None) => {
                "a rosbag2 folder (SQLite storage): convert it to MCAP first, with `ros2 bag convert` \
                             or the mcap CLI's `mcap convert BAG.db3 out.mcap`, and give the .mcap file"
                    .to_owned()
            }
            (false, _) => "a folder, not a log: give a CSV or MCAP file".to_owned(),
        }
    } else {
        let mut head = [0u8; 16];
        let n = std::fs::File::open(path).and_then(|mut f| std::io::Read::read(&mut f, &mut head)).ok()?;
        if head[..n].starts_with(b"SQLite format 3\0") {
            "a ROS 2 bag in SQLite storage (.db3): convert it to MCAP first, with `ros2 bag convert` or the \
             mcap CLI's `mcap convert BAG.db3 out.mcap`, and give the .mcap file"
                .to_owned()
        } else {
            return None;
        }
    };
    Some(LogError::NotALog { file, what })
}

/// Reads the named columns of a CSV file on disk.
pub fn read_csv_file(
    path: &std::path::Path,
    time_column: &str,
    signal_columns: &[&str],
) -> Result<CsvColumns, LogError> {
    let source = path.display().to_string();
    let file = std::fs::File::open(path).map_err(|error| LogError::Io { file: source.clone(), error })?;
    read_csv(csv_log::LineLimit::new(std::io::BufReader::new(file)), &source, time_column, signal_columns)
}
