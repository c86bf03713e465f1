//! Median ratio against constant speed on one surface, and the oracle speed at which it
//! equals the set point.

use lqri_core::ratio::RatioMeter;
use lqri_core::stats::quantile_sorted;
use lqri_core::{ControllerConfig, Mode};

use crate::error::SimError;
use crate::run::{Driver, RunResult, run_with};
use crate::scenario::{Scenario, SurfaceRef, TerrainSegment, VehicleRef};

/// Median `r` at one constant speed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CurvePoint {
    /// The speed, m/s.
    pub speed_mps: f64,
    /// Median `r` over the windows once at speed.
    pub r_median: f64,
    /// 10th percentile of `r`: the window-to-window scatter at constant speed.
    pub r_p10: f64,
    /// 90th percentile of `r`.
    pub r_p90: f64,
    /// Windows behind the statistics.
    pub windows: usize,
}

/// Settings of a curve.
#[derive(Debug, Clone, PartialEq)]
pub struct CurveSettings {
    /// Simulated time per speed, s (the first windows, before the speed is reached, are dropped).
    pub duration_s: f64,
    /// Seed of the terrain and the IMU.
    pub seed: u64,
    /// Ratio settings (`fs_hz` is the vehicle's IMU rate).
    pub controller: ControllerConfig,
    /// Terrain length, m, beyond which it repeats (`None`: a fresh stretch for the whole run).
    pub profile_length_m: Option<f64>,
}

impl Default for CurveSettings {
    fn default() -> Self {
        Self { duration_s: 60.0, seed: 1, controller: ControllerConfig::default(), profile_length_m: None }
    }
}

/// Median `r` of `surface` on `vehicle` at `speed_mps`, driving straight.
pub fn median_ratio(
    vehicle: &VehicleRef,
    surface: &SurfaceRef,
    speed_mps: f64,
    settings: &CurveSettings,
) -> Result<CurvePoint, SimError> {
    let r = constant_speed_ratios(vehicle, surface, speed_mps, settings)?;
    Ok(CurvePoint {
        speed_mps,
        r_median: quantile_sorted(&r, 0.5),
        r_p10: quantile_sorted(&r, 0.1),
        r_p90: quantile_sorted(&r, 0.9),
        windows: r.len(),
    })
}

/// The ratios, sorted, of every window once at `speed_mps` on `surface`, driving straight for
/// `settings.duration_s`.
pub fn constant_speed_ratios(
    vehicle: &VehicleRef,
    surface: &SurfaceRef,
    speed_mps: f64,
    settings: &CurveSettings,
) -> Result<Vec<f64>, SimError> {
    let (run, settle_s) = constant_speed_run(vehicle, surface, speed_mps, settings)?;
    let mut r: Vec<f64> = run.windows.iter().filter(|w| w.t_s > settle_s + 1.0).map(|w| w.r).collect();
    r.sort_by(f64::total_cmp);
    Ok(r)
}

/// A straight run at `speed_mps` on `surface` for `settings.duration_s`, open loop, and the
/// time by which the wheels have spun up, s (windows ending before it are not at speed).
pub fn constant_speed_run(
    vehicle: &VehicleRef,
    surface: &SurfaceRef,
    speed_mps: f64,
    settings: &CurveSettings,
) -> Result<(RunResult, f64), SimError> {
    let mut controller = settings.controller.clone();
    controller.mode = Mode::OpenLoop;
    let scenario = Scenario {
        name: "curve".into(),
        seed: settings.seed,
        time_limit_s: settings.duration_s,
        after_arrival_s: 0.0,
        physics_hz: 1000.0,
        vehicle: vehicle.clone(),
        terrain: vec![TerrainSegment { from_m: 0.0, surface: surface.clone() }],
        controller,
    };
    let resolved = scenario.resolve_with_imu_rate()?;
    let meter = RatioMeter::new(&resolved.scenario.controller.ratio, &[1.0])?;
    let run = run_with(
        &resolved,
        Driver::Constant { speed_mps, meter: Box::new(meter), profile_length_m: settings.profile_length_m },
    )?;
    let settle_s = 1.0
        + speed_mps.abs() / resolved.vehicle.wheel_accel_limit_mps2
        + 5.0 * resolved.vehicle.wheel_time_constant_s;
    Ok((run, settle_s))
}

/// The curve at `speeds`.
pub fn curve(
    vehicle: &VehicleRef,
    surface: &SurfaceRef,
    speeds: &[f64],
    settings: &CurveSettings,
) -> Result<Vec<CurvePoint>, SimError> {
    speeds.iter().map(|&v| median_ratio(vehicle, surface, v, settings)).collect()
}

/// The speed at which the curve first reaches `r0`, by linear interpolation between the
/// bracketing points; `None` if it never does (the oracle may then go flat out).
pub fn oracle_speed(points: &[CurvePoint], r0: f64) -> Option<f64> {
    if points.first().is_some_and(|p| p.r_median >= r0) {
        return points.first().map(|p| p.speed_mps);
    }
    points.windows(2).find(|w| w[0].r_median < r0 && w[1].r_median >= r0).map(|w| {
        let f = (r0 - w[0].r_median) / (w[1].r_median - w[0].r_median);
        w[0].speed_mps + f * (w[1].speed_mps - w[0].speed_mps)
    })
}
