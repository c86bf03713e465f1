//! A surface's curve: the median `r` against constant speed, its scatter, and the oracle
//! speed at which the median equals the set point.

use lqri_core::stats::quantile_sorted;
use lqri_sim::SimError;
use lqri_sim::constant::{CurveSettings, constant_speed_run};
use lqri_sim::scenario::{SurfaceRef, VehicleRef};

/// Speeds of a curve: 0.05 m/s steps from 0.1 m/s to `v_max_mps`.
pub fn curve_speeds(v_max_mps: f64) -> Vec<f64> {
    (1..=(v_max_mps / 0.05).round() as usize).map(|i| i as f64 * 0.05).filter(|v| *v >= 0.1 - 1e-9).collect()
}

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
    points.windows(2).find_map(|w| match w {
        [a, b] if a.r_median < r0 && b.r_median >= r0 => {
            let f = (r0 - a.r_median) / (b.r_median - a.r_median);
            Some(a.speed_mps + f * (b.speed_mps - a.speed_mps))
        }
        _ => None,
    })
}

/// [`oracle_speed`] of the curve at `speeds` (ascending), computed point by point and stopped
/// at the first crossing: the points past it are never read, and on the benchmark's grounds
/// they were two thirds of the curve (13, 10 and 8 of 39 speeds used on concrete, grass and
/// mulch). The same speed as the whole curve gives, as each point is its own run.
pub fn oracle_speed_on(
    vehicle: &VehicleRef,
    surface: &SurfaceRef,
    speeds: &[f64],
    settings: &CurveSettings,
    r0: f64,
) -> Result<Option<f64>, SimError> {
    let mut points: Vec<CurvePoint> = Vec::with_capacity(speeds.len());
    for &v in speeds {
        points.push(median_ratio(vehicle, surface, v, settings)?);
        if let Some(speed) = oracle_speed(&points, r0) {
            return Ok(Some(speed));
        }
    }
    Ok(None)
}
