//! `lqri config`: print the default configuration, or check and print a file's.

use std::path::PathBuf;

use clap::Args;

use anyhow::Context;

use crate::config_file;
use crate::failure::{Classify, Failure, usage_error};

/// A commented controller configuration with each `[table]` header put under `prefix`.
fn prefix_tables(text: &str, prefix: &str) -> String {
    let mut out = String::with_capacity(text.len() + 256);
    for line in text.lines() {
        match line.strip_prefix('[') {
            Some(rest) if !line.starts_with("[[") => {
                out.push('[');
                out.push_str(prefix);
                out.push_str(rest);
            }
            _ => out.push_str(line),
        }
        out.push('\n');
    }
    out
}

/// Flags of `lqri config`.
#[derive(Debug, Args)]
pub struct ConfigArgs {
    /// Print the default configuration as commented TOML.
    #[arg(long, conflicts_with = "config")]
    print_default: bool,
    /// Check this configuration file and print it in full, defaults filled in: a controller
    /// configuration, or a node configuration ([ros] and [controller], as `lqri node
    /// --config` takes).
    #[arg(long)]
    config: Option<PathBuf>,
}

/// Runs `lqri config`.
pub fn run(args: &ConfigArgs) -> Result<String, Failure> {
    let mut out = String::new();
    if !args.print_default && args.config.is_none() {
        return Err(usage_error("say --print-default, or --config FILE to check a file"));
    }
    if let Some(path) = &args.config {
        let text = config_file::read_text(path)?;
        let tables: toml::Table = config_file::parse_text(path, &text)?;
        if tables.contains_key("ros") || tables.contains_key("controller") {
            let node = super::ros::read_config(path)?;
            node.validate().with_context(|| path.display().to_string()).usage()?;
            // The node's wiring as TOML, then the controller's part commented, as
            // `--print-default` prints it.
            let ros = toml::to_string(&toml::Table::from_iter([(
                "ros".to_owned(),
                toml::Value::try_from(&node.ros).data()?,
            )]))
            .data()?;
            outln!(out, "# lqri node configuration: [ros], then the controller under [controller]\n");
            out.push_str(&ros);
            outln!(out, "\n[controller]");
            out.push_str(&prefix_tables(&node.controller.to_commented_toml(), "controller."));
            outln!(out, "{}", gain_line(&node.controller));
            measure_warnings(&node.controller);
            return Ok(out);
        }
    }
    let config = config_file::load(args.config.as_deref())?;
    out.push_str(&config.to_commented_toml());
    outln!(out, "{}", gain_line(&config));
    measure_warnings(&config);
    Ok(out)
}

/// With `a_w` as the measure, what an IMU slower than 200 Hz leaves out of Wk's band, and a
/// set point or a slope that is the ratio's default left in place, on stderr (warnings: the
/// measure still works).
pub(crate) fn measure_warnings(config: &lqri_core::ControllerConfig) {
    let measure = config.ratio.measure;
    let warnings = [
        measure.band_warning(config.ratio.fs_hz),
        measure.set_point_warning(config.regulator.r0),
        slope_warning(config),
    ];
    for w in warnings.into_iter().flatten() {
        crate::failure::note(&format!("warning: {w}"));
    }
}

/// `regulator.slope` left at `r`'s default with `a_w` the measure: `a_w` grows about half as
/// fast with speed, or slower (docs/COMFORT.md), and a law that takes 2 moves the limit by less
/// than half of what the ground asks. Said, not refused: a robot's logs may say 2.
fn slope_warning(config: &lqri_core::ControllerConfig) -> Option<String> {
    let (measure, slope) = (config.ratio.measure, config.regulator.slope);
    (measure == lqri_core::Measure::Iso2631 && slope == lqri_core::Measure::Ratio.default_slope()).then(|| {
        format!(
            "regulator.slope = {slope} is the ratio's default, and with ratio.measure = \"iso2631\" a_w grows more \
             slowly with speed (0.6-0.95 on BorealTC's asphalt, ice and snow): `lqri tune --measure iso2631` fits it, and {} is what it \
             writes when no log can",
            measure.default_slope()
        )
    })
}

/// Which way the gain follows the heading with these weights, as a closing comment.
fn gain_line(config: &lqri_core::ControllerConfig) -> String {
    format!("\n# The gain: {}.", config.lqr.gain_path().describe())
}
