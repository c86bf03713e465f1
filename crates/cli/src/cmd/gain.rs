//! `lqri gain`: A_d, B_d and K for one linearisation point.

use std::path::PathBuf;

use clap::Args;
use lqri_core::discretize::c2d_zoh;
use lqri_core::lqr::finite_horizon_lqr;
use lqri_core::{ConfigError, DiffDrive};
use nalgebra::SMatrix;
use serde::Serialize;

use crate::config_file;
use crate::failure::{Classify, Failure};
use crate::parse::parse_list;

/// Flags of `lqri gain`.
#[derive(Debug, Args)]
pub struct GainArgs {
    /// Heading θ0 to linearise about, rad.
    #[arg(long, allow_negative_numbers = true)]
    theta: f64,
    /// Track width w, m [default: the vehicle's, or the configuration's].
    #[arg(long, allow_negative_numbers = true)]
    track_width: Option<f64>,
    /// Whose track width is the default: `paper` (0.4 m, the paper's Jackal model, which SPEC's
    /// reference gains use), `jackal` (0.5634 m: the J100's wheel separation times its
    /// multiplier, as `lqri node` and its diff_drive_controller turn with) or `husky`
    /// (0.555 m) [default: paper].
    #[arg(long, value_parser = ["paper", "jackal", "husky"])]
    vehicle: Option<String>,
    /// Discretisation period Δt, s [default: 0.01].
    #[arg(long, allow_negative_numbers = true)]
    dt: Option<f64>,
    /// Riccati steps of the finite-horizon LQR [default: 50].
    #[arg(long, allow_negative_numbers = true)]
    horizon: Option<usize>,
    /// Diagonal of Q as A,B,C (x, y, θ) [default: 5,5,0.5].
    #[arg(long, allow_hyphen_values = true)]
    q: Option<String>,
    /// Diagonal of R as A,B (v_L, v_R) [default: 1,1].
    #[arg(long, allow_hyphen_values = true)]
    r: Option<String>,
    /// Controller configuration (TOML) for the defaults of the flags above.
    #[arg(long)]
    config: Option<PathBuf>,
    /// One JSON object on stdout, every number at full precision.
    #[arg(long)]
    json: bool,
}

#[derive(Serialize)]
struct GainJson {
    theta: f64,
    #[serde(rename = "Ad")]
    ad: Vec<Vec<f64>>,
    #[serde(rename = "Bd")]
    bd: Vec<Vec<f64>>,
    #[serde(rename = "K")]
    k: Vec<Vec<f64>>,
}

fn rows<const R: usize, const C: usize>(m: &SMatrix<f64, R, C>) -> Vec<Vec<f64>> {
    (0..R).map(|i| (0..C).map(|j| m[(i, j)]).collect()).collect()
}

/// Runs `lqri gain`.
pub fn run(args: &GainArgs) -> Result<String, Failure> {
    let mut out = String::new();
    let config = config_file::load(args.config.as_deref())?;
    if !args.theta.is_finite() {
        return Err(ConfigError::new("--theta", args.theta, "a finite angle in rad")).usage();
    }
    let mut lqr = config.lqr;
    if let Some(dt) = args.dt {
        lqr.dt_s = dt;
    }
    if let Some(h) = args.horizon {
        lqr.horizon = h;
    }
    if let Some(q) = &args.q {
        let d: [f64; 3] = parse_list(q, "--q")?;
        lqr.q = [[d[0], 0.0, 0.0], [0.0, d[1], 0.0], [0.0, 0.0, d[2]]];
    }
    if let Some(r) = &args.r {
        let d: [f64; 2] = parse_list(r, "--r")?;
        lqr.r = [[d[0], 0.0], [0.0, d[1]]];
    }
    let flag = |field: String| {
        match field.as_str() {
            "dt_s" => "--dt",
            "horizon" => "--horizon",
            "q" => "--q",
            "r" => "--r",
            _ => "lqr",
        }
        .to_owned()
    };
    // A matrix built from a flag is echoed as the user typed it, not as nested arrays.
    let typed = |field: &str| match field {
        "q" => args.q.clone(),
        "r" => args.r.clone(),
        _ => None,
    };
    lqr.validate("")
        .map_err(|e| ConfigError {
            field: flag(e.field.clone()),
            value: typed(&e.field).unwrap_or(e.value),
            allowed: e.allowed,
        })
        .usage()?;
    let vehicle =
        lqri_core::config::VehicleConfig { track_width_m: track_width(args, config.vehicle.track_width_m)? };
    vehicle.validate("").map_err(|e| ConfigError { field: "--track-width".into(), ..e }).usage()?;
    let width = vehicle.track_width_m;
    let model = DiffDrive::new(width)
        .map_err(|_| ConfigError::new("--track-width", width, "a finite length above 0 m"))
        .usage()?;
    let weights = lqr.weights("").usage()?;
    let (a, b) = model.frozen_heading(args.theta);
    let sys = c2d_zoh::<3, 2, 5>(&a, &b, lqr.dt_s).usage()?;
    let gain = finite_horizon_lqr(&sys, &weights, lqr.horizon).data()?;
    if args.json {
        let json = GainJson { theta: args.theta, ad: rows(&sys.a), bd: rows(&sys.b), k: rows(&gain.k) };
        outln!(out, "{}", serde_json::to_string(&json).data()?);
    } else {
        outln!(
            out,
            "theta0 = {} rad, w = {} m, dt = {} s, horizon = {}",
            lqri_core::error::echo(args.theta),
            lqri_core::error::echo(width),
            lqri_core::error::echo(lqr.dt_s),
            lqr.horizon
        );
        print_matrix(&mut out, "A_d", &rows(&sys.a), &["x", "y", "θ"], &["x", "y", "θ"]);
        print_matrix(&mut out, "B_d", &rows(&sys.b), &["x", "y", "θ"], &["v_L", "v_R"]);
        print_matrix(&mut out, "K", &rows(&gain.k), &["v_L", "v_R"], &["x", "y", "θ"]);
        outln!(
            out,
            "\nu = K (x_des − x), i.e. u = −K e with e = x − x_des: python-control's sign convention"
        );
    }
    Ok(out)
}

/// `--track-width`, or the `--vehicle`'s, or the configuration's (`config_width_m`).
fn track_width(args: &GainArgs, config_width_m: f64) -> Result<f64, Failure> {
    if args.vehicle.is_some() && (args.config.is_some() || args.track_width.is_some()) {
        return Err(crate::failure::usage_error(
            "--vehicle chooses the default track width: give it without --track-width or --config",
        ));
    }
    let default_width = match args.vehicle.as_deref() {
        Some("jackal") => lqri_node::J100_TRACK_WIDTH_M,
        Some("husky") => lqri_sim::vehicle::VehicleParams::preset("husky").data()?.track_width_m,
        _ => config_width_m,
    };
    Ok(args.track_width.unwrap_or(default_width))
}

fn print_matrix(out: &mut String, name: &str, m: &[Vec<f64>], row_names: &[&str], col_names: &[&str]) {
    outln!(out, "\n{name}:");
    let header: String = col_names.iter().map(|c| format!("{c:>16}")).collect();
    outln!(out, "{:>5}{header}", "");
    for (row, label) in m.iter().zip(row_names) {
        let cells: String = row.iter().map(|v| format!("{:>16}", lqri_core::error::fixed(*v, 9))).collect();
        outln!(out, "{label:>5}{cells}");
    }
}
