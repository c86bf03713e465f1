//! IMU logs in, high-frequency content ratios out: the adapter between recorded data and the
//! pure core.
//!
//! - [`open`]: a log recognised by its first bytes (CSV, MCAP, a ROS 2 bag) and read once;
//! - [`csv_log`], [`mcap_in`]: the readers, with every malformed byte named by line or offset;
//! - [`bag`]: rosbag2 folders, MCAP or SQLite storage;
//! - [`speed`]: a second source of speed (BorealTC's wheel file, MCAP odometry);
//! - [`mod@analyze`]: the ratio per window of a whole log, irregular stamps and all (on the
//!   core's time grid, fed by `grid`);
//! - [`inputs`]: the files a log argument resolves to, and reads bounded by a stated limit;
//!
//! Files out (the MCAP writer, atomic writes) and the YAML policy are `lqri_files`'.

pub mod analyze;
pub mod bag;
mod comfort_pass;
pub mod csv_log;
pub mod error;
mod grid;
pub mod inputs;
pub mod mcap_in;
pub mod open;
mod rate;
pub mod speed;

pub use analyze::{
    Analysis, TimingReport, WindowRatio, analyze, analyze_summed, analyze_weighted, median_rate_hz,
};
pub use csv_log::{CsvColumns, read_csv, read_csv_optional};
pub use error::LogError;
pub use mcap_in::{TimeSource, is_mcap, read_mcap_imu};
pub use open::{OpenLog, not_a_log, open_log, read_csv_file, read_csv_file_optional};
pub use speed::{MAX_GROUND_SPEED_MPS, SpeedTrack, read_mcap_odometry, read_wheels_csv};
