//! `lqri analyze`: the high-frequency content ratio per window of a CSV or MCAP log.

use std::path::PathBuf;

use clap::{Args, ValueEnum};
use lqri_core::ConfigError;
use lqri_core::ratio::{RatioScaling, WindowFunction};
use lqri_logs::{Analysis, analyze};
use serde::Serialize;

use crate::config_file;
use crate::failure::{Classify, Failure};
use crate::parse::parse_numbers;

/// Taper before the DFT.
#[derive(Debug, Clone, Copy, ValueEnum)]
pub enum WindowArg {
    /// No taper (the paper's).
    Rectangular,
    /// Periodic Hann.
    Hann,
}

/// Scaling of the ratio.
#[derive(Debug, Clone, Copy, ValueEnum)]
pub enum ScalingArg {
    /// Share of power at or above f_th, in [0, 1].
    Fraction,
    /// Eq. 5 as printed: the share times f_s/(2(N−1)).
    LiteralEq5,
}

/// Which clock stamps an MCAP sample.
#[derive(Debug, Clone, Copy, ValueEnum)]
pub enum TimeArg {
    /// The message's header stamp.
    Header,
    /// The MCAP log time.
    Log,
}

/// Flags of `lqri analyze`.
#[derive(Debug, Args)]
pub struct AnalyzeArgs {
    /// CSV log with a header row (BorealTC's imu_XX.csv works as it is), or a ROS 2 MCAP
    /// file with sensor_msgs/msg/Imu messages.
    file: PathBuf,
    /// Signal column(s), comma-separated; several are combined by their spectra. In an MCAP
    /// file, axes of linear_acceleration: x, y, z (or ax, ay, az).
    #[arg(long, default_value = "az")]
    signal: String,
    /// MCAP: the Imu topic [default: the first Imu topic].
    #[arg(long)]
    topic: Option<String>,
    /// MCAP: odometry topic (nav_msgs/msg/Odometry) giving each window's mean speed.
    #[arg(long, value_name = "TOPIC")]
    odom: Option<String>,
    /// BorealTC wheel file (pro_XX.csv: time,curL,curR,velL,velR) giving each window's mean
    /// speed.
    #[arg(long, value_name = "FILE")]
    wheels: Option<PathBuf>,
    /// Draw r (and speed) over time to this SVG or PNG file.
    #[arg(long, value_name = "FILE")]
    plot: Option<PathBuf>,
    /// MCAP: stamp samples with the header stamp or the log time [default: header].
    #[arg(long, value_enum)]
    time: Option<TimeArg>,
    /// Spectrum weights β, one per signal, summing to 1 [default: equal].
    #[arg(long)]
    weights: Option<String>,
    /// CSV: name of the time column, s [default: time].
    #[arg(long)]
    time_column: Option<String>,
    /// Sampling rate, Hz [default: from the median time step].
    #[arg(long, allow_negative_numbers = true)]
    fs: Option<f64>,
    /// Window duration, s [default: 1.0, or the configuration's].
    #[arg(long, allow_negative_numbers = true)]
    window_s: Option<f64>,
    /// Threshold frequency f_th, Hz [default: 5, or the configuration's].
    #[arg(long, allow_negative_numbers = true)]
    f_threshold_hz: Option<f64>,
    /// Subtract each window's mean (gravity's DC) before the DFT.
    #[arg(long)]
    remove_mean: bool,
    /// Taper [default: rectangular, or the configuration's].
    #[arg(long, value_enum)]
    window: Option<WindowArg>,
    /// Ratio scaling [default: fraction, or the configuration's].
    #[arg(long, value_enum)]
    scaling: Option<ScalingArg>,
    /// Controller configuration (TOML) whose [ratio] table gives the defaults.
    #[arg(long)]
    config: Option<PathBuf>,
    /// One JSON object on stdout.
    #[arg(long)]
    json: bool,
}

#[derive(Serialize)]
struct WindowJson {
    window: u64,
    t_start_s: f64,
    r: f64,
    #[serde(skip_serializing_if = "Option::is_none")]
    speed_mps: Option<f64>,
}

#[derive(Serialize)]
struct AnalysisJson {
    fs_hz: f64,
    window_samples: usize,
    windows: Vec<WindowJson>,
    rejected_samples: u64,
    discarded_windows: u64,
    samples: usize,
    timing: TimingJson,
    /// The second source of speed (`--wheels`, `--odom`), when given.
    #[serde(skip_serializing_if = "Option::is_none")]
    speed: Option<SpeedJson>,
}

/// What was read from the second source of speed.
#[derive(Serialize, Clone, Copy)]
struct SpeedJson {
    samples: usize,
    rejected: u64,
    out_of_order: u64,
}

#[derive(Serialize)]
struct TimingJson {
    out_of_order: u64,
    duplicates: u64,
    gaps: u64,
    longest_step_s: f64,
    resampled_windows: u64,
    skipped_windows: u64,
}

/// Runs `lqri analyze`.
pub fn run(args: &AnalyzeArgs) -> Result<String, Failure> {
    let mut out = String::new();
    let mut ratio = config_file::load(args.config.as_deref())?.ratio;
    if let Some(w) = args.window_s {
        ratio.window_s = w;
    }
    if let Some(f) = args.f_threshold_hz {
        ratio.f_threshold_hz = f;
    }
    ratio.remove_mean |= args.remove_mean;
    if let Some(w) = args.window {
        ratio.window = match w {
            WindowArg::Rectangular => WindowFunction::Rectangular,
            WindowArg::Hann => WindowFunction::Hann,
        };
    }
    if let Some(s) = args.scaling {
        ratio.scaling = match s {
            ScalingArg::Fraction => RatioScaling::Fraction,
            ScalingArg::LiteralEq5 => RatioScaling::LiteralEq5,
        };
    }
    if let Some(fs) = args.fs
        && !(fs.is_finite() && fs > 0.0)
    {
        return Err(ConfigError::new("--fs", fs, "a finite rate above 0 Hz")).usage();
    }
    let signals: Vec<&str> = args.signal.split(',').map(str::trim).collect();
    if signals.iter().any(|s| s.is_empty()) {
        return Err(ConfigError::new("--signal", &args.signal, "comma-separated column names")).usage();
    }
    let weights = match &args.weights {
        Some(w) => parse_numbers(w, "--weights")?,
        None => vec![1.0 / signals.len() as f64; signals.len()],
    };
    if weights.len() != signals.len() {
        return Err(ConfigError::new(
            "--weights",
            args.weights.as_deref().unwrap_or_default(),
            format!("one weight per signal ({} signals)", signals.len()),
        ))
        .usage();
    }
    if let Some(plot) = &args.plot {
        let ext = plot.extension().map(|e| e.to_string_lossy().to_ascii_lowercase());
        if !matches!(ext.as_deref(), Some("svg" | "png")) {
            return Err(crate::failure::usage_error(format!(
                "--plot {}: the figure is written as SVG or PNG: give a .svg or .png file",
                plot.display()
            )));
        }
        let inputs: Vec<&std::path::Path> =
            [Some(args.file.as_path()), args.wheels.as_deref(), args.config.as_deref()]
                .into_iter()
                .flatten()
                .collect();
        crate::failure::refuse_overwrite(plot, "--plot", &inputs)?;
    }
    let (columns, mcap_bytes) = read_log(args, &signals)?;
    let analysis = analyze(&columns, &weights, &ratio, args.fs).map_err(|e| {
        let code = if e.is_config() { crate::failure::EXIT_USAGE } else { crate::failure::EXIT_DATA };
        Failure { code, error: rename_fields(e, args).into() }
    })?;
    let track = speed_track(args, mcap_bytes.as_deref())?;
    let speed_counts = track.as_ref().map(|t| SpeedJson {
        samples: t.len(),
        rejected: t.rejected,
        out_of_order: t.out_of_order,
    });
    let speeds = track.map(|track| {
        let window_s = analysis.window_samples as f64 / analysis.fs_hz;
        analysis
            .windows
            .iter()
            .map(|w| track.mean_between(w.t_start_s, w.t_start_s + window_s))
            .collect::<Vec<_>>()
    });
    let speed_of = |i: usize| speeds.as_ref().and_then(|s| s[i]);
    if let Some(path) = &args.plot {
        let ratios: Vec<(f64, f64)> = analysis.windows.iter().map(|w| (w.t_start_s, w.r)).collect();
        let speed_points: Option<Vec<(f64, f64)>> = speeds.as_ref().map(|_| {
            analysis
                .windows
                .iter()
                .enumerate()
                .filter_map(|(i, w)| speed_of(i).map(|v| (w.t_start_s, v)))
                .collect()
        });
        lqri_plot::write_log_figure(
            path,
            &format!("{}: high-frequency content ratio", args.file.display()),
            &ratios,
            speed_points.as_deref(),
        )
        .data()?;
    }
    if args.json {
        let json = AnalysisJson {
            fs_hz: analysis.fs_hz,
            window_samples: analysis.window_samples,
            windows: analysis
                .windows
                .iter()
                .enumerate()
                .map(|(i, w)| WindowJson {
                    window: w.index,
                    t_start_s: w.t_start_s,
                    r: w.r,
                    speed_mps: speed_of(i),
                })
                .collect(),
            rejected_samples: analysis.rejected_samples,
            discarded_windows: analysis.discarded_windows,
            samples: analysis.samples,
            timing: TimingJson {
                out_of_order: analysis.timing.out_of_order,
                duplicates: analysis.timing.duplicates,
                gaps: analysis.timing.gaps,
                longest_step_s: analysis.timing.longest_step_s,
                resampled_windows: analysis.timing.resampled_windows,
                skipped_windows: analysis.timing.skipped_windows,
            },
            speed: speed_counts,
        };
        outln!(out, "{}", serde_json::to_string(&json).data()?);
    } else {
        print_table(&mut out, &args.file, &analysis, &speeds);
        if let Some(c) = speed_counts.filter(|c| c.rejected > 0 || c.out_of_order > 0) {
            outln!(
                out,
                "speed: {} samples used; {} rejected (non-finite); {} out of order (sorted)",
                c.samples,
                c.rejected,
                c.out_of_order
            );
        }
    }
    Ok(out)
}

/// The second source of speed, if one was given.
/// `mcap` is the log's own bytes when it is an MCAP file (read once, for both uses).
fn speed_track(args: &AnalyzeArgs, mcap: Option<&[u8]>) -> Result<Option<lqri_logs::SpeedTrack>, Failure> {
    let read = |path: &std::path::Path| {
        std::fs::read(path)
            .map_err(|error| lqri_logs::LogError::Io { file: path.display().to_string(), error })
            .data()
    };
    match (&args.wheels, &args.odom) {
        (Some(_), Some(_)) => Err(crate::failure::usage_error("give --wheels or --odom, not both")),
        (Some(path), None) => {
            let bytes = read(path)?;
            lqri_logs::read_wheels_csv(&bytes, &path.display().to_string()).data().map(Some)
        }
        (None, Some(topic)) => {
            let bytes = mcap.ok_or_else(|| crate::failure::usage_error("--odom needs an MCAP log"))?;
            lqri_logs::read_mcap_odometry(bytes, &args.file.display().to_string(), Some(topic))
                .data()
                .map(Some)
        }
        (None, None) => Ok(None),
    }
}

/// The log's time and signal columns, from CSV or MCAP (told apart by the file's first bytes).
/// Also returns the file's bytes when it is MCAP, for the odometry.
fn read_log(
    args: &AnalyzeArgs,
    signals: &[&str],
) -> Result<(lqri_logs::CsvColumns, Option<Vec<u8>>), Failure> {
    let name = args.file.display().to_string();
    // A flag for the other format would be ignored: say so rather than answer without it.
    let misplaced = |flag: &str, format: &str| {
        crate::failure::usage_error(format!("{flag} applies to {format} logs, and {name} is not one"))
    };
    let bytes = match lqri_logs::open_log(&args.file).data()? {
        lqri_logs::OpenLog::Csv(reader) => {
            if args.topic.is_some() {
                return Err(misplaced("--topic", "MCAP"));
            }
            if args.time.is_some() {
                return Err(misplaced("--time", "MCAP"));
            }
            let time_column = args.time_column.as_deref().unwrap_or("time");
            let reader = lqri_logs::csv_log::LineLimit::new(std::io::BufReader::new(reader));
            return lqri_logs::read_csv(reader, &name, time_column, signals).data().map(|c| (c, None));
        }
        lqri_logs::OpenLog::Mcap(bytes) => bytes,
    };
    if args.time_column.is_some() {
        return Err(misplaced("--time-column", "CSV"));
    }
    let time = match args.time.unwrap_or(TimeArg::Header) {
        TimeArg::Header => lqri_logs::TimeSource::Header,
        TimeArg::Log => lqri_logs::TimeSource::Log,
    };
    let columns =
        lqri_logs::read_mcap_imu(&bytes, &name, args.topic.as_deref(), time, signals).map_err(|e| {
            let code = if e.is_config() { crate::failure::EXIT_USAGE } else { crate::failure::EXIT_DATA };
            Failure { code, error: e.into() }
        })?;
    Ok((columns, Some(bytes)))
}

/// Names the flag a user typed rather than the meter's internal field, and a value the user
/// did not type by where it came from.
fn rename_fields(e: lqri_logs::LogError, args: &AnalyzeArgs) -> lqri_logs::LogError {
    let given = |flag: &str, typed: bool| {
        if typed {
            flag.to_owned()
        } else if args.config.is_some() {
            format!(
                "ratio.{} (from --config; {flag} sets it)",
                flag.trim_start_matches("--").replace('-', "_")
            )
        } else {
            format!("ratio.{} (the default; {flag} sets it)", flag.trim_start_matches("--").replace('-', "_"))
        }
    };
    match e {
        lqri_logs::LogError::Config(c) => {
            let field = match c.field.as_str() {
                "fs_hz" => "--fs".to_owned(),
                "window_s" => given("--window-s", args.window_s.is_some()),
                "f_threshold_hz" => given("--f-threshold-hz", args.f_threshold_hz.is_some()),
                "weights" => "--weights".to_owned(),
                other => other.to_owned(),
            };
            let value = match (c.field.as_str(), &args.weights) {
                ("weights", Some(typed)) => typed.clone(),
                _ => c.value,
            };
            lqri_logs::LogError::Config(ConfigError { field, value, allowed: c.allowed })
        }
        other => other,
    }
}

fn print_table(out: &mut String, file: &std::path::Path, a: &Analysis, speeds: &Option<Vec<Option<f64>>>) {
    outln!(
        out,
        "{}: {} samples at {:.6} Hz, windows of {} samples",
        file.display(),
        a.samples,
        a.fs_hz,
        a.window_samples
    );
    outln!(
        out,
        "{:>7} {:>12} {:>12}{}",
        "window",
        "t_start_s",
        "r",
        if speeds.is_some() { "    speed_mps" } else { "" }
    );
    for (i, w) in a.windows.iter().enumerate() {
        let speed = match speeds.as_ref().map(|s| s[i]) {
            Some(Some(v)) => format!(" {:>12}", lqri_core::error::fixed(v, 3)),
            Some(None) => format!(" {:>12}", "—"),
            None => String::new(),
        };
        let t = lqri_core::error::fixed(w.t_start_s, 3);
        outln!(out, "{:>7} {t:>12} {:>12.6}{speed}", w.index, w.r);
    }
    match a.summary() {
        Some((median, min, max)) => {
            outln!(out, "{} windows: median r {median:.6}, min {min:.6}, max {max:.6}", a.windows.len())
        }
        None if a.discarded_windows > 0 => outln!(
            out,
            "no window kept: all {} complete windows were discarded (a non-finite or overflowing value in each)",
            a.discarded_windows
        ),
        None => outln!(out, "no complete window: {} samples, {} needed", a.samples, a.window_samples),
    }
    if a.rejected_samples > 0 || a.discarded_windows > 0 {
        outln!(
            out,
            "{} samples rejected (non-finite, or stamped where no time grid can be laid); {} windows discarded",
            a.rejected_samples,
            a.discarded_windows
        );
    }
    let t = &a.timing;
    if t.out_of_order > 0 || t.duplicates > 0 || t.gaps > 0 || t.resampled_windows > 0 {
        outln!(
            out,
            "stamps: {} out of order (sorted), {} duplicated (dropped), {} gaps over {} periods \
             (longest step {:.3} s); {} windows resampled onto the grid, {} skipped for gaps",
            t.out_of_order,
            t.duplicates,
            t.gaps,
            lqri_logs::analyze::GAP_PERIODS,
            t.longest_step_s,
            t.resampled_windows,
            t.skipped_windows
        );
    }
}
