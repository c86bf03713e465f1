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

/// Reads the named columns of a CSV file on disk.
pub fn read_csv_file(
    path: &std::path::Path,
    time_column: &str,
    signal_columns: &[&str],
) -> Result<CsvColumns, LogError> {
    let source = path.display().to_string();
    let file = std::fs::File::open(path).map_err(|error| LogError::Io { file: source.clone(), error })?;
    read_csv(std::io::BufReader::new(file), &source, time_column, signal_columns)
}
