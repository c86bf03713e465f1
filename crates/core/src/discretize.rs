//! Exact zero-order-hold discretisation (paper §3.2; SPEC §2), after scipy's
//! `cont2discrete(method="zoh")`:
//!
//! `exp([[A_c, B_c], [0, 0]]·Δt) = [[A_d, B_d], [0, I]]`.
//!
//! Written for a general `A_c`, not only the `A_c = 0` of eq. 3.

use nalgebra::{Const, DimMin, SMatrix};

use crate::error::DiscretizeError;

/// A discrete-time linear system `x[k+1] = A_d x[k] + B_d u[k]`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DiscreteSystem<const N: usize, const M: usize> {
    /// State matrix `A_d`.
    pub a: SMatrix<f64, N, N>,
    /// Input matrix `B_d`.
    pub b: SMatrix<f64, N, M>,
    /// Sampling period `Δt`, s.
    pub dt_s: f64,
}

/// Discretises `ẋ = A_c x + B_c u` with a zero-order hold of period `dt_s` (s).
///
/// `S` is the size of the block matrix and must equal `N + M` (checked at compile time);
/// Rust cannot yet name `N + M` as a type, so the caller spells it:
///
/// ```
/// use lqri_core::discretize::c2d_zoh;
/// use nalgebra::{Matrix2, Vector2};
/// // Double integrator: A_d = [[1, Δt], [0, 1]], B_d = [Δt²/2, Δt].
/// let a = Matrix2::new(0.0, 1.0, 0.0, 0.0);
/// let b = Vector2::new(0.0, 1.0);
/// let d = c2d_zoh::<2, 1, 3>(&a, &b, 0.1).unwrap();
/// assert!((d.b[0] - 0.005).abs() < 1e-15 && (d.a[(0, 1)] - 0.1).abs() < 1e-15);
/// ```
pub fn c2d_zoh<const N: usize, const M: usize, const S: usize>(
    a_c: &SMatrix<f64, N, N>,
    b_c: &SMatrix<f64, N, M>,
    dt_s: f64,
) -> Result<DiscreteSystem<N, M>, DiscretizeError>
where
    Const<S>: DimMin<Const<S>, Output = Const<S>>,
{
    const { assert!(S == N + M, "c2d_zoh: S must equal N + M") };
    if !(dt_s.is_finite() && dt_s > 0.0) {
        return Err(DiscretizeError::Period(dt_s));
    }
    if !a_c.iter().chain(b_c.iter()).all(|v| v.is_finite()) {
        return Err(DiscretizeError::NonFinite);
    }
    let mut block = SMatrix::<f64, S, S>::zeros();
    block.fixed_view_mut::<N, N>(0, 0).copy_from(&(a_c * dt_s));
    block.fixed_view_mut::<N, M>(0, N).copy_from(&(b_c * dt_s));
    let e = block.exp();
    if !e.iter().all(|v| v.is_finite()) {
        return Err(DiscretizeError::NonFinite);
    }
    Ok(DiscreteSystem {
        a: e.fixed_view::<N, N>(0, 0).into_owned(),
        b: e.fixed_view::<N, M>(0, N).into_owned(),
        dt_s,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::DiffDrive;
    use nalgebra::{Matrix1, Matrix2, Matrix3, Vector2};

    /// Within `tol` relative to `1 + |b|`.
    #[track_caller]
    fn close(a: f64, b: f64, tol: f64) {
        lqri_testing::assert_close!(a, b, tol * (1.0 + b.abs()));
    }

    #[test]
    fn spec_reference_bd_at_theta_0_3() {
        // SPEC §2, from scipy.signal.cont2discrete(method="zoh"), θ0 = 0.3, w = 0.4, Δt = 0.01.
        let m = DiffDrive::new(0.4).unwrap();
        let (a, b) = m.frozen_heading(0.3);
        let d = c2d_zoh::<3, 2, 5>(&a, &b, 0.01).unwrap();
        assert_eq!(d.a, Matrix3::identity());
        let c = 0.005 * 0.3f64.cos();
        let s = 0.005 * 0.3f64.sin();
        let expected = [[c, c], [s, s], [-0.025, 0.025]];
        for (i, row) in expected.iter().enumerate() {
            for (j, &v) in row.iter().enumerate() {
                close(d.b[(i, j)], v, 1e-12);
            }
        }
        close(d.b[(0, 0)], 0.00477668, 1e-6);
        close(d.b[(1, 0)], 0.00147760, 1e-5);
    }

    #[test]
    fn first_order_lag_closed_form() {
        // ẋ = −a x + u: A_d = e^{−aΔt}, B_d = (1 − e^{−aΔt}) / a.
        let (a, dt) = (3.0, 0.2);
        let d = c2d_zoh::<1, 1, 2>(&Matrix1::new(-a), &Matrix1::new(1.0), dt).unwrap();
        close(d.a[0], (-a * dt).exp(), 1e-14);
        close(d.b[0], (1.0 - (-a * dt).exp()) / a, 1e-14);
    }

    #[test]
    fn harmonic_oscillator_closed_form() {
        // ẍ = −ω² x + u: A_d is a rotation-like matrix, B_d = [(1−cos ωΔt)/ω², sin(ωΔt)/ω].
        let (w, dt) = (2.5_f64, 0.3_f64);
        let a = Matrix2::new(0.0, 1.0, -w * w, 0.0);
        let d = c2d_zoh::<2, 1, 3>(&a, &Vector2::new(0.0, 1.0), dt).unwrap();
        let (s, c) = (w * dt).sin_cos();
        close(d.a[(0, 0)], c, 1e-13);
        close(d.a[(0, 1)], s / w, 1e-13);
        close(d.a[(1, 0)], -w * s, 1e-13);
        close(d.b[0], (1.0 - c) / (w * w), 1e-13);
        close(d.b[1], s / w, 1e-13);
    }

    #[test]
    fn jacobian_model_closed_form() {
        // A_c is nilpotent (A_c² = 0), so A_d = I + A_cΔt and B_d = B_cΔt + A_c B_c Δt²/2.
        let m = DiffDrive::new(0.4).unwrap();
        let (a, b) = m.jacobian(0.7, 1.3);
        let dt = 0.05;
        let d = c2d_zoh::<3, 2, 5>(&a, &b, dt).unwrap();
        let ad = Matrix3::identity() + a * dt;
        let bd = b * dt + a * b * (dt * dt / 2.0);
        assert!((d.a - ad).abs().max() < 1e-15);
        assert!((d.b - bd).abs().max() < 1e-15);
    }

    #[test]
    fn rejects_bad_period_and_values() {
        let a = Matrix1::new(0.0);
        let b = Matrix1::new(1.0);
        for dt in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            assert!(matches!(c2d_zoh::<1, 1, 2>(&a, &b, dt), Err(DiscretizeError::Period(_))));
        }
        assert_eq!(c2d_zoh::<1, 1, 2>(&Matrix1::new(f64::NAN), &b, 0.1), Err(DiscretizeError::NonFinite));
    }
}
