//! `lqri tune`: a controller configuration from a robot's own logs.

use std::path::PathBuf;

use anyhow::Context;
use clap::Args;
use lqri_core::ControllerConfig;
use lqri_core::regulator::RegulatorLaw;
use lqri_fit::tune::{LogWindows, Tuning};
use serde::Serialize;

use super::terrain::vehicle_ref;
use crate::failure::{Classify, Failure, usage_error};
use report::{table, warnings};

mod logs;
mod measure;
mod report;

/// Flags of `lqri tune`.
#[derive(Debug, Args)]
pub struct TuneArgs {
    /// Logs: a BorealTC-style pair IMU.csv,WHEELS.csv (columns found by name: time, az;
    /// time, velL, velR), an MCAP file with sensor_msgs/Imu and nav_msgs/Odometry, or a
    /// rosbag2 folder (metadata.yaml; MCAP or SQLite .db3 storage).
    // At least one: checked in `run`, so that a bare --vector-sum that took the only LOG for
    // its factors says so.
    #[arg(value_name = "LOG")]
    logs: Vec<String>,
    /// The robot: a vehicle preset (jackal, husky) or a TOML file of one (its track width and
    /// top speed go into the configuration; for the jackal, the J100's effective track width,
    /// 0.5634 m, as its diff_drive_controller turns with it).
    #[arg(long)]
    vehicle: String,
    /// The speed the robot should drive at on the target group's ground, m/s: r0 is the
    /// fitted r (or a_w) there, and it is the start speed V0.
    #[arg(long)]
    target_speed_mps: Option<f64>,
    /// The window measure fitted: ratio (the paper's r) or iso2631 (ISO 2631-1's a_w, m/s²).
    #[arg(long)]
    measure: Option<String>,
    /// With --measure iso2631: the set point a_w, m/s², or an ISO 2631-1 Annex C class
    /// (not-uncomfortable: 0.315, a-little-uncomfortable: 0.5, fairly-uncomfortable: 0.8,
    /// uncomfortable: 1.25, very-uncomfortable: 2). V0 is then the target group's speed for it.
    #[arg(long, value_name = "A", allow_hyphen_values = true)]
    target_aw_mps2: Option<String>,
    /// With --measure iso2631: fit ISO 2631-1's vector sum over the logs' x, y and z
    /// accelerations (Wd, Wd, Wk; a CSV's ax, ay, az) with the factors KX,KY,KZ [default:
    /// 1,1,1, comfort], and write a configuration that regulates it (ratio.aw_axes =
    /// "vector-sum", the IMU's three axes).
    #[arg(long, value_name = "KX,KY,KZ", num_args = 0..=1, default_missing_value = "1,1,1")]
    vector_sum: Option<String>,
    /// Set point r0 to use instead of the target group's r at the target speed.
    #[arg(long)]
    r0: Option<f64>,
    /// A group label per log, in order [default: each log its own group, named by the log].
    #[arg(long)]
    label: Vec<String>,
    /// The group whose ground r0 is set on [default: the first group, said in the output].
    #[arg(long, value_name = "LABEL")]
    target_group: Option<String>,
    /// Write the controller configuration to this TOML file (`lqri config --config` checks
    /// it, `lqri node --config` runs it).
    #[arg(long, value_name = "FILE.toml")]
    out: Option<PathBuf>,
    /// One JSON object on stdout.
    #[arg(long)]
    json: bool,
    /// Draw r against speed, each group's fit and its scatter band, and r0 (SVG or PNG).
    #[arg(long, value_name = "FILE")]
    plot: Option<PathBuf>,
}

#[derive(Serialize)]
struct TuneJson<'a> {
    r0: f64,
    target_group: &'a str,
    slope: f64,
    slope_source: lqri_fit::tune::SlopeSource,
    /// With `slope_source` `not-rising`: the slope fitted, not used.
    not_rising_slope: Option<f64>,
    /// `None` for the default slope.
    slope_std_error: Option<f64>,
    slope_span: Option<f64>,
    fs_hz: f64,
    groups: Vec<GroupJson<'a>>,
    config: &'a ControllerConfig,
}

#[derive(Serialize)]
struct GroupJson<'a> {
    label: &'a str,
    logs: &'a [String],
    windows: usize,
    left_out: usize,
    left_out_by_reason: &'a lqri_fit::tune::LeftOut,
    speed_samples_set_aside: usize,
    fit: &'a lqri_fit::power_law::PowerLaw,
    oracle_speed_mps: Option<f64>,
    r_at_target: f64,
}

/// Runs `lqri tune`.
pub fn run(args: &TuneArgs) -> Result<String, Failure> {
    if args.logs.is_empty() {
        return Err(match args.vector_sum.as_deref() {
            Some(text) => crate::cmd::analyze::parse_vector_sum(text)
                .err()
                .unwrap_or_else(|| usage_error("tune needs at least one LOG")),
            None => usage_error("tune needs at least one LOG"),
        });
    }
    let vehicle = check_args(args)?;
    let m = measure::resolve(args)?;
    check_outputs(args)?;
    check_target_group(args)?;
    let windows = logs::read(args, m)?;
    let (tuning, target_mps) = measure::tune_for(&windows, args, m, vehicle.max_speed_mps)?;
    let given = args.r0.is_some() || m.aw_mps2.is_some();
    warnings(args, &tuning, (target_mps, given));
    let mut config = configuration(&tuning, &vehicle, target_mps, m)?;
    if args.vehicle == "jackal" {
        // The controller's wheel speeds must be the ones Clearpath's diff_drive_controller
        // drives (docs/ROS2.md); the simulator's 0.4 m is the paper's.
        config.vehicle = lqri_core::config::VehicleConfig::j100();
    }
    if let Some(path) = &args.out {
        write_config(path, &config)?;
    }
    if let Some(path) = &args.plot {
        plot(path, &tuning, &windows, &config)?;
    }
    if args.json {
        return json(&tuning, &config);
    }
    Ok(table(args, &tuning, &config, (target_mps, given)))
}

fn plot(
    path: &std::path::Path,
    tuning: &Tuning,
    logs: &[LogWindows],
    config: &ControllerConfig,
) -> Result<(), Failure> {
    let pooled: Vec<Vec<(f64, f64)>> = tuning
        .groups
        .iter()
        .map(|g| logs.iter().filter(|l| l.label == g.label).flat_map(|l| l.steady.iter().copied()).collect())
        .collect();
    let groups: Vec<lqri_plot::scatter::FitGroup<'_>> = tuning
        .groups
        .iter()
        .zip(&pooled)
        .map(|(g, windows)| lqri_plot::scatter::FitGroup {
            label: &g.label,
            windows,
            ln_c: g.fit.ln_c,
            slope: g.fit.slope,
            scatter_ln: g.fit.scatter_ln,
        })
        .collect();
    use lqri_plot::log::Quantity;
    let (quantity, name) = match (config.ratio.measure, config.ratio.aw_axes) {
        (lqri_core::Measure::Ratio, _) => (Quantity::RATIO, "r"),
        (_, lqri_core::comfort::AwAxes::Vertical) => (Quantity::AW, "a_w"),
        (_, lqri_core::comfort::AwAxes::VectorSum) => (Quantity::AW_VECTOR_SUM, "a_w (vector sum)"),
    };
    let title = format!(
        "{name} against speed: set point {}, slope {}",
        lqri_core::error::fixed(tuning.r0, 6),
        lqri_core::error::fixed(tuning.slope, 2)
    );
    if let Some(parent) = path.parent().filter(|p| !p.as_os_str().is_empty()) {
        std::fs::create_dir_all(parent).with_context(|| format!("creating {}", parent.display())).data()?;
    }
    lqri_plot::scatter::write_fit_figure(path, &title, quantity, &groups, tuning.r0).data()?;
    crate::failure::note(&format!("wrote {}", path.display()));
    Ok(())
}

/// Outputs that cannot be written, or would overwrite a log or each other, are refused
/// before any work; so are a log given twice and an empty label.
fn check_outputs(args: &TuneArgs) -> Result<(), Failure> {
    // Each log as the files it reads: `./a.mcap` and `a.mcap`, or a bag and its own file,
    // are the same windows.
    let resolved = crate::cmd::log_args::given_once(&args.logs, "", lqri_logs::inputs::resolved_files)?;
    crate::cmd::log_args::labels_fit(&args.label, args.logs.len())?;
    let inputs: Vec<&std::path::Path> =
        resolved.iter().flat_map(|(_, files)| files).map(std::path::PathBuf::as_path).collect();
    for (path, flag) in [(&args.out, "--out"), (&args.plot, "--plot")] {
        let Some(path) = path else { continue };
        crate::failure::require_folder_for(path, flag)?;
        crate::failure::refuse_inside_bag(path, flag, args.logs.iter().map(String::as_str))?;
        if let Some(input) = lqri_files::overwrites_input(path, inputs.iter().copied()) {
            return Err(usage_error(format!(
                "{flag} {}: that is the log {}; give another file",
                path.display(),
                input.display()
            )));
        }
    }
    if let (Some(out), Some(plot)) = (&args.out, &args.plot)
        && lqri_files::overwrites_input(out, [plot.as_path()]).is_some()
    {
        return Err(usage_error(format!("--out and --plot name the same file, {}", out.display())));
    }
    if let Some(plot) = &args.plot {
        let ext = plot.extension().map(|e| e.to_string_lossy().to_ascii_lowercase());
        if !matches!(ext.as_deref(), Some("svg" | "png")) {
            return Err(usage_error(format!("--plot {}: a .svg or .png file", plot.display())));
        }
    }
    Ok(())
}

/// A `--target-group` must be one of the groups the logs make.
fn check_target_group(args: &TuneArgs) -> Result<(), Failure> {
    let Some(wanted) = &args.target_group else { return Ok(()) };
    let labels = group_labels(args);
    if labels.contains(&wanted.as_str()) {
        return Ok(());
    }
    let how = if args.label.is_empty() {
        " (without --label, each log is its own group, named by the log)"
    } else {
        ""
    };
    // Quoted: a log's name (an `imu.csv,wheels.csv` pair) holds a comma of its own.
    let quoted: Vec<String> = labels.iter().map(|l| format!("'{l}'")).collect();
    Err(usage_error(format!(
        "--target-group '{wanted}': no such group; the groups are {}{how}",
        quoted.join(", ")
    )))
}

/// The groups' labels in order of first appearance.
fn group_labels(args: &TuneArgs) -> Vec<&str> {
    let mut labels: Vec<&str> = Vec::new();
    for (i, spec) in args.logs.iter().enumerate() {
        let label = args.label.get(i).unwrap_or(spec).as_str();
        if !labels.contains(&label) {
            labels.push(label);
        }
    }
    labels
}

/// The robot's controller: the defaults with the scale-free law, the tuned set point, slope,
/// rate and gravity, the vehicle's track and top speed, and the target as `V0`.
fn configuration(
    tuning: &Tuning,
    vehicle: &lqri_sim::vehicle::VehicleParams,
    target_mps: f64,
    m: measure::TuneMeasure,
) -> Result<ControllerConfig, Failure> {
    let mut c = ControllerConfig::default();
    c.ratio.measure = m.measure;
    if let Some(k) = m.factors {
        lqri_core::comfort::axes::sum_over_axes(&mut c, k);
    }
    c.regulator.law = RegulatorLaw::ScaleFree;
    c.regulator.r0 = tuning.r0;
    c.regulator.slope = tuning.slope.clamp(0.1, 20.0);
    c.regulator.v_lim_mps = vehicle.max_speed_mps;
    c.regulator.v0_mps = target_mps;
    c.regulator.v_min_mps = c.regulator.v_min_mps.min(target_mps);
    c.vehicle.track_width_m = vehicle.track_width_m;
    // No waypoint: a robot given this file waits for a goal rather than drive to the
    // library's default one.
    c.tracking.waypoints = Vec::new();
    c.ratio.fs_hz = tuning.fs_hz;
    c.imu.gravity = tuning.gravity;
    // As `lqri config` and the node say it of a configuration: a_w's band reaches 100 Hz.
    if let Some(w) = c.ratio.measure.band_warning(c.ratio.fs_hz) {
        crate::failure::note(&format!("warning: {w}"));
    }
    c.validate().context("the tuned configuration").usage()?;
    Ok(c)
}

/// The vehicle, after the arguments' ranges and agreement are checked.
fn check_args(args: &TuneArgs) -> Result<lqri_sim::vehicle::VehicleParams, Failure> {
    let (_, vehicle) = vehicle_ref(&args.vehicle)?;
    let top = vehicle.max_speed_mps;
    let lowest = lqri_core::regulator::MIN_FLOOR_MPS;
    if let Some(v) = args.target_speed_mps
        && !(v.is_finite() && v >= lowest && v <= top)
    {
        return Err(lqri_core::ConfigError::new(
            "--target-speed-mps",
            v,
            format!("a speed from {lowest} m/s to the vehicle's top speed, {top} m/s"),
        ))
        .usage();
    }
    if let Some(r0) = args.r0
        && !(r0.is_finite() && r0 > 0.0 && r0 < 1.0)
    {
        return Err(lqri_core::ConfigError::new("--r0", r0, "(0, 1)")).usage();
    }
    Ok(vehicle)
}

/// The configuration written to `path`.
fn write_config(path: &std::path::Path, config: &ControllerConfig) -> Result<(), Failure> {
    if let Some(parent) = path.parent().filter(|p| !p.as_os_str().is_empty()) {
        std::fs::create_dir_all(parent).with_context(|| format!("creating {}", parent.display())).data()?;
    }
    // Atomically, as every output: a full disk must not leave an empty configuration
    // (which used to load as the defaults), nor may a symlink be written through.
    lqri_files::write_text(path, &config.to_commented_toml())
        .with_context(|| format!("writing {}", path.display()))
        .data()?;
    crate::failure::note(&format!("wrote {}", path.display()));
    Ok(())
}

/// `--json`: the tuning and the configuration, one object.
fn json(tuning: &Tuning, config: &ControllerConfig) -> Result<String, Failure> {
    let groups = tuning
        .groups
        .iter()
        .map(|g| GroupJson {
            label: &g.label,
            logs: &g.logs,
            windows: g.windows,
            left_out: g.left_out.total(),
            left_out_by_reason: &g.left_out,
            speed_samples_set_aside: g.set_aside_samples,
            fit: &g.fit,
            oracle_speed_mps: g.oracle_speed_mps,
            r_at_target: g.r_at_target,
        })
        .collect();
    let json = TuneJson {
        r0: tuning.r0,
        target_group: tuning.target().map_or("", |g| g.label.as_str()),
        slope: tuning.slope,
        slope_source: tuning.slope_source,
        not_rising_slope: tuning.not_rising_slope,
        slope_std_error: tuning.slope_fit.map(|c| c.std_error),
        slope_span: tuning.slope_fit.map(|c| c.span),
        fs_hz: tuning.fs_hz,
        groups,
        config,
    };
    Ok(format!("{}\n", serde_json::to_string(&json).data()?))
}
