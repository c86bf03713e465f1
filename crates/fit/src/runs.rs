//! Reading a run: vertical acceleration and a speed source.

use std::path::Path;

use lqri_logs::{CsvColumns, LogError, OpenLog, SpeedTrack, TimeSource};

use crate::error::FitError;

/// A real run: its vertical acceleration and its speed.
#[derive(Debug, Clone, PartialEq)]
pub struct RunLog {
    /// The argument it was read from.
    pub name: String,
    /// Time and `az`; from [`load_run_xyz`], `ax`, `ay` and `az` in that order.
    pub az: CsvColumns,
    /// Speed and yaw rate.
    pub track: SpeedTrack,
}

/// Reads a run given as `imu_XX.csv,pro_XX.csv` (BorealTC: `az` and the wheel speeds), as an
/// MCAP file or as a rosbag2 folder (MCAP or SQLite storage): the first `sensor_msgs/msg/Imu`
/// topic by header stamp, and the first `nav_msgs/msg/Odometry` topic.
pub fn load_run(spec: &str) -> Result<RunLog, FitError> {
    load_axes(spec, Axes::Vertical)
}

/// [`load_run`] with the three axes of the linear acceleration, x, y, z (the CSV's `ax`, `ay`,
/// `az`), for ISO 2631-1's vector sum.
pub fn load_run_xyz(spec: &str) -> Result<RunLog, FitError> {
    load_axes(spec, Axes::All)
}

/// Which axes of the IMU a run is read with.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Axes {
    Vertical,
    All,
}

impl Axes {
    fn csv(self) -> &'static [&'static str] {
        match self {
            Axes::Vertical => &["az"],
            Axes::All => &["ax", "ay", "az"],
        }
    }

    fn message(self) -> &'static [&'static str] {
        match self {
            Axes::Vertical => &["z"],
            Axes::All => &["x", "y", "z"],
        }
    }
}

fn load_axes(spec: &str, axes: Axes) -> Result<RunLog, FitError> {
    if lqri_logs::bag::is_bag(Path::new(spec)) {
        return load_bag(spec, axes);
    }
    for path in spec.split(',') {
        if let Some(e) = lqri_logs::not_a_log(Path::new(path)) {
            return Err(FitError::Log(e));
        }
    }
    if let Some((imu, wheels)) = spec.split_once(',') {
        if imu.is_empty() || wheels.is_empty() || wheels.contains(',') {
            return Err(FitError::RunSpec {
                run: spec.to_owned(),
                message: "expected IMU.csv,WHEELS.csv (two files) or an MCAP file".into(),
            });
        }
        let az = match axes {
            Axes::All => lqri_logs::read_csv_file(Path::new(imu), "time", axes.csv())?,
            // With x and y if the log has them (read once: a pipe too), to see that z is up.
            Axes::Vertical => checked_vertical(
                lqri_logs::read_csv_file_optional(Path::new(imu), "time", &["az"], &["ax", "ay"])?,
                spec,
            )?,
        };
        let OpenLog::Csv(reader) = lqri_logs::open_log(Path::new(wheels))? else {
            return Err(FitError::Log(LogError::NotALog {
                file: wheels.to_owned(),
                what: "an MCAP file, where the wheel speeds' CSV is expected".into(),
            }));
        };
        let track = lqri_logs::read_wheels_csv(reader, wheels)?;
        return Ok(RunLog { name: spec.to_owned(), az, track });
    }
    let OpenLog::Mcap(bytes) = lqri_logs::open_log(Path::new(spec))? else {
        return Err(FitError::RunSpec {
            run: spec.to_owned(),
            message: "not an MCAP file; give a BorealTC run as IMU.csv,WHEELS.csv".into(),
        });
    };
    let all = lqri_logs::read_mcap_imu(&bytes, spec, None, TimeSource::Header, Axes::All.message())?;
    let az = match axes {
        Axes::All => all,
        Axes::Vertical => checked_vertical(all, spec)?,
    };
    let track = lqri_logs::read_mcap_odometry(&bytes, spec, None)?;
    Ok(RunLog { name: spec.to_owned(), az, track })
}

/// The vertical of a log read with x, y and z (or with z alone, which it returns as it is), once
/// neither x nor y is seen to carry gravity: a z that is not up would otherwise pass for one
/// whose driver removed gravity. A reading the node would take for no measurement on x or y
/// (non-finite, or beyond ±16 g) is no measurement on z either.
pub fn checked_vertical(
    mut all: lqri_logs::CsvColumns,
    spec: &str,
) -> Result<lqri_logs::CsvColumns, FitError> {
    if all.signals.len() != 3 {
        return Ok(all);
    }
    for (column, name) in all.signals.iter().zip(&all.signal_names).take(2) {
        crate::imu_check::not_vertical(column, name)
            .map_err(|message| FitError::Imu { run: spec.to_owned(), message })?;
    }
    let mut z = all.signals.pop().unwrap_or_default();
    let name = all.signal_names.pop().unwrap_or_default();
    for (i, a) in z.iter_mut().enumerate() {
        if all.signals.iter().any(|c| c.get(i).is_some_and(|&v| crate::imu_check::unread(v))) {
            *a = f64::NAN;
        }
    }
    Ok(lqri_logs::CsvColumns { signals: vec![z], signal_names: vec![name], ..all })
}

/// A rosbag2 folder: its storage files one after the other (the logs' one bag reader).
fn load_bag(spec: &str, axes: Axes) -> Result<RunLog, FitError> {
    let log =
        lqri_logs::bag::read_bag(Path::new(spec), None, TimeSource::Header, Axes::All.message(), Some(None))?;
    let track = log.odometry.unwrap_or_else(|| SpeedTrack::joined(&[]));
    let az = match axes {
        Axes::All => log.imu,
        Axes::Vertical => checked_vertical(log.imu, spec)?,
    };
    Ok(RunLog { name: spec.to_owned(), az, track })
}
