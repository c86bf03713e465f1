//! The plant's median measure (`r`, or `a_w`) against speed: straight lines in log–log between
//! the recorded speeds' medians, and beyond the slowest and the fastest a line of a given slope
//! (the slope the recordings share, [`lqri_fit::power_law::PowerLaw::common_slope`]).

use lqri_core::Measure;

use crate::ground::RecordedGround;

/// `ln m` against `ln v`, piecewise linear, for the measure `m` the plant follows.
#[derive(Debug, Clone, PartialEq)]
pub struct MedianCurve {
    /// `(ln v, ln m)` of each recorded speed, slowest first.
    points: Vec<(f64, f64)>,
    /// `d ln m / d ln v` beyond the recorded speeds.
    slope_beyond: f64,
}

impl MedianCurve {
    /// The curve through `ground`'s recorded medians of `measure`, with `slope_beyond` outside
    /// them.
    pub fn of(ground: &RecordedGround, measure: Measure, slope_beyond: f64) -> Self {
        let points = ground
            .speeds
            .iter()
            .map(|s| (s.speed_mps, s.median(measure)))
            .filter(|&(v, m)| v > 0.0 && m > 0.0)
            .map(|(v, m)| (v.ln(), m.ln()))
            .collect();
        Self { points, slope_beyond }
    }

    /// The median measure at `speed_mps` (> 0), as its logarithm.
    pub fn ln_at(&self, speed_mps: f64) -> f64 {
        let x = speed_mps.ln();
        let (Some(&first), Some(&last)) = (self.points.first(), self.points.last()) else {
            return f64::NAN;
        };
        if x <= first.0 {
            return first.1 + self.slope_beyond * (x - first.0);
        }
        if x >= last.0 {
            return last.1 + self.slope_beyond * (x - last.0);
        }
        let upper = self.points.partition_point(|p| p.0 < x);
        let (Some(&a), Some(&b)) = (self.points.get(upper.saturating_sub(1)), self.points.get(upper)) else {
            return last.1;
        };
        if b.0 <= a.0 {
            return a.1;
        }
        a.1 + (b.1 - a.1) * (x - a.0) / (b.0 - a.0)
    }

    /// Whether `speed_mps` lies between two recorded speeds (else the curve extrapolates).
    pub fn inside(&self, speed_mps: f64) -> bool {
        let x = speed_mps.ln();
        matches!((self.points.first(), self.points.last()), (Some(a), Some(b)) if a.0 <= x && x <= b.0)
    }

    /// Its slope beyond the recorded speeds.
    pub fn slope_beyond(&self) -> f64 {
        self.slope_beyond
    }
}
