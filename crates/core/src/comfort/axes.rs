//! ISO 2631-1's total over three axes (§6.5, eq. 9): `a_v = √((k_x·a_wx)² + (k_y·a_wy)² +
//! (k_z·a_wz)²)`, Wd weighting the horizontal axes and Wk the vertical (Table 1: seat surface,
//! standing, and lying down on the vertical and horizontal axes alike), each axis's `a_w`
//! taken of the same window as [`AwMeter`] takes it. The multiplying factors are the
//! evaluation's: 1 on every axis for comfort on a seat surface (§8.2.3), 1.4 on the horizontal
//! ones for health (§7.2.3).

use serde::{Deserialize, Serialize};

use super::{AwMeter, WD};
use crate::error::ConfigError;

/// Which axes `a_w` is taken over.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum AwAxes {
    /// The vertical axis alone, weighted by Wk.
    #[default]
    Vertical,
    /// The vector sum over x, y (Wd) and z (Wk) with the multiplying factors.
    VectorSum,
}

impl AwAxes {
    /// Its name in a configuration: `vertical` or `vector-sum`.
    pub fn as_str(self) -> &'static str {
        match self {
            AwAxes::Vertical => "vertical",
            AwAxes::VectorSum => "vector-sum",
        }
    }
}

/// The largest multiplying factor accepted: ISO 2631-1's are 0.25–1.4 (§7.2.3, §8.2.3).
pub const MAX_AXIS_FACTOR: f64 = 2.0;
/// The smallest: below a tenth an axis is in effect left out of the total (a factor of 5e-324
/// was taken, and printed in 320 digits), which is what `aw_axes = "vertical"` is for.
pub const MIN_AXIS_FACTOR: f64 = 0.1;

/// The factors of comfort on a seat surface, and of a person lying down (ISO 2631-1 gives
/// these no factors of their own; 1 on each axis, as on a seat).
pub const COMFORT_FACTORS: [f64; 3] = [1.0, 1.0, 1.0];
/// The factors of health, seated (§7.2.3): 1.4 on x and y, 1 on z.
pub const HEALTH_FACTORS: [f64; 3] = [1.4, 1.4, 1.0];

/// `config` regulating the vector sum with `factors` over the IMU's x, y and z, each weighted
/// a third for `r` (measured beside it), as `lqri tune --vector-sum` writes it.
pub fn sum_over_axes(config: &mut crate::ControllerConfig, factors: [f64; 3]) {
    use crate::config::{Axis, SignalConfig};
    config.ratio.aw_axes = AwAxes::VectorSum;
    config.ratio.aw_factors = factors;
    config.imu.signals =
        [Axis::X, Axis::Y, Axis::Z].map(|axis| SignalConfig { axis, weight: 1.0 / 3.0 }).to_vec();
}

/// Reads `[k_x, k_y, k_z]` as exactly three numbers: a fixed-size array alone lets a TOML
/// reader drop a fourth unread (`[1.4, 1.4, 1, 9]` was taken as `[1.4, 1.4, 1]`).
pub fn three_factors<'de, D: serde::Deserializer<'de>>(d: D) -> Result<[f64; 3], D::Error> {
    let given = Vec::<f64>::deserialize(d)?;
    <[f64; 3]>::try_from(given.as_slice())
        .map_err(|_| serde::de::Error::invalid_length(given.len(), &"three factors [k_x, k_y, k_z]"))
}

/// Checks the factors `[k_x, k_y, k_z]`: each finite, from [`MIN_AXIS_FACTOR`] to
/// [`MAX_AXIS_FACTOR`]; the refusal says which.
pub fn validate_factors(factors: [f64; 3], field: &str) -> Result<(), ConfigError> {
    let fits = |k: f64| (MIN_AXIS_FACTOR..=MAX_AXIS_FACTOR).contains(&k);
    match factors.iter().zip(["k_x", "k_y", "k_z"]).find(|(k, _)| !fits(**k)) {
        Some((&bad, which)) => Err(ConfigError::new(
            field,
            bad,
            format!(
                "factors from {MIN_AXIS_FACTOR} to {MAX_AXIS_FACTOR} (ISO 2631-1's are 0.25-1.4); this is {which}"
            ),
        )),
        None => Ok(()),
    }
}

/// The horizontal axes' meters and the factors, for a window whose vertical `a_w` is taken
/// elsewhere (where the exposure is kept). Allocation free once made.
#[derive(Debug)]
pub struct VectorSum {
    x: AwMeter,
    y: AwMeter,
    factors: [f64; 3],
}

impl VectorSum {
    /// For windows of `window_samples` samples at `fs_hz`, with factors `[k_x, k_y, k_z]`.
    pub fn new(fs_hz: f64, window_samples: usize, factors: [f64; 3]) -> Result<Self, ConfigError> {
        validate_factors(factors, "aw_factors")?;
        Ok(Self {
            x: AwMeter::new(fs_hz, window_samples, WD)?,
            y: AwMeter::new(fs_hz, window_samples, WD)?,
            factors,
        })
    }

    /// `a_v` of one window, m/s², its vertical `a_w` already taken (`aw_z_mps2`) and its
    /// horizontal samples `x` and `y`; `None` where either cannot be measured.
    pub fn total(&mut self, x: &[f64], y: &[f64], aw_z_mps2: f64) -> Option<f64> {
        let [kx, ky, kz] = self.factors;
        let (ax, ay) = (self.x.measure(x)?, self.y.measure(y)?);
        Some(((kx * ax).powi(2) + (ky * ay).powi(2) + (kz * aw_z_mps2).powi(2)).sqrt())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::comfort::WK;

    fn sine(amplitude: f64, f_hz: f64, fs_hz: f64, n: usize) -> Vec<f64> {
        (0..n).map(|i| amplitude * (2.0 * std::f64::consts::PI * f_hz * i as f64 / fs_hz).sin()).collect()
    }

    #[test]
    fn the_total_of_three_sines_is_their_weighted_root_sum_of_squares() {
        let (fs, n) = (200.0, 200);
        let mut sum = VectorSum::new(fs, n, HEALTH_FACTORS).unwrap();
        let (x, y, z) = (sine(0.3, 2.0, fs, n), sine(0.5, 7.0, fs, n), sine(0.4, 6.0, fs, n));
        let mut vertical = AwMeter::new(fs, n, WK).unwrap();
        let aw_z = vertical.measure(&z).unwrap();
        let got = sum.total(&x, &y, aw_z).unwrap();
        let r = std::f64::consts::FRAC_1_SQRT_2;
        let want = ((1.4 * 0.3 * WD.magnitude(2.0) * r).powi(2)
            + (1.4 * 0.5 * WD.magnitude(7.0) * r).powi(2)
            + (0.4 * WK.magnitude(6.0) * r).powi(2))
        .sqrt();
        assert!((got - want).abs() < 1e-9 * want, "{got} against {want}");
        // Comfort's factors: the plain root sum of squares.
        let mut comfort = VectorSum::new(fs, n, COMFORT_FACTORS).unwrap();
        let plain = comfort.total(&x, &y, aw_z).unwrap();
        let want = ((0.3 * WD.magnitude(2.0) * r).powi(2)
            + (0.5 * WD.magnitude(7.0) * r).powi(2)
            + (0.4 * WK.magnitude(6.0) * r).powi(2))
        .sqrt();
        assert!((plain - want).abs() < 1e-9 * want);
    }

    #[test]
    fn bad_factors_and_samples_are_refused() {
        for bad in [[0.0, 1.0, 1.0], [1.0, f64::NAN, 1.0], [1.0, 1.0, 2.5]] {
            let e = VectorSum::new(100.0, 100, bad).unwrap_err();
            assert_eq!(e.field, "aw_factors");
        }
        let mut sum = VectorSum::new(100.0, 100, COMFORT_FACTORS).unwrap();
        let mut x = vec![0.0; 100];
        x[3] = f64::NAN;
        assert_eq!(sum.total(&x, &[0.0; 100], 0.1), None);
        assert_eq!(sum.total(&[0.0; 99], &[0.0; 100], 0.1), None);
    }
}
