//! `lqri terrain fit` and `lqri terrain predict`: surfaces fitted to real runs, and the median
//! ratio a surface gives at a speed.

use std::fmt::Write as _;
use std::path::PathBuf;

use clap::Args;
use lqri_fit::{FitResult, FitSettings, ModelSettings, SpeedGroup, groups, load_run, observe};
use lqri_sim::presets;
use lqri_sim::scenario::SurfaceRef;
use lqri_sim::terrain::Surface;
use serde::Serialize;

use super::terrain::{surface_ref, vehicle_ref};
use crate::failure::{Classify, Failure};

/// Flags of `lqri terrain fit`.
#[derive(Debug, Args)]
pub struct FitArgs {
    /// Runs: a BorealTC pair `imu_XX.csv,pro_XX.csv`, or an MCAP file with Imu and Odometry.
    #[arg(required = true, value_name = "RUN")]
    runs: Vec<String>,
    #[command(flatten)]
    model: ModelFlags,
    /// Write the fitted surface to this TOML file.
    #[arg(long, value_name = "TERRAIN.toml")]
    out: Option<PathBuf>,
    /// Name of the fitted surface [default: the output file's stem].
    #[arg(long)]
    name: Option<String>,
}

/// How the simulator stands in for the vehicle, for both commands.
#[derive(Debug, Args)]
pub struct ModelFlags {
    /// A vehicle preset (jackal, husky) or a TOML file of one; no default, as each terrain
    /// preset is one vehicle's.
    #[arg(long)]
    vehicle: String,
    /// Simulated time per speed, s.
    #[arg(long, default_value_t = 90.0)]
    duration_s: f64,
    /// Seed of the simulated terrain and IMU.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// One JSON object on stdout.
    #[arg(long)]
    json: bool,
}

/// Flags of `lqri terrain predict`.
#[derive(Debug, Args)]
pub struct PredictArgs {
    /// A surface preset (asphalt, flooring, ice, sandy-loam, snow, concrete, …) or a TOML file
    /// of one.
    #[arg(long)]
    terrain: String,
    /// Speed, m/s.
    #[arg(long, allow_negative_numbers = true)]
    speed: f64,
    #[command(flatten)]
    model: ModelFlags,
}

#[derive(Serialize)]
struct GroupJson {
    run: String,
    speed_mps: f64,
    windows: usize,
    r_measured: f64,
    r_fitted: f64,
    r_low_measured: f64,
    r_low_fitted: f64,
}

#[derive(Serialize)]
struct FitJson<'a> {
    surface: &'a Surface,
    cost: f64,
    groups: Vec<GroupJson>,
}

fn check_duration(d: f64) -> Result<(), Failure> {
    if d.is_finite() && (5.0..=3600.0).contains(&d) {
        Ok(())
    } else {
        Err(lqri_core::ConfigError::new("--duration-s", d, "[5, 3600] s")).usage()
    }
}

/// The surface named by a preset or given in a TOML file.
fn surface_of(arg: &str) -> Result<Surface, Failure> {
    match surface_ref(arg)? {
        SurfaceRef::Inline(s) => {
            s.validate("terrain").usage()?;
            Ok(s)
        }
        SurfaceRef::Preset(name) => presets::surface(&name).usage(),
    }
}

/// `--out` may not write over a file a run or the vehicle reads (a bag's own files too),
/// nor into a bag being read.
fn check_out(out: &std::path::Path, args: &FitArgs) -> Result<(), Failure> {
    let files: Vec<std::path::PathBuf> =
        args.runs.iter().flat_map(|spec| lqri_logs::inputs::resolved_files(spec)).collect();
    let inputs: Vec<&std::path::Path> = files
        .iter()
        .map(std::path::PathBuf::as_path)
        .chain(std::iter::once(std::path::Path::new(&args.model.vehicle)))
        .collect();
    crate::failure::refuse_overwrite(out, "--out", &inputs)?;
    crate::failure::refuse_inside_bag(out, "--out", args.runs.iter().map(String::as_str))
}

/// Runs `lqri terrain fit`.
pub fn fit(args: &FitArgs) -> Result<String, Failure> {
    check_duration(args.model.duration_s)?;
    if let Some(out) = &args.out {
        check_out(out, args)?;
    }
    let (vehicle, _) = vehicle_ref(&args.model.vehicle)?;
    let mut runs = Vec::new();
    for spec in &args.runs {
        let run = load_run(spec).map_err(|e| match e {
            lqri_fit::FitError::RunSpec { .. } => crate::failure::usage_error(e),
            other => Failure { code: crate::failure::EXIT_DATA, error: other.into() },
        })?;
        let windows = observe(&run.az, &run.track, None).data()?;
        runs.push((run.name, groups(&windows)));
    }
    let name = args.name.clone().unwrap_or_else(|| {
        args.out
            .as_ref()
            .and_then(|p| p.file_stem())
            .map_or("fitted".into(), |s| s.to_string_lossy().into_owned())
    });
    let settings = FitSettings {
        name,
        model: ModelSettings { duration_s: args.model.duration_s, seed: args.model.seed },
    };
    let bar = super::experiment::progress_bar("terrain fit", "simulations");
    // Evaluations finish out of order on rayon's threads: count them, do not place them.
    let result = lqri_fit::fit_surface_tracked(&vehicle, &runs, &settings, &|_, most| {
        if let Some(b) = &bar {
            b.set_length(most as u64);
            b.inc(1);
        }
    });
    if let Some(b) = &bar {
        b.finish_and_clear();
    }
    let result = result.data()?;
    let table = fit_table(&result, &args.model.vehicle);
    if let Some(path) = &args.out {
        let body = toml::to_string(&result.surface).data()?;
        let mut text = String::new();
        for line in table.lines() {
            let _ = writeln!(text, "# {line}");
        }
        text.push_str(&body);
        lqri_files::write_text(path, &text)
            .map_err(|e| anyhow::anyhow!("{}: cannot write: {e}", path.display()))
            .data()?;
        crate::failure::note(&format!("wrote {}", path.display()));
    }
    let mut out = String::new();
    if args.model.json {
        let json = FitJson {
            surface: &result.surface,
            cost: result.cost,
            groups: result
                .groups
                .iter()
                .map(|g| GroupJson {
                    run: g.run.clone(),
                    speed_mps: g.measured.speed_mps,
                    windows: g.measured.windows,
                    r_measured: g.measured.r_median,
                    r_fitted: g.fitted.r_median,
                    r_low_measured: g.measured.r_low_median,
                    r_low_fitted: g.fitted.r_low_median,
                })
                .collect(),
        };
        outln!(out, "{}", serde_json::to_string(&json).data()?);
    } else {
        out.push_str(&table);
    }
    Ok(out)
}

fn fit_table(result: &FitResult, vehicle: &str) -> String {
    let mut out = String::new();
    let s = &result.surface;
    outln!(
        out,
        "surface {} on {vehicle}: G_d(n0) = {:.3e} m^3 (waviness {}), lug relief {:.3e} m; cost {:.4} ({} simulations)",
        s.name,
        s.roughness.gd_n0(),
        s.roughness.waviness,
        s.lug_relief_m,
        result.cost,
        result.evaluations
    );
    outln!(
        out,
        "{:<40} {:>9} {:>7} {:>10} {:>10} {:>6} {:>10} {:>10}",
        "run",
        "speed_mps",
        "windows",
        "r_measured",
        "r_fitted",
        "ratio",
        "low_meas",
        "low_fit"
    );
    for g in &result.groups {
        outln!(
            out,
            "{:<40} {:>9.3} {:>7} {:>10.5} {:>10.5} {:>6.2} {:>10.5} {:>10.5}",
            short(&g.run),
            g.measured.speed_mps,
            g.measured.windows,
            g.measured.r_median,
            g.fitted.r_median,
            g.fitted.r_median / g.measured.r_median,
            g.measured.r_low_median,
            g.fitted.r_low_median
        );
    }
    out
}

/// A run by the last folder and name of each of its files (`ICE/imu_03.csv,ICE/pro_03.csv`):
/// enough to tell runs apart without the machine's paths.
fn short(run: &str) -> String {
    run.split(',')
        .map(|file| {
            let parts: Vec<&str> = file.rsplit(['/', '\\']).take(2).collect();
            parts.into_iter().rev().collect::<Vec<_>>().join("/")
        })
        .collect::<Vec<_>>()
        .join(",")
}

#[derive(Serialize)]
struct PredictJson {
    speed_mps: f64,
    r_median: f64,
    r_p10: f64,
    r_p90: f64,
    r_low_median: f64,
    windows: usize,
}

/// Runs `lqri terrain predict`.
pub fn predict(args: &PredictArgs) -> Result<String, Failure> {
    check_duration(args.model.duration_s)?;
    let surface = surface_of(&args.terrain)?;
    let (vehicle, params) = vehicle_ref(&args.model.vehicle)?;
    if !(args.speed.is_finite() && args.speed > 0.0 && args.speed <= params.max_speed_mps) {
        return Err(lqri_core::ConfigError::new(
            "--speed",
            args.speed,
            format!("(0, {}] m/s, the vehicle's top speed", params.max_speed_mps),
        ))
        .usage();
    }
    let settings = ModelSettings { duration_s: args.model.duration_s, seed: args.model.seed };
    let g: SpeedGroup = lqri_fit::simulated_group(&vehicle, &surface, args.speed, &settings).usage()?;
    let mut out = String::new();
    if args.model.json {
        let json = PredictJson {
            speed_mps: args.speed,
            r_median: g.r_median,
            r_p10: g.r_p10,
            r_p90: g.r_p90,
            r_low_median: g.r_low_median,
            windows: g.windows,
        };
        outln!(out, "{}", serde_json::to_string(&json).data()?);
    } else {
        outln!(
            out,
            "{} on {} at {} m/s: median r {:.6} (p10 {:.6}, p90 {:.6}) over {} windows",
            args.terrain,
            args.model.vehicle,
            lqri_core::error::echo(args.speed),
            g.r_median,
            g.r_p10,
            g.r_p90,
            g.windows
        );
    }
    Ok(out)
}
