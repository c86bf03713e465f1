//! The oracle's speed made to meet its own definition: the constant speed whose windows'
//! median is the set point, on the run its share is counted over.

use lqri_sim::SimError;

use crate::metrics;

/// Steps [`refined`] takes at most, and the `ln r` within which it stops.
const REFINE_STEPS: usize = 3;
const REFINE_WITHIN: f64 = 0.005;

/// The oracle's speed made to meet its own definition on its own long run: the curve's points
/// are 0.05 m/s apart and read linearly between, and on the Jackal's concrete the median of
/// the long run at that speed was 2.9 % below `r0` (over seeds 2–41). From
/// the curve's speed `v`, each step moves `ln v` by `ln(r0/median)/2`, as for a ground of
/// slope 2 (on a ground of local slope `S` the error shrinks by `|1 − S/2|` a step, so any
/// slope under 4 converges), within ±10 % of `v` and under `v_lim`; the speed whose median is
/// nearest `r0` is kept, with its windows' ratios, on which the oracle's share is counted.
pub(crate) fn refined(
    v: f64,
    v_lim: f64,
    r0: f64,
    ratios_at: impl Fn(f64) -> Result<Vec<f64>, SimError>,
) -> Result<(f64, Vec<f64>), SimError> {
    let off = |ratios: &[f64]| (metrics::median(ratios.iter().copied()) / r0).ln();
    let mut best = (v, ratios_at(v)?);
    let mut at = best.clone();
    for _ in 0..REFINE_STEPS {
        let e = off(&at.1);
        if !e.is_finite() || e.abs() < REFINE_WITHIN {
            break;
        }
        let next = (at.0 * (-0.5 * e).exp()).clamp(0.9 * v, (1.1 * v).min(v_lim));
        at = (next, ratios_at(next)?);
        if off(&at.1).abs() < off(&best.1).abs() {
            best = at.clone();
        }
    }
    Ok(best)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A ground whose every window at `v` gives `r0·(v/0.6)^slope`.
    fn ground(slope: f64) -> impl Fn(f64) -> Result<Vec<f64>, SimError> {
        move |v| Ok(vec![0.1 * (v / 0.6_f64).powf(slope); 9])
    }

    #[test]
    fn from_the_curves_speed_it_reaches_the_speed_whose_median_is_r0() {
        // The step is that of slope 2: slopes 1 (concrete's) to 2.5 within 1 % in three steps;
        // 3.5 (the error × 0.75 a step) nearer than it started.
        let off = |ratios: &[f64]| (metrics::median(ratios.iter().copied()) / 0.1).ln();
        for slope in [1.0, 1.8, 2.5] {
            let (v, ratios) = refined(0.58, 2.0, 0.1, ground(slope)).unwrap();
            assert!(off(&ratios).abs() < 0.01 && (v / 0.6 - 1.0).abs() < 0.01, "slope {slope}: {v} m/s");
        }
        let (_, ratios) = refined(0.58, 2.0, 0.1, ground(3.5)).unwrap();
        assert!(off(&ratios).abs() < 0.5 * (3.5 * (0.58_f64 / 0.6).ln()).abs());
        // Within ±10 % of the curve's speed, and under the top speed.
        assert!((refined(0.4, 2.0, 0.1, ground(1.0)).unwrap().0 - 0.44).abs() < 1e-12);
        assert!(refined(0.58, 0.59, 0.1, ground(1.0)).unwrap().0 <= 0.59);
        // Already there: one run, no step.
        assert_eq!(refined(0.6, 2.0, 0.1, ground(1.0)).unwrap().0, 0.6);
    }
}
