//! `r = c·v^s`: the ratio against speed as a straight line in log–log, fitted by least squares
//! to windows `(v, r)`, with the scatter of its residuals. What `lqri tune` fits, and what the
//! scale-free regulator's slope is.

use serde::Serialize;

/// A fitted `ln r = ln c + s·ln v`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PowerLaw {
    /// `ln c` (`c` in units of ratio at 1 m/s).
    pub ln_c: f64,
    /// The slope `s = d ln r / d ln v`.
    pub slope: f64,
    /// Standard deviation of the residuals in `ln r`: a window's `r` is within a factor
    /// `exp(±scatter)` of the line about two times in three.
    pub scatter_ln: f64,
    /// Windows behind the fit.
    pub windows: usize,
    /// Lowest and highest speed among them, m/s: the fit says nothing outside.
    pub speed_range_mps: (f64, f64),
}

/// A slope shared by groups, as [`PowerLaw::common_slope`] fits it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct CommonSlope {
    /// `d ln r / d ln v`.
    pub slope: f64,
    /// Its standard error from the residuals (NaN with no degree of freedom left). Windows
    /// in a row share the ground under them, so they are not independent: a lower bound on
    /// how far off the slope may be.
    pub std_error: f64,
    /// The widest ratio of speeds, fastest over slowest, within one group: the span the slope
    /// is measured over.
    pub span: f64,
}

impl PowerLaw {
    /// The fit to `windows` of `(speed m/s, r)`; those with a speed or `r` that is not finite
    /// and above 0 are left out. `None` with fewer than three windows or a single speed.
    pub fn fit(windows: &[(f64, f64)]) -> Option<Self> {
        let points = log_points(windows);
        let n = points.len();
        if n < 3 {
            return None;
        }
        let mean = |f: fn(&(f64, f64)) -> f64| points.iter().map(f).sum::<f64>() / n as f64;
        let (mx, my) = (mean(|p| p.0), mean(|p| p.1));
        let sxx: f64 = points.iter().map(|(x, _)| (x - mx).powi(2)).sum();
        let sxy: f64 = points.iter().map(|(x, y)| (x - mx) * (y - my)).sum();
        // A spread of speeds under 1 % leaves the slope undetermined.
        if sxx < n as f64 * 1e-4 {
            return None;
        }
        let slope = sxy / sxx;
        let ln_c = my - slope * mx;
        let residual: f64 = points.iter().map(|(x, y)| (y - ln_c - slope * x).powi(2)).sum();
        let scatter_ln = (residual / (n.saturating_sub(2).max(1)) as f64).sqrt();
        Some(Self { ln_c, slope, scatter_ln, windows: n, speed_range_mps: speed_range(windows) })
    }

    /// The fit with its slope fixed at `slope` (from other logs): only the level `ln c`, the
    /// mean of `ln r − s·ln v`, is fitted. `None` without a window to fit.
    pub fn with_slope(windows: &[(f64, f64)], slope: f64) -> Option<Self> {
        let points = log_points(windows);
        let n = points.len();
        if n == 0 {
            return None;
        }
        let ln_c = points.iter().map(|(x, y)| y - slope * x).sum::<f64>() / n as f64;
        let residual: f64 = points.iter().map(|(x, y)| (y - ln_c - slope * x).powi(2)).sum();
        let scatter_ln = (residual / (n.saturating_sub(1).max(1)) as f64).sqrt();
        Some(Self { ln_c, slope, scatter_ln, windows: n, speed_range_mps: speed_range(windows) })
    }

    /// The slope common to several groups of windows, each with a level of its own (least
    /// squares on the deviations from each group's means), with its standard error and the
    /// span of speeds it rests on; `None` if no group spans speeds.
    pub fn common_slope(groups: &[&[(f64, f64)]]) -> Option<CommonSlope> {
        let (mut sxx, mut sxy, mut n, mut levels, mut widest) = (0.0, 0.0, 0usize, 0usize, 0.0f64);
        let centred: Vec<Vec<(f64, f64)>> = groups.iter().map(|w| centred(&log_points(w))).collect();
        for points in centred.iter().filter(|p| !p.is_empty()) {
            sxx += points.iter().map(|(x, _)| x * x).sum::<f64>();
            sxy += points.iter().map(|(x, y)| x * y).sum::<f64>();
            n += points.len();
            levels += 1;
            let (lo, hi) = points
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| (lo.min(p.0), hi.max(p.0)));
            widest = widest.max(hi - lo);
        }
        if n == 0 || sxx < n as f64 * 1e-4 {
            return None;
        }
        let slope = sxy / sxx;
        let residual: f64 = centred.iter().flatten().map(|(x, y)| (y - slope * x).powi(2)).sum();
        // One degree of freedom per group's level and one for the slope.
        let dof = n.saturating_sub(levels + 1);
        let std_error = if dof > 0 { (residual / dof as f64 / sxx).sqrt() } else { f64::NAN };
        Some(CommonSlope { slope, std_error, span: widest.exp() })
    }

    /// The fitted median `r` at `speed_mps`.
    pub fn ratio_at(&self, speed_mps: f64) -> f64 {
        (self.ln_c + self.slope * speed_mps.ln()).exp()
    }

    /// The speed at which the fitted `r` is `r0`, m/s (`None` for a slope that is not above 0).
    pub fn speed_at(&self, r0: f64) -> Option<f64> {
        (self.slope > 0.0).then(|| ((r0.ln() - self.ln_c) / self.slope).exp())
    }
}

/// `points` less their means.
fn centred(points: &[(f64, f64)]) -> Vec<(f64, f64)> {
    let m = points.len().max(1) as f64;
    let (mx, my) = (points.iter().map(|p| p.0).sum::<f64>() / m, points.iter().map(|p| p.1).sum::<f64>() / m);
    points.iter().map(|(x, y)| (x - mx, y - my)).collect()
}

/// `(ln v, ln r)` of the windows with a finite speed and ratio above 0.
fn log_points(windows: &[(f64, f64)]) -> Vec<(f64, f64)> {
    windows
        .iter()
        .filter(|(v, r)| v.is_finite() && *v > 0.0 && r.is_finite() && *r > 0.0)
        .map(|(v, r)| (v.ln(), r.ln()))
        .collect()
}

fn speed_range(windows: &[(f64, f64)]) -> (f64, f64) {
    let speeds = windows.iter().map(|w| w.0).filter(|v| v.is_finite() && *v > 0.0);
    speeds.fold((f64::INFINITY, 0.0f64), |(lo, hi), v| (lo.min(v), hi.max(v)))
}

#[cfg(test)]
mod tests {
    use super::*;
    use lqri_testing::assert_close;

    #[test]
    fn an_exact_power_law_is_found_again() {
        let w: Vec<(f64, f64)> =
            [0.2, 0.3, 0.5, 0.8, 1.1].iter().map(|&v: &f64| (v, 0.02 * v.powf(2.5))).collect();
        let p = PowerLaw::fit(&w).unwrap();
        assert_close!(p.slope, 2.5, 1e-12);
        assert_close!(p.ln_c, 0.02f64.ln(), 1e-12);
        assert!(p.scatter_ln < 1e-12);
        assert_close!(p.ratio_at(0.5), 0.02 * 0.5f64.powf(2.5), 1e-15);
        assert_close!(p.speed_at(p.ratio_at(0.7)).unwrap(), 0.7, 1e-12);
        assert_eq!(p.speed_range_mps, (0.2, 1.1));
    }

    #[test]
    fn scatter_is_the_residuals_standard_deviation() {
        // Residuals ±0.1 in ln r alternating over 4 points at 2 speeds: sum of squares 0.04,
        // over n − 2 = 2 degrees of freedom.
        let e = 0.1f64.exp();
        let w = [(0.5, 0.01 * e), (0.5, 0.01 / e), (1.0, 0.04 * e), (1.0, 0.04 / e)];
        let p = PowerLaw::fit(&w).unwrap();
        assert_close!(p.slope, 2.0, 1e-12);
        assert_close!(p.scatter_ln, (0.04f64 / 2.0).sqrt(), 1e-12);
    }

    #[test]
    fn groups_share_a_slope_and_keep_their_levels() {
        let a: Vec<(f64, f64)> = [0.3, 0.6].iter().map(|&v: &f64| (v, 0.01 * v.powf(3.0))).collect();
        let b: Vec<(f64, f64)> = [0.4, 0.9].iter().map(|&v: &f64| (v, 0.2 * v.powf(3.0))).collect();
        let one_speed = [(0.5, 0.05)];
        let common = PowerLaw::common_slope(&[&a, &b, &one_speed]).unwrap();
        let s = common.slope;
        assert_close!(s, 3.0, 1e-12);
        // Exact data: no error; the widest span is b's, 0.9 / 0.4.
        assert!(common.std_error.abs() < 1e-12);
        assert_close!(common.span, 0.9 / 0.4, 1e-12);
        let p = PowerLaw::with_slope(&one_speed, s).unwrap();
        assert_close!(p.ratio_at(0.5), 0.05, 1e-15);
        assert!(PowerLaw::common_slope(&[&one_speed]).is_none());
    }

    #[test]
    fn the_common_slopes_error_is_ordinary_least_squares_with_a_level_per_group() {
        // Slow, obvious oracle: the design matrix [ln v, one-hot group] solved by normal
        // equations, and the slope's error sqrt(σ² · (XᵀX)⁻¹[0][0]).
        let a = [(0.3, 0.011), (0.45, 0.02), (0.6, 0.05), (0.6, 0.04)];
        let b = [(0.5, 0.3), (0.7, 0.5), (0.9, 1.1)];
        let c = PowerLaw::common_slope(&[&a, &b]).unwrap();
        let rows: Vec<[f64; 4]> = a
            .iter()
            .map(|(v, r)| [v.ln(), 1.0, 0.0, r.ln()])
            .chain(b.iter().map(|(v, r)| [v.ln(), 0.0, 1.0, r.ln()]))
            .collect();
        let x = nalgebra::DMatrix::from_fn(rows.len(), 3, |i, j| rows[i][j]);
        let y = nalgebra::DVector::from_fn(rows.len(), |i, _| rows[i][3]);
        let inv = (x.transpose() * &x).try_inverse().unwrap();
        let beta = &inv * x.transpose() * &y;
        let sigma2 = (&y - &x * &beta).norm_squared() / (rows.len() - 3) as f64;
        assert_close!(c.slope, beta[0], 1e-12);
        assert_close!(c.std_error, (sigma2 * inv[(0, 0)]).sqrt(), 1e-12);
        assert_close!(c.span, 2.0, 1e-12);
    }

    #[test]
    fn too_little_or_one_speed_gives_no_fit() {
        assert!(PowerLaw::fit(&[(0.5, 0.1), (1.0, 0.2)]).is_none());
        assert!(PowerLaw::fit(&[(0.5, 0.1), (0.5, 0.2), (0.5, 0.3)]).is_none());
        assert!(PowerLaw::fit(&[(0.5, 0.0), (1.0, f64::NAN), (0.0, 0.1), (2.0, 0.3)]).is_none());
    }
}
