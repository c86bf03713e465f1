//! `lqri terrain curve`: median ratio against constant speed, and the oracle speed.

use std::path::Path;

use anyhow::Context;
use clap::{Args, Subcommand};
use lqri_core::error::echo;
use lqri_fit::curve::{curve, curve_speeds, oracle_speed};
use lqri_sim::constant::CurveSettings;
use lqri_sim::presets;
use lqri_sim::scenario::{SurfaceRef, VehicleRef};
use lqri_sim::vehicle::VehicleParams;
use serde::Serialize;

use crate::failure::{Classify, Failure};

/// `lqri terrain …`.
#[derive(Debug, Subcommand)]
pub enum TerrainCommand {
    /// Median r against constant speed (0.1 … V_lim) and the oracle speed where it equals r0.
    Curve(CurveArgs),
    /// Fit a surface to real runs: the roughness and lug relief whose simulated r matches
    /// the measured r at the runs' speeds.
    Fit(super::terrain_fit::FitArgs),
    /// The median r the simulator predicts on a surface at one speed.
    Predict(super::terrain_fit::PredictArgs),
}

/// Flags of `lqri terrain curve`.
#[derive(Debug, Args)]
pub struct CurveArgs {
    /// A surface preset (concrete, grass, mulch; asphalt, flooring, ice, sandy-loam, snow for the
    /// Husky; iso-a … iso-h) or a TOML file of one.
    #[arg(long)]
    terrain: String,
    /// A vehicle preset (jackal, husky) or a TOML file of one; no default, as each terrain
    /// preset is one vehicle's.
    #[arg(long)]
    vehicle: String,
    /// Set point r0 of the oracle speed, in the measure's unit (m/s² for iso2631).
    #[arg(long, default_value_t = 0.1)]
    r0: f64,
    /// The window measure: ratio (the paper's r) or iso2631 (ISO 2631-1's a_w, m/s²).
    #[arg(long, default_value = "ratio")]
    measure: String,
    /// Simulated time per speed, s.
    #[arg(long, default_value_t = 60.0)]
    duration_s: f64,
    /// Seed of the terrain and the IMU.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// One JSON object on stdout.
    #[arg(long)]
    json: bool,
}

#[derive(Serialize)]
struct PointJson {
    speed_mps: f64,
    r_median: f64,
    r_p10: f64,
    r_p90: f64,
    windows: usize,
}

#[derive(Serialize)]
struct CurveJson {
    terrain: String,
    vehicle: String,
    /// The measure the medians are of: `ratio` or `iso2631`.
    measure: &'static str,
    r0: f64,
    points: Vec<PointJson>,
    oracle_speed_mps: Option<f64>,
}

/// A surface from a preset name or a TOML file.
pub fn surface_ref(arg: &str) -> Result<SurfaceRef, Failure> {
    if Path::new(arg).is_file() || arg.ends_with(".toml") {
        let surface: lqri_sim::terrain::Surface = crate::config_file::parse_file(Path::new(arg))?;
        surface.validate("surface").with_context(|| arg.to_owned()).usage()?;
        return Ok(SurfaceRef::Inline(surface));
    }
    presets::surface(arg).usage()?;
    Ok(SurfaceRef::Preset(arg.to_owned()))
}

/// A vehicle from a preset name or a TOML file.
pub fn vehicle_ref(arg: &str) -> Result<(VehicleRef, VehicleParams), Failure> {
    if Path::new(arg).is_file() || arg.ends_with(".toml") {
        let params: VehicleParams = crate::config_file::parse_file(Path::new(arg))?;
        params.validate("vehicle").with_context(|| arg.to_owned()).usage()?;
        return Ok((VehicleRef::Params(Box::new(params.clone())), params));
    }
    let params = VehicleParams::preset(arg).usage()?;
    Ok((VehicleRef::Preset(arg.to_owned()), params))
}

/// Runs `lqri terrain …`.
pub fn run(command: &TerrainCommand) -> Result<String, Failure> {
    let args = match command {
        TerrainCommand::Curve(args) => args,
        TerrainCommand::Fit(args) => return super::terrain_fit::fit(args),
        TerrainCommand::Predict(args) => return super::terrain_fit::predict(args),
    };
    let measure = super::benchmark::measure_named(Some(&args.measure))?;
    // The same range a configuration's regulator.r0 has in that measure.
    let check = lqri_core::regulator::RegulatorConfig { r0: args.r0, ..Default::default() };
    check
        .validate_for("", measure)
        .map_err(|e| lqri_core::ConfigError::new("--r0", args.r0, e.allowed))
        .usage()?;
    if !(args.duration_s.is_finite() && (5.0..=3600.0).contains(&args.duration_s)) {
        return Err(lqri_core::ConfigError::new("--duration-s", args.duration_s, "[5, 3600] s")).usage();
    }
    let surface = surface_ref(&args.terrain)?;
    let (vehicle, params) = vehicle_ref(&args.vehicle)?;
    let mut settings =
        CurveSettings { duration_s: args.duration_s, seed: args.seed, ..CurveSettings::default() };
    settings.controller.ratio.measure = measure;
    let points = curve(&vehicle, &surface, &curve_speeds(params.max_speed_mps), &settings).usage()?;
    // Above r0 already at the slowest speed: no speed meets r0 (the oracle is not that speed).
    let above_everywhere = points.first().is_some_and(|p| p.r_median >= args.r0);
    let oracle = oracle_speed(&points, args.r0).filter(|_| !above_everywhere);
    let curve = Curve { measure, points: &points, oracle, above_everywhere, top_mps: params.max_speed_mps };
    if args.json {
        return curve_json(args, &curve);
    }
    Ok(curve_text(args, &curve))
}

/// A curve measured, for its outputs.
struct Curve<'a> {
    measure: lqri_core::Measure,
    points: &'a [lqri_fit::curve::CurvePoint],
    oracle: Option<f64>,
    above_everywhere: bool,
    top_mps: f64,
}

/// `--json`: the curve as one object.
fn curve_json(args: &CurveArgs, c: &Curve<'_>) -> Result<String, Failure> {
    let mut out = String::new();
    let (measure, points, oracle) = (c.measure, c.points, c.oracle);
    let json = CurveJson {
        terrain: args.terrain.clone(),
        vehicle: args.vehicle.clone(),
        measure: measure.as_str(),
        r0: args.r0,
        points: points
            .iter()
            .map(|p| PointJson {
                speed_mps: p.speed_mps,
                r_median: p.r_median,
                r_p10: p.r_p10,
                r_p90: p.r_p90,
                windows: p.windows,
            })
            .collect(),
        oracle_speed_mps: oracle,
    };
    outln!(out, "{}", serde_json::to_string(&json).data()?);
    Ok(out)
}

/// The curve as a table, and the oracle speed.
fn curve_text(args: &CurveArgs, c: &Curve<'_>) -> String {
    let mut out = String::new();
    let (measure, points, oracle, above_everywhere) = (c.measure, c.points, c.oracle, c.above_everywhere);
    outln!(
        out,
        "{} on {} ({} s per speed, seed {})",
        args.terrain,
        args.vehicle,
        echo(args.duration_s),
        args.seed
    );
    let m = if measure == lqri_core::Measure::Ratio { "r" } else { "aw" };
    outln!(
        out,
        "{:>9} {:>9} {:>9} {:>9} {:>8}",
        "speed_mps",
        format!("{m}_median"),
        format!("{m}_p10"),
        format!("{m}_p90"),
        "windows"
    );
    if measure == lqri_core::Measure::Iso2631 {
        outln!(out, "(a_w: ISO 2631-1 Wk-weighted r.m.s. of each 1 s window, m/s²)");
    }
    for p in points {
        outln!(
            out,
            "{:>9.2} {:>9.4} {:>9.4} {:>9.4} {:>8}",
            p.speed_mps,
            p.r_median,
            p.r_p10,
            p.r_p90,
            p.windows
        );
    }
    match (oracle, points.first()) {
        (Some(v), _) => outln!(out, "oracle speed (median r = r0 = {}): {v:.3} m/s", echo(args.r0)),
        (None, Some(first)) if above_everywhere => outln!(
            out,
            "no speed meets r0 = {}: median r is {:.4} already at {:.2} m/s, the slowest speed tried",
            echo(args.r0),
            first.r_median,
            first.speed_mps
        ),
        (None, _) => outln!(out, "median r stays below r0 = {} up to {} m/s", echo(args.r0), echo(c.top_mps)),
    }
    out
}
