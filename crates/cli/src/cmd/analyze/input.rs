//! Reading what `lqri analyze` analyses: the log (CSV or MCAP, told apart by its first bytes,
//! or a rosbag2 folder, read as `tune` reads one) and a second source of speed.

use super::{AnalyzeArgs, TimeArg};
use crate::failure::{Classify, Failure};

/// Where the log came from, for its odometry (`--odom`).
pub(super) enum Source {
    Csv,
    /// The MCAP file's bytes (read once, for both uses).
    Mcap(Vec<u8>),
    /// A bag's odometry, read with its IMU when `--odom` was given.
    Bag(Option<lqri_logs::SpeedTrack>),
}

/// The second source of speed, if one was given.
pub(super) fn speed_track(
    args: &AnalyzeArgs,
    source: Source,
) -> Result<Option<lqri_logs::SpeedTrack>, Failure> {
    // The wheel file is recognised as the log is: a folder, a bag or an MCAP file is named.
    let read = |path: &std::path::Path| {
        let name = path.display().to_string();
        match lqri_logs::open_log(path).data()? {
            lqri_logs::OpenLog::Csv(reader) => Ok(reader),
            lqri_logs::OpenLog::Mcap(_) => Err(crate::failure::usage_error(format!(
                "--wheels {name}: an MCAP file; give its odometry topic with --odom on an MCAP log instead"
            ))),
        }
    };
    match (&args.wheels, &args.odom) {
        (Some(_), Some(_)) => Err(crate::failure::usage_error("give --wheels or --odom, not both")),
        (Some(path), None) => {
            let reader = read(path)?;
            lqri_logs::read_wheels_csv(reader, &path.display().to_string()).data().map(Some)
        }
        (None, Some(topic)) => match source {
            Source::Mcap(bytes) => {
                lqri_logs::read_mcap_odometry(&bytes, &args.file().display().to_string(), Some(topic))
                    .data()
                    .map(Some)
            }
            Source::Bag(track) => Ok(track),
            Source::Csv => Err(crate::failure::usage_error("--odom needs an MCAP log or a rosbag2 folder")),
        },
        (None, None) => Ok(None),
    }
}

/// The log's time and signal columns, from CSV or MCAP (told apart by the file's first bytes)
/// or a rosbag2 folder; and where they came from, for the odometry. With `--measure iso2631`
/// on the vertical alone, x and y are read too where the log has them, and a log in which
/// either carries gravity (an IMU mounted turned) is refused, as `tune` and `replay` refuse
/// it: its z, near 0, would pass for a gravity-removed vertical, and Wk weigh a horizontal axis.
pub(super) fn read_log(
    args: &AnalyzeArgs,
    signals: &[&str],
) -> Result<(lqri_logs::CsvColumns, Source), Failure> {
    let turned = args.measure == super::MeasureArg::Iso2631 && args.vector_sum.is_none() && signals == ["az"];
    if !turned {
        return read_axes(args, signals, &[]);
    }
    let (all, source) = read_axes(args, &["ax", "ay", "az"], &["ax", "ay"])?;
    let name = args.file().display().to_string();
    let vertical = lqri_fit::runs::checked_vertical(all, &name).map_err(|e| Failure {
        code: crate::failure::EXIT_DATA,
        error: anyhow::anyhow!("{name}: {e} (--measure iso2631 weighs z as the vertical)"),
    })?;
    Ok((vertical, source))
}

/// [`read_log`] of `signals`; a CSV's `optional` columns (the first of `signals`) are read only
/// where its header has them all.
fn read_axes(
    args: &AnalyzeArgs,
    signals: &[&str],
    optional: &[&str],
) -> Result<(lqri_logs::CsvColumns, Source), Failure> {
    let name = args.file().display().to_string();
    // A flag for the other format would be ignored: say so rather than answer without it.
    let misplaced = |flag: &str, format: &str| {
        crate::failure::usage_error(format!("{flag} applies to {format} logs, and {name} is not one"))
    };
    if lqri_logs::bag::is_bag(args.file()) {
        if args.time_column.is_some() {
            return Err(misplaced("--time-column", "CSV"));
        }
        let odometry = args.odom.as_deref().map(Some);
        let log = lqri_logs::bag::read_bag(
            args.file(),
            args.topic.as_deref(),
            time_source(args),
            signals,
            odometry,
        )
        .map_err(|e| mcap_failure(e, args))?;
        return Ok((log.imu, Source::Bag(log.odometry)));
    }
    let bytes = match lqri_logs::open_log(args.file()).data()? {
        lqri_logs::OpenLog::Csv(reader) => {
            if args.topic.is_some() {
                return Err(misplaced("--topic", "MCAP"));
            }
            if args.time.is_some() {
                return Err(misplaced("--time", "MCAP"));
            }
            let time_column = args.time_column.as_deref().unwrap_or("time");
            let reader = lqri_logs::csv_log::LineLimit::new(std::io::BufReader::new(reader));
            let required = signals.get(optional.len()..).unwrap_or(signals);
            return lqri_logs::read_csv_optional(reader, &name, time_column, required, optional)
                .data()
                .map(|c| (c, Source::Csv));
        }
        lqri_logs::OpenLog::Mcap(bytes) => bytes,
    };
    if args.time_column.is_some() {
        return Err(misplaced("--time-column", "CSV"));
    }
    let columns = lqri_logs::read_mcap_imu(&bytes, &name, args.topic.as_deref(), time_source(args), signals)
        .map_err(|e| mcap_failure(e, args))?;
    Ok((columns, Source::Mcap(bytes)))
}

/// `--time`: the messages' header stamps (the default) or the log's receive times.
fn time_source(args: &AnalyzeArgs) -> lqri_logs::TimeSource {
    match args.time.unwrap_or(TimeArg::Header) {
        TimeArg::Header => lqri_logs::TimeSource::Header,
        TimeArg::Log => lqri_logs::TimeSource::Log,
    }
}

/// An MCAP or bag reading's error: a setting's (exit 2, named by its flag) or the data's.
fn mcap_failure(e: lqri_logs::LogError, args: &AnalyzeArgs) -> Failure {
    let code = if e.is_config() { crate::failure::EXIT_USAGE } else { crate::failure::EXIT_DATA };
    Failure { code, error: super::settings::rename_fields(e, args).into() }
}
