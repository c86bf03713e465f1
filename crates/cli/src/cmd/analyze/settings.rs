//! What `lqri analyze` is asked for: the ratio settings from the configuration and the flags,
//! the signals and their weights; and errors worded with the flags the user typed.

use lqri_core::ConfigError;
use lqri_core::ratio::{RatioConfig, RatioScaling, WindowFunction};

use super::{AnalyzeArgs, ScalingArg, WindowArg};
use crate::config_file;
use crate::failure::{Classify, Failure};
use crate::parse::parse_numbers;

/// The measure a configuration regulates is the flags' to choose here (`--measure`,
/// `--vector-sum`): when the file's differs from what is analysed, say so rather than drop it
/// without a word.
fn said_measure(args: &AnalyzeArgs, file: &RatioConfig) {
    use lqri_core::comfort::AwAxes;
    if file.measure != lqri_core::Measure::Iso2631 {
        return;
    }
    let iso = args.measure == super::MeasureArg::Iso2631;
    let summed = args.vector_sum.is_some();
    let [kx, ky, kz] = file.aw_factors;
    let advice = match file.aw_axes {
        AwAxes::VectorSum if !(iso && summed) => format!(
            "a_w's vector sum (factors {kx}, {ky}, {kz}): give --measure iso2631 --vector-sum {kx},{ky},{kz} --signal ax,ay,az"
        ),
        AwAxes::Vertical if !iso => "the vertical a_w: give --measure iso2631".to_owned(),
        AwAxes::Vertical if summed => "the vertical a_w: leave out --vector-sum".to_owned(),
        _ => return,
    };
    crate::failure::note(&format!(
        "warning: --config regulates {advice}; the measure analysed is the flags' (--measure, --vector-sum), not the file's"
    ));
}

/// The ratio settings, the signal columns and their weights, every flag checked (the figure's
/// name too, before any work is done).
pub(super) fn settings(args: &AnalyzeArgs) -> Result<(RatioConfig, Vec<&str>, Vec<f64>), Failure> {
    let mut ratio = config_file::load(args.config.as_deref())?.ratio;
    if args.config.is_some() {
        said_measure(args, &ratio);
    }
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
            [Some(args.file()), args.wheels.as_deref(), args.config.as_deref()]
                .into_iter()
                .flatten()
                .collect();
        crate::failure::refuse_overwrite(plot, "--plot", &inputs)?;
    }
    Ok((ratio, signals, weights))
}

/// Names the flag a user typed rather than the meter's internal field, and a value the user
/// did not type by where it came from.
pub(super) fn rename_fields(e: lqri_logs::LogError, args: &AnalyzeArgs) -> lqri_logs::LogError {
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
                "signal" => "--signal".to_owned(),
                "aw_factors" => "--vector-sum".to_owned(),
                other => other.to_owned(),
            };
            let value = match (c.field.as_str(), &args.weights) {
                ("weights", Some(typed)) => typed.clone(),
                _ => c.value,
            };
            lqri_logs::LogError::Config(ConfigError { field, value, allowed: c.allowed })
        }
        // The library asks for the rate; here the flag that gives it is known.
        lqri_logs::LogError::Timing { file, message, needs_rate: true } => lqri_logs::LogError::Timing {
            file,
            message: format!("{message}; give the sampling rate with --fs"),
            needs_rate: false,
        },
        other => other,
    }
}
