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

/// How far above `r0` a speed's median may be on the way up to the oracle's speed: the
/// share's threshold (`experiments::metrics::EXCEED_FACTOR`). A ground whose median rises above
/// `r0` at a low speed, falls below it again and then rises (a resonance: Husky flooring's
/// `a_w` peaks at 0.25–0.3 m/s) has more than one speed where the median is `r0`.
pub const HUMP_FACTOR: f64 = 1.2;

/// The oracle's speed on the curve `points` (ascending speeds): the fastest speed at which the
/// median is `r0` (linear interpolation between the bracketing points) among those below the
/// first point beyond [`HUMP_FACTOR`]·`r0`, so reached from standstill with no median on the
/// way beyond that; the first speed when the curve is at or above `r0` there and does not rise
/// through `r0` again before that point; `None` when the curve ends below `r0` (the oracle may
/// then go flat out), or when a median before that point is not a number (a speed with no
/// window: a crossing there cannot be told). On a curve that rises through `r0` once, this is
/// where it first reaches `r0`.
pub fn oracle_speed(points: &[CurvePoint], r0: f64) -> Option<f64> {
    let end = points.iter().position(|p| p.r_median > HUMP_FACTOR * r0).map_or(points.len(), |k| k + 1);
    let points = points.get(..end)?;
    if points.iter().any(|p| p.r_median.is_nan()) || points.last().is_some_and(|p| p.r_median < r0) {
        return None;
    }
    let crossing = points.windows(2).rev().find_map(|w| match w {
        [a, b] if a.r_median < r0 && b.r_median >= r0 => {
            let f = (r0 - a.r_median) / (b.r_median - a.r_median);
            Some(a.speed_mps + f * (b.speed_mps - a.speed_mps))
        }
        _ => None,
    });
    crossing.or_else(|| points.first().map(|p| p.speed_mps))
}

/// [`oracle_speed`] of the curve at `speeds` (ascending), computed point by point and stopped
/// at the first point beyond [`HUMP_FACTOR`]·`r0`: the points past it are never read (on a
/// rising curve, all but one or two past the crossing). The same speed as the whole curve
/// gives, as each point is its own run.
pub fn oracle_speed_on(
    vehicle: &VehicleRef,
    surface: &SurfaceRef,
    speeds: &[f64],
    settings: &CurveSettings,
    r0: f64,
) -> Result<Option<f64>, SimError> {
    let mut points: Vec<CurvePoint> = Vec::with_capacity(speeds.len());
    for &v in speeds {
        let point = median_ratio(vehicle, surface, v, settings)?;
        points.push(point);
        if point.r_median > HUMP_FACTOR * r0 {
            break;
        }
    }
    Ok(oracle_speed(&points, r0))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn curve_of(medians: &[f64]) -> Vec<CurvePoint> {
        let point = |(i, &m): (usize, &f64)| CurvePoint {
            speed_mps: 0.1 * (i + 1) as f64,
            r_median: m,
            r_p10: m,
            r_p90: m,
            windows: 50,
        };
        medians.iter().enumerate().map(point).collect()
    }

    fn close(a: Option<f64>, b: f64) -> bool {
        a.is_some_and(|a| (a - b).abs() < 1e-12)
    }

    #[test]
    fn on_a_rising_curve_the_oracle_is_where_it_first_reaches_r0() {
        let c = curve_of(&[0.2, 0.4, 0.6, 0.8]);
        assert!(close(oracle_speed(&c, 0.5), 0.25));
        assert!(close(oracle_speed(&c, 0.1), 0.1), "already above at the first speed");
        assert_eq!(oracle_speed(&c, 0.9), None, "never reached: flat out");
        assert_eq!(oracle_speed(&[], 0.5), None);
    }

    #[test]
    fn a_hump_within_the_share_threshold_is_driven_through_and_one_beyond_it_is_not() {
        // Husky flooring's a_w (seed 24, 0.5 m/s²): up to 0.52 at 0.25–0.3 m/s, down to 0.48
        // at 0.45, and through 0.5 again near 0.57.
        let c = curve_of(&[0.3, 0.52, 0.48, 0.46, 0.54, 0.7]);
        assert!(close(oracle_speed(&c, 0.5), 0.45), "the fastest speed at r0");
        // A hump beyond 1.2·r0 ends the search: the oracle is where the curve first reaches r0.
        let c = curve_of(&[0.3, 0.7, 0.48, 0.46, 0.54, 0.7]);
        assert!(close(oracle_speed(&c, 0.5), 0.15));
        // Back below r0 to the end, the hump within the threshold: flat out.
        let c = curve_of(&[0.3, 0.55, 0.45, 0.4]);
        assert_eq!(oracle_speed(&c, 0.5), None);
        // At or above r0 from the first speed, up to a later crossing.
        let c = curve_of(&[0.55, 0.45, 0.58]);
        assert!(close(oracle_speed(&c, 0.5), 0.2 + 0.1 * 0.05 / 0.13));
        // Beyond 1.2·r0 at the first speed: that speed, whatever comes after.
        let c = curve_of(&[0.7, 0.45, 0.58]);
        assert!(close(oracle_speed(&c, 0.5), 0.1));
    }

    #[test]
    fn a_speed_with_no_median_gives_no_oracle_rather_than_a_wrong_one() {
        // It fell back to the first speed, 0.1 m/s.
        assert_eq!(oracle_speed(&curve_of(&[0.2, 0.3, f64::NAN]), 0.5), None);
        assert_eq!(oracle_speed(&curve_of(&[0.2, f64::NAN, 0.6]), 0.5), None);
        // Past the stop it is never read.
        assert!(close(oracle_speed(&curve_of(&[0.2, 0.8, f64::NAN]), 0.5), 0.1 + 0.1 * 0.3 / 0.6));
    }
}
