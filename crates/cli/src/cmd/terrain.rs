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
    /// Set point r0 of the oracle speed, in the measure's unit: the ratio's, or with iso2631
    /// a_w in m/s² or an ISO 2631-1 Annex C class [default: 0.1 for the ratio, 0.5 m/s² for
    /// iso2631, as `experiment benchmark` takes]
    #[arg(long, allow_hyphen_values = true)]
    r0: Option<String>,
    /// The window measure: ratio (the paper's r) or iso2631 (ISO 2631-1's a_w, m/s²).
    #[arg(long, default_value = "ratio")]
    measure: String,
    /// With iso2631: ISO 2631-1's vector sum over the simulated IMU's x, y and z (Wd, Wd, Wk)
    /// with the factors KX,KY,KZ [default: 1,1,1, comfort].
    #[arg(long, value_name = "KX,KY,KZ", num_args = 0..=1, default_missing_value = "1,1,1")]
    vector_sum: Option<String>,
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
    /// With the vector sum, its factors `[k_x, k_y, k_z]` (absent: the vertical alone).
    #[serde(skip_serializing_if = "Option::is_none")]
    aw_factors: Option<[f64; 3]>,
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
    let r0 = set_point(args, measure)?;
    if !(args.duration_s.is_finite() && (5.0..=3600.0).contains(&args.duration_s)) {
        return Err(lqri_core::ConfigError::new("--duration-s", args.duration_s, "[5, 3600] s")).usage();
    }
    let surface = surface_ref(&args.terrain)?;
    let (vehicle, params) = vehicle_ref(&args.vehicle)?;
    let mut settings =
        CurveSettings { duration_s: args.duration_s, seed: args.seed, ..CurveSettings::default() };
    settings.controller.ratio.measure = measure;
    let aw_factors = crate::cmd::analyze::vector_sum_for(args.vector_sum.as_deref(), measure)?;
    if let Some(k) = aw_factors {
        lqri_core::comfort::axes::sum_over_axes(&mut settings.controller, k);
    }
    let points = curve(&vehicle, &surface, &curve_speeds(params.max_speed_mps), &settings).usage()?;
    // Above r0 from the slowest speed with no crossing after it: no speed meets r0 (the
    // oracle is not that speed).
    let oracle = oracle_speed(&points, r0);
    let first = points.first();
    let above_everywhere = first.is_some_and(|p| p.r_median >= r0 && oracle == Some(p.speed_mps));
    let oracle = oracle.filter(|_| !above_everywhere);
    let top_mps = params.max_speed_mps;
    let curve = Curve { measure, aw_factors, r0, points: &points, oracle, above_everywhere, top_mps };
    if args.json {
        return curve_json(args, &curve);
    }
    Ok(curve_text(args, &curve))
}

/// `--r0` in `measure`'s unit, or its default; checked against the range a configuration's
/// `regulator.r0` has in that measure.
fn set_point(args: &CurveArgs, measure: lqri_core::Measure) -> Result<f64, Failure> {
    let r0 = match (measure, args.r0.as_deref()) {
        (lqri_core::Measure::Iso2631, Some(text)) => {
            return super::benchmark::aw_set_point(text).map_err(|f| renamed(f, "--target-aw-mps2", "--r0"));
        }
        (lqri_core::Measure::Iso2631, None) => return Ok(super::benchmark::DEFAULT_TARGET_AW_MPS2),
        (lqri_core::Measure::Ratio, None) => 0.1,
        (lqri_core::Measure::Ratio, Some(text)) => text
            .trim()
            .parse::<f64>()
            .map_err(|_| crate::failure::usage_error(format!("--r0 {text}: not a number")))?,
    };
    let check = lqri_core::regulator::RegulatorConfig { r0, ..Default::default() };
    check
        .validate_for("", measure)
        .map_err(|e| lqri_core::ConfigError::new("--r0", r0, e.allowed))
        .usage()?;
    Ok(r0)
}

/// `failure` told of `to` where it names `from` (a parser shared with another flag).
fn renamed(failure: Failure, from: &str, to: &str) -> Failure {
    Failure { code: failure.code, error: anyhow::anyhow!("{}", failure.error.to_string().replace(from, to)) }
}

/// A curve measured, for its outputs.
struct Curve<'a> {
    measure: lqri_core::Measure,
    aw_factors: Option<[f64; 3]>,
    r0: f64,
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
        aw_factors: c.aw_factors,
        r0: c.r0,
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
    match c.aw_factors {
        Some([kx, ky, kz]) => {
            outln!(
                out,
                "(a_w: ISO 2631-1's vector sum of each 1 s window over x, y and z (Wd, Wd, Wk), factors {kx}, {ky}, {kz}, m/s²)"
            );
        }
        None if measure == lqri_core::Measure::Iso2631 => {
            outln!(out, "(a_w: ISO 2631-1 Wk-weighted r.m.s. of each 1 s window, m/s²)");
        }
        None => {}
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
    // Under the table, as the benchmark's is.
    if c.aw_factors.is_some() {
        out += lqri_sim::SIMULATED_HORIZONTAL_NOTE;
    }
    let (m, unit) = if measure == lqri_core::Measure::Ratio { ("r", "") } else { ("a_w", " m/s²") };
    let r0 = format!("{}{unit}", echo(c.r0));
    match (oracle, points.first()) {
        (Some(v), _) => outln!(out, "oracle speed (median {m} = r0 = {r0}): {v:.3} m/s"),
        (None, Some(first)) if above_everywhere => outln!(
            out,
            "no speed meets r0 = {r0}: median {m} is {:.4} already at {:.2} m/s, the slowest speed tried",
            first.r_median,
            first.speed_mps
        ),
        (None, Some(first)) if first.r_median >= c.r0 => outln!(
            out,
            "median {m} is at or above r0 = {r0} at {:.2} m/s and below it from there up to {} m/s: flat out",
            first.speed_mps,
            echo(c.top_mps)
        ),
        (None, _) => outln!(out, "median {m} stays below r0 = {r0} up to {} m/s", echo(c.top_mps)),
    }
    out
}
