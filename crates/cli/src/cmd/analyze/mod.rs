//! `lqri analyze`: the high-frequency content ratio per window of a CSV or MCAP log, or of a
//! rosbag2 folder.

use std::path::PathBuf;

use clap::{Args, ValueEnum};
use lqri_logs::analyze;

use crate::failure::{Classify, Failure};

mod input;
mod report;
mod sense;
mod settings;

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

/// What each window is measured by.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum MeasureArg {
    /// The paper's ratio r alone (`ratio` too, as the other commands name it).
    #[value(alias = "ratio")]
    R,
    /// r, and the ISO 2631-1 Wk-weighted r.m.s. acceleration a_w of the (one, vertical) signal.
    Iso2631,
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
    /// CSV log with a header row (BorealTC's imu_XX.csv works as it is), a ROS 2 MCAP
    /// file with sensor_msgs/msg/Imu messages, or a rosbag2 folder (MCAP or SQLite storage).
    // Required: checked in `run`, so that a bare --vector-sum that took it says so.
    #[arg(value_name = "FILE")]
    file: Option<PathBuf>,
    /// Signal column(s), comma-separated; several are combined by their spectra. In an MCAP
    /// file, axes of linear_acceleration: x, y, z (or ax, ay, az).
    #[arg(long, default_value = "az")]
    pub(super) signal: String,
    /// MCAP: the Imu topic [default: the first Imu topic].
    #[arg(long)]
    pub(super) topic: Option<String>,
    /// MCAP: odometry topic (nav_msgs/msg/Odometry) giving each window's mean speed.
    #[arg(long, value_name = "TOPIC")]
    pub(super) odom: Option<String>,
    /// BorealTC wheel file (pro_XX.csv: time,curL,curR,velL,velR) giving each window's mean
    /// speed.
    #[arg(long, value_name = "FILE")]
    pub(super) wheels: Option<PathBuf>,
    /// Draw r (and speed) over time to this SVG or PNG file.
    #[arg(long, value_name = "FILE")]
    pub(super) plot: Option<PathBuf>,
    /// MCAP: stamp samples with the header stamp or the log time [default: header].
    #[arg(long, value_enum)]
    pub(super) time: Option<TimeArg>,
    /// Spectrum weights β, one per signal, summing to 1 [default: equal].
    #[arg(long)]
    pub(super) weights: Option<String>,
    /// CSV: name of the time column, s [default: time].
    #[arg(long)]
    pub(super) time_column: Option<String>,
    /// Sampling rate, Hz [default: from the median time step].
    #[arg(long, allow_negative_numbers = true)]
    pub(super) fs: Option<f64>,
    /// Window duration, s [default: 1.0, or the configuration's].
    #[arg(long, allow_negative_numbers = true)]
    pub(super) window_s: Option<f64>,
    /// Threshold frequency f_th, Hz [default: 5, or the configuration's].
    #[arg(long, allow_negative_numbers = true)]
    pub(super) f_threshold_hz: Option<f64>,
    /// Subtract each window's mean (gravity's DC) before the DFT.
    #[arg(long)]
    pub(super) remove_mean: bool,
    /// Taper [default: rectangular, or the configuration's].
    #[arg(long, value_enum)]
    pub(super) window: Option<WindowArg>,
    /// Ratio scaling [default: fraction, or the configuration's].
    #[arg(long, value_enum)]
    pub(super) scaling: Option<ScalingArg>,
    /// Controller configuration (TOML) whose [ratio] table gives the defaults.
    #[arg(long)]
    pub(super) config: Option<PathBuf>,
    /// One JSON object on stdout.
    #[arg(long)]
    pub(super) json: bool,
    /// What each window is measured by: r, or r and a_w (ISO 2631-1's Wk on the one signal,
    /// which must be the vertical axis), m/s².
    #[arg(long, value_enum, default_value = "r")]
    pub(super) measure: MeasureArg,
    /// With --measure iso2631: ISO 2631-1's vector sum over three --signal columns in the
    /// order x, y, z (Wd, Wd, Wk), with the multiplying factors KX,KY,KZ [default: 1,1,1, comfort;
    /// 1.4,1.4,1 is health, seated]. The dose (VDV, MTVV) stays the vertical's.
    #[arg(long, value_name = "KX,KY,KZ", num_args = 0..=1, default_missing_value = "1,1,1")]
    pub(super) vector_sum: Option<String>,
}

/// The vector sum's factors, if asked for.
fn vector_sum_factors(args: &AnalyzeArgs) -> Result<Option<[f64; 3]>, Failure> {
    args.vector_sum.as_deref().map(parse_vector_sum).transpose()
}

/// `--vector-sum`'s factors, if given, for a command that regulates or fits `measure`: a sum
/// of `a_w` only.
pub(crate) fn vector_sum_for(
    text: Option<&str>,
    measure: lqri_core::Measure,
) -> Result<Option<[f64; 3]>, Failure> {
    let Some(text) = text else { return Ok(None) };
    if measure != lqri_core::Measure::Iso2631 {
        return Err(crate::failure::usage_error("--vector-sum is a sum of a_w: it needs --measure iso2631"));
    }
    parse_vector_sum(text).map(Some)
}

/// `--vector-sum KX,KY,KZ`: exactly three factors, each from 0.1 to 2.
pub(crate) fn parse_vector_sum(text: &str) -> Result<[f64; 3], Failure> {
    let parsed: Vec<f64> = text.split(',').filter_map(|k| k.trim().parse().ok()).collect();
    match <[f64; 3]>::try_from(parsed.as_slice()) {
        Ok(k) if text.split(',').count() == 3 => {
            lqri_core::comfort::axes::validate_factors(k, "--vector-sum").usage()?;
            Ok(k)
        }
        // A bare --vector-sum before a log takes the log for its factors.
        _ if text.split(',').any(|part| std::path::Path::new(part).exists()) => {
            Err(crate::failure::usage_error(format!(
                "--vector-sum took `{text}` for its factors, but it is a file: give the factors \
                 (--vector-sum 1,1,1), or put --vector-sum after the log"
            )))
        }
        _ => Err(crate::failure::usage_error(format!(
            "--vector-sum {text}: three factors KX,KY,KZ, comma-separated (ISO 2631-1's are 0.25-1.4)"
        ))),
    }
}

/// What `--measure iso2631` asks of the settings before the log is read: one signal (refused
/// otherwise), the vertical one and no taper (said, not refused: a column may have any name,
/// and the taper is `r`'s).
fn check_aw_settings(args: &AnalyzeArgs, signals: &[&str]) -> Result<(), Failure> {
    if args.measure != MeasureArg::Iso2631 {
        if args.vector_sum.is_some() {
            return Err(crate::failure::usage_error(
                "--vector-sum is a sum of a_w: it needs --measure iso2631",
            ));
        }
        return Ok(());
    }
    if args.vector_sum.is_some() {
        if let Some((i, twice)) =
            signals.iter().enumerate().find(|(i, s)| signals.iter().take(*i).any(|o| o == *s))
        {
            return Err(crate::failure::usage_error(format!(
                "--vector-sum sums three different axes; --signal {} names {twice} twice (at {})",
                args.signal,
                i + 1
            )));
        }
        if signals.len() != 3 {
            return Err(crate::failure::usage_error(format!(
                "--vector-sum sums three axes, x, y, z in that order; --signal {} names {}",
                args.signal,
                signals.len()
            )));
        }
        return Ok(());
    }
    if signals.len() != 1 {
        return Err(crate::failure::usage_error(format!(
            "--measure iso2631 weights one signal, the vertical axis, by Wk; --signal {} names {}",
            args.signal,
            signals.len()
        )));
    }
    if !signals.iter().all(|s| matches!(s.to_ascii_lowercase().as_str(), "az" | "z")) {
        crate::failure::note(&format!(
            "warning: --measure iso2631 weights --signal {} by Wk, ISO 2631-1's weighting for the vertical axis \
             (az, or z in an MCAP file); another axis needs another weighting",
            args.signal
        ));
    }
    if matches!(args.window, Some(WindowArg::Hann)) {
        crate::failure::note(
            "warning: --window hann tapers r's windows only: a_w is taken untapered, as ISO 2631-1 defines it \
             (a configuration refuses a Hann window with ratio.measure = \"iso2631\")",
        );
    }
    Ok(())
}

/// A rate too slow for Wk's band, said once the log's rate is known. (A log that gives no
/// window is reported, not refused: its timing report says why, and a 51 Hz IMU analysed at
/// `--fs 60` gives none by design, which the independent check reads from the JSON.)
fn check_analysis(args: &AnalyzeArgs, analysis: &lqri_logs::Analysis) {
    if args.measure == MeasureArg::Iso2631
        && let Some(w) = lqri_core::Measure::Iso2631.band_left_out(analysis.fs_hz)
    {
        crate::failure::note(&format!(
            "warning: --measure iso2631 on a log at {:.1} Hz: {w}",
            analysis.fs_hz
        ));
    }
}

impl AnalyzeArgs {
    /// The log (present once `run` has checked it).
    pub(super) fn file(&self) -> &std::path::Path {
        self.file.as_deref().unwrap_or(std::path::Path::new(""))
    }
}

/// Runs `lqri analyze`.
pub fn run(args: &AnalyzeArgs) -> Result<String, Failure> {
    if args.file.is_none() {
        return Err(match args.vector_sum.as_deref() {
            Some(text) => parse_vector_sum(text)
                .err()
                .unwrap_or_else(|| crate::failure::usage_error("analyze needs a FILE")),
            None => crate::failure::usage_error("analyze needs a FILE"),
        });
    }
    let (ratio, signals, weights) = settings::settings(args)?;
    check_aw_settings(args, &signals)?;
    let factors = vector_sum_factors(args)?;
    let (columns, source) = input::read_log(args, &signals)?;
    sense::check_imu(args, &columns)?;
    let analysed = match (args.measure, factors) {
        (MeasureArg::R, _) => analyze(&columns, &weights, &ratio, args.fs),
        (MeasureArg::Iso2631, Some(k)) => lqri_logs::analyze_summed(&columns, &weights, &ratio, args.fs, k),
        (MeasureArg::Iso2631, None) => {
            lqri_logs::analyze_weighted(&columns, &weights, &ratio, args.fs, lqri_core::comfort::WK)
        }
    };
    let analysis = analysed.map_err(|e| {
        let code = if e.is_config() { crate::failure::EXIT_USAGE } else { crate::failure::EXIT_DATA };
        Failure { code, error: settings::rename_fields(e, args).into() }
    })?;
    check_analysis(args, &analysis);
    let track = input::speed_track(args, source)?;
    let speeds = track.as_ref().map(|track| {
        let window_s = analysis.window_samples as f64 / analysis.fs_hz;
        analysis
            .windows
            .iter()
            .map(|w| track.mean_between(w.t_start_s, w.t_start_s + window_s))
            .collect::<Vec<_>>()
    });
    if let Some(path) = &args.plot {
        // The set point is the configuration's, when one is given (a log alone has none), and
        // when it is in the unit drawn: an r0 on an a_w axis would mean nothing.
        let drawn = if args.measure == MeasureArg::Iso2631 {
            lqri_core::Measure::Iso2631
        } else {
            lqri_core::Measure::Ratio
        };
        // Over the same axes too: a vertical a_w's set point is not a vector sum's.
        let axes = if args.vector_sum.is_some() {
            lqri_core::comfort::AwAxes::VectorSum
        } else {
            lqri_core::comfort::AwAxes::Vertical
        };
        let r0 = match &args.config {
            Some(_) => Some(crate::config_file::load(args.config.as_deref())?)
                .filter(|c| {
                    c.ratio.measure == drawn
                        && (drawn == lqri_core::Measure::Ratio || c.ratio.aw_axes == axes)
                })
                .map(|c| c.regulator.r0),
            None => None,
        };
        report::plot(path, args.file(), &analysis, speeds.as_deref(), r0)?;
        crate::failure::note(&format!("wrote {}", path.display()));
    }
    if args.json {
        report::json(&analysis, speeds.as_deref(), track.as_ref())
    } else {
        Ok(report::table(args.file(), &analysis, speeds.as_deref(), track.as_ref()))
    }
}
