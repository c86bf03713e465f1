//! Discrete-time LQR (paper §3.2, eq. 4; SPEC §3).
//!
//! [`finite_horizon_lqr`] is the paper's gain: the Riccati recursion run `horizon` times from
//! `P = Q`, then `K = (R + BᵀPB)⁻¹BᵀPA` from the final `P`. [`dlqr`] is the infinite-horizon
//! gain of python-control's `dlqr`; for the frozen-heading model of eq. 3 it has no stabilising
//! solution and says so ([`LqrError::NotStabilisable`]).

use nalgebra::{Complex, Const, DefaultAllocator, DimDiff, DimSub, SMatrix, U1, allocator::Allocator};

use crate::discretize::DiscreteSystem;
use crate::error::LqrError;

/// Tolerance for symmetry and semi-definiteness, relative to the matrix's largest entry.
const STRUCTURE_TOL: f64 = 1e-12;

/// Validated LQR weights: `Q` symmetric positive semi-definite, `R` symmetric positive definite.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LqrWeights<const N: usize, const M: usize> {
    q: SMatrix<f64, N, N>,
    r: SMatrix<f64, M, M>,
}

impl<const N: usize, const M: usize> LqrWeights<N, M> {
    /// Checks `Q ⪰ 0` and `R ≻ 0`, both symmetric and finite.
    pub fn new(q: SMatrix<f64, N, N>, r: SMatrix<f64, M, M>) -> Result<Self, LqrError>
    where
        Const<N>: DimSub<U1>,
        Const<M>: DimSub<U1>,
        DefaultAllocator: Allocator<DimDiff<Const<N>, U1>> + Allocator<DimDiff<Const<M>, U1>>,
    {
        check_symmetric(&q, "Q")?;
        check_symmetric(&r, "R")?;
        let q_min = q.symmetric_eigenvalues().min();
        if q_min < -STRUCTURE_TOL * scale(&q) {
            return Err(LqrError::QNotPositiveSemiDefinite { min_eigenvalue: q_min });
        }
        let r_min = r.symmetric_eigenvalues().min();
        if r_min <= STRUCTURE_TOL * scale(&r) {
            return Err(LqrError::RNotPositiveDefinite { min_eigenvalue: r_min });
        }
        Ok(Self { q, r })
    }

    /// State weight `Q`.
    pub fn q(&self) -> &SMatrix<f64, N, N> {
        &self.q
    }

    /// Input weight `R`.
    pub fn r(&self) -> &SMatrix<f64, M, M> {
        &self.r
    }
}

/// An LQR solution: the feedback `u = −K x` (here applied as `u = K(x_des − x)`) and the
/// cost-to-go matrix `P` it was computed from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LqrGain<const N: usize, const M: usize> {
    /// Feedback gain `K`, M×N (rows: inputs; columns: states).
    pub k: SMatrix<f64, M, N>,
    /// Cost-to-go `P`, N×N, symmetric positive semi-definite.
    pub p: SMatrix<f64, N, N>,
}

/// The paper's finite-horizon gain: `horizon` Riccati steps from `P = Q`
/// (`K_k = (R + BᵀPB)⁻¹BᵀPA`, `P ← Q + AᵀPA − AᵀPB·K_k`), then `K` from the final `P`.
///
/// Allocation-free; about 50 small fixed-size solves for the default horizon.
pub fn finite_horizon_lqr<const N: usize, const M: usize>(
    sys: &DiscreteSystem<N, M>,
    weights: &LqrWeights<N, M>,
    horizon: usize,
) -> Result<LqrGain<N, M>, LqrError> {
    if horizon == 0 {
        return Err(LqrError::ZeroHorizon);
    }
    let mut p = weights.q;
    for step in 0..horizon {
        let k = gain_from(sys, weights, &p, step)?;
        p = riccati_step(sys, weights, &p, &k);
    }
    let k = gain_from(sys, weights, &p, horizon)?;
    Ok(LqrGain { k, p })
}

/// Options of the infinite-horizon [`dlqr`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DlqrOptions {
    /// Most Riccati steps before giving up.
    pub max_iterations: usize,
    /// Convergence when `max |P_{k+1} − P_k| ≤ tolerance · (1 + max |P_k|)`.
    pub tolerance: f64,
}

impl Default for DlqrOptions {
    fn default() -> Self {
        Self { max_iterations: 100_000, tolerance: 1e-13 }
    }
}

/// The infinite-horizon (DARE) gain, like python-control's `dlqr`, by Riccati iteration.
///
/// First checks that `(A, B)` is stabilisable (Popov–Belevitch–Hautus test on every eigenvalue
/// with `|λ| ≥ 1`); for the frozen-heading model of eq. 3 it is not (SPEC §3) and this returns
/// [`LqrError::NotStabilisable`]. After convergence the closed loop `A − BK` must be stable.
pub fn dlqr<const N: usize, const M: usize>(
    sys: &DiscreteSystem<N, M>,
    weights: &LqrWeights<N, M>,
    options: DlqrOptions,
) -> Result<LqrGain<N, M>, LqrError>
where
    Const<N>: DimSub<U1>,
    DefaultAllocator: Allocator<DimDiff<Const<N>, U1>> + Allocator<Const<N>, DimDiff<Const<N>, U1>>,
{
    check_stabilisable(sys)?;
    let mut p = weights.q;
    for step in 0..options.max_iterations {
        let k = gain_from(sys, weights, &p, step)?;
        let next = riccati_step(sys, weights, &p, &k);
        let change = (next - p).abs().max();
        let converged = change <= options.tolerance * (1.0 + p.abs().max());
        p = next;
        if converged {
            let k = gain_from(sys, weights, &p, step + 1)?;
            let radius = spectral_radius(&(sys.a - sys.b * k));
            if radius >= 1.0 {
                return Err(LqrError::NotStabilising { spectral_radius: radius });
            }
            return Ok(LqrGain { k, p });
        }
    }
    Err(LqrError::NoConvergence { iterations: options.max_iterations })
}

fn gain_from<const N: usize, const M: usize>(
    sys: &DiscreteSystem<N, M>,
    w: &LqrWeights<N, M>,
    p: &SMatrix<f64, N, N>,
    step: usize,
) -> Result<SMatrix<f64, M, N>, LqrError> {
    let bt_p = sys.b.transpose() * p;
    let s = w.r + bt_p * sys.b;
    let chol = s.cholesky().ok_or(LqrError::Breakdown { step })?;
    Ok(chol.solve(&(bt_p * sys.a)))
}

fn riccati_step<const N: usize, const M: usize>(
    sys: &DiscreteSystem<N, M>,
    w: &LqrWeights<N, M>,
    p: &SMatrix<f64, N, N>,
    k: &SMatrix<f64, M, N>,
) -> SMatrix<f64, N, N> {
    let at_p = sys.a.transpose() * p;
    let next = w.q + at_p * sys.a - at_p * sys.b * k;
    // Rounding makes the update slightly asymmetric; P is symmetric by construction.
    (next + next.transpose()) * 0.5
}

fn check_symmetric<const D: usize>(m: &SMatrix<f64, D, D>, name: &'static str) -> Result<(), LqrError> {
    if !m.iter().all(|v| v.is_finite()) {
        return Err(LqrError::NonFinite { name });
    }
    let asymmetry = (m - m.transpose()).abs().max();
    if asymmetry > STRUCTURE_TOL * scale(m) {
        return Err(LqrError::NotSymmetric { name, asymmetry });
    }
    Ok(())
}

fn scale<const R: usize, const C: usize>(m: &SMatrix<f64, R, C>) -> f64 {
    m.abs().max().max(f64::MIN_POSITIVE)
}

fn spectral_radius<const N: usize>(m: &SMatrix<f64, N, N>) -> f64
where
    Const<N>: DimSub<U1>,
    DefaultAllocator: Allocator<DimDiff<Const<N>, U1>> + Allocator<Const<N>, DimDiff<Const<N>, U1>>,
{
    m.complex_eigenvalues().iter().map(|l| l.norm()).fold(0.0, f64::max)
}

/// PBH: `(A, B)` is stabilisable iff `rank [A − λI, B] = N` for every eigenvalue `|λ| ≥ 1`.
/// The rank is read off the Hermitian `(A − λI)(A − λI)ᴴ + BBᴴ`, whose smallest eigenvalue is
/// the square of the smallest singular value of `[A − λI, B]`.
fn check_stabilisable<const N: usize, const M: usize>(sys: &DiscreteSystem<N, M>) -> Result<(), LqrError>
where
    Const<N>: DimSub<U1>,
    DefaultAllocator: Allocator<DimDiff<Const<N>, U1>> + Allocator<Const<N>, DimDiff<Const<N>, U1>>,
{
    let a = sys.a.map(|v| Complex::new(v, 0.0));
    let b = sys.b.map(|v| Complex::new(v, 0.0));
    let bbh = b * b.adjoint();
    let size = 1.0 + sys.a.abs().max().powi(2) + sys.b.abs().max().powi(2);
    for lambda in sys.a.complex_eigenvalues().iter() {
        let modulus = lambda.norm();
        if modulus < 1.0 - 1e-9 {
            continue;
        }
        let shifted = a - SMatrix::<Complex<f64>, N, N>::identity() * *lambda;
        let gram = shifted * shifted.adjoint() + bbh;
        let smallest = gram.symmetric_eigenvalues().min();
        if smallest <= 1e-10 * size {
            return Err(LqrError::NotStabilisable {
                eigenvalue_re: lambda.re,
                eigenvalue_im: lambda.im,
                modulus,
            });
        }
    }
    Ok(())
}
