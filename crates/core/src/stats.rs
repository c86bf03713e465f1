//! Order statistics, in one place: the quantiles the terrain curves, the experiments' claims,
//! log analysis and the benchmark report all take.

/// Quantile `q` of `sorted` (ascending), by linear interpolation between the two nearest
/// ranks: numpy's default (`method = "linear"`, Hyndman and Fan's type 7). NaN when `sorted`
/// is empty or `q` is outside `[0, 1]`.
pub fn quantile_sorted(sorted: &[f64], q: f64) -> f64 {
    if sorted.is_empty() || !(0.0..=1.0).contains(&q) {
        return f64::NAN;
    }
    let last = sorted.len() - 1;
    let x = q * last as f64;
    let i = (x.floor() as usize).min(last);
    let f = x - i as f64;
    match (sorted.get(i), sorted.get((i + 1).min(last))) {
        (Some(&lo), Some(&hi)) => lo + f * (hi - lo),
        _ => f64::NAN,
    }
}

/// Quantile `q` of `values` in any order (sorted in IEEE total order, so a NaN sorts last);
/// NaN when there are none or `q` is outside `[0, 1]`.
pub fn quantile(values: impl IntoIterator<Item = f64>, q: f64) -> f64 {
    let mut v: Vec<f64> = values.into_iter().collect();
    v.sort_by(f64::total_cmp);
    quantile_sorted(&v, q)
}

/// Median of `values` in any order (NaN when there are none).
pub fn median(values: impl IntoIterator<Item = f64>) -> f64 {
    quantile(values, 0.5)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numpy_reference_values() {
        // numpy.quantile(x, q) with the default linear method.
        assert_eq!(quantile([1.0, 2.0, 3.0, 4.0], 0.1), 1.3);
        assert_eq!(quantile([4.0, 1.0, 3.0, 2.0], 0.9), 3.7);
        assert_eq!(median([3.0, 1.0, 2.0]), 2.0);
        assert_eq!(median([1.0, 2.0, 3.0, 4.0]), 2.5);
        assert_eq!(quantile([5.0, -1.0, 2.0], 0.0), -1.0);
        assert_eq!(quantile([5.0, -1.0, 2.0], 1.0), 5.0);
        assert_eq!(median([7.0]), 7.0);
    }

    #[test]
    fn edge_cases_are_nan_not_a_panic() {
        assert!(median([]).is_nan());
        assert!(quantile([1.0, 2.0], -0.1).is_nan());
        assert!(quantile([1.0, 2.0], 1.1).is_nan());
        assert!(quantile([1.0, 2.0], f64::NAN).is_nan());
        assert!(quantile_sorted(&[], 0.5).is_nan());
    }
}
