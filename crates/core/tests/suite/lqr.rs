//! The LQR against SPEC §3's reference values and a plain dense oracle.
// A test file: clippy.toml lets tests unwrap and index, and this marks its helpers as tests
// too (clippy counts only `#[test]` functions and `cfg(test)` items: rust-clippy#13981).
#![cfg(test)]

use lqri_core::discretize::{DiscreteSystem, c2d_zoh};
use lqri_core::error::LqrError;
use lqri_core::lqr::{DlqrOptions, LqrWeights, dlqr, finite_horizon_lqr};
use lqri_core::model::DiffDrive;
use lqri_testing::assert_close;
use nalgebra::{DMatrix, Matrix2, Matrix3, Matrix3x2};
use proptest::prelude::*;

fn paper_weights() -> LqrWeights<3, 2> {
    LqrWeights::new(Matrix3::from_diagonal(&[5.0, 5.0, 0.5].into()), Matrix2::identity()).unwrap()
}

fn paper_system(theta0: f64) -> DiscreteSystem<3, 2> {
    let (a, b) = DiffDrive::new(0.4).unwrap().frozen_heading(theta0);
    c2d_zoh::<3, 2, 5>(&a, &b, 0.01).unwrap()
}

/// The recursion written out with dynamic matrices and an explicit inverse: slow and obvious.
fn oracle(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
    n: usize,
) -> (DMatrix<f64>, DMatrix<f64>) {
    let mut p = q.clone();
    let gain = |p: &DMatrix<f64>| {
        let s = r + b.transpose() * p * b;
        s.try_inverse().expect("R + BᵀPB invertible") * b.transpose() * p * a
    };
    for _ in 0..n {
        let k = gain(&p);
        p = q + a.transpose() * &p * a - a.transpose() * &p * b * &k;
    }
    (gain(&p), p)
}

#[test]
fn spec_reference_gains() {
    // SPEC §3: rows v_L, v_R; columns x, y, θ.
    let cases = [
        (0.0, [[1.049969108, 0.0, -0.423014311], [1.049969108, 0.0, 0.423014311]]),
        (0.3, [[1.003073801, 0.310287088, -0.423014311], [1.003073801, 0.310287088, 0.423014311]]),
        (-2.0, [[-0.436941323, -0.954734208, -0.423014311], [-0.436941323, -0.954734208, 0.423014311]]),
    ];
    for (theta, want) in cases {
        let g = finite_horizon_lqr(&paper_system(theta), &paper_weights(), 50).unwrap();
        for (i, row) in want.iter().enumerate() {
            for (j, &w) in row.iter().enumerate() {
                // The reference is printed to 9 decimals.
                assert_close!(g.k[(i, j)], w, 1e-9, "θ0={theta} K[{i}][{j}] = {} vs {w}", g.k[(i, j)]);
            }
        }
    }
}

#[test]
fn dare_detects_frozen_heading_model() {
    // SPEC §3: the lateral mode (eigenvalue 1) is uncontrollable with the heading frozen.
    let err = dlqr(&paper_system(0.3), &paper_weights(), DlqrOptions::default()).unwrap_err();
    match err {
        LqrError::NotStabilisable { modulus, .. } => assert_close!(modulus, 1.0, 1e-9),
        other => panic!("expected NotStabilisable, got {other:?}"),
    }
}

#[test]
fn dare_solves_a_stabilisable_system() {
    // Double integrator with Δt = 0.1; the Riccati fixed point must satisfy the DARE.
    let a = nalgebra::Matrix2::new(0.0, 1.0, 0.0, 0.0);
    let b = nalgebra::Vector2::new(0.0, 1.0);
    let sys = c2d_zoh::<2, 1, 3>(&a, &b, 0.1).unwrap();
    let w = LqrWeights::new(nalgebra::Matrix2::identity(), nalgebra::Matrix1::new(1.0)).unwrap();
    let g = dlqr(&sys, &w, DlqrOptions::default()).unwrap();
    let (ad, bd, p) = (sys.a, sys.b, g.p);
    let s = w.r() + bd.transpose() * p * bd;
    let residual = ad.transpose() * p * ad
        - p
        - ad.transpose() * p * bd * s.try_inverse().unwrap() * bd.transpose() * p * ad
        + w.q();
    assert!(residual.abs().max() < 1e-9, "DARE residual {residual}");
    // python-control 0.10.2: control.dlqr(Ad, Bd, eye(2), eye(1)) with Ad, Bd from
    // scipy.signal.cont2discrete(method="zoh").
    let k_want = [0.9170745631140932, 1.6355961850466294];
    let p_want = [[17.83493132218894, 10.012492197250374], [10.012492197250374, 17.856586460328806]];
    for j in 0..2 {
        assert_close!(g.k[j], k_want[j], 1e-9, "K[{j}] = {}", g.k[j]);
        for (i, row) in p_want.iter().enumerate() {
            assert!((g.p[(i, j)] - row[j]).abs() < 1e-9 * row[j], "P[{i}][{j}]");
        }
    }
}

#[test]
fn weights_are_validated() {
    let r = Matrix2::identity();
    let asym = Matrix3::new(1.0, 0.5, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0);
    assert!(matches!(LqrWeights::new(asym, r), Err(LqrError::NotSymmetric { name: "Q", .. })));
    let indefinite = Matrix3::from_diagonal(&[1.0, -0.1, 1.0].into());
    assert!(matches!(LqrWeights::new(indefinite, r), Err(LqrError::QNotPositiveSemiDefinite { .. })));
    let q = Matrix3::identity();
    assert!(matches!(
        LqrWeights::new(q, Matrix2::from_diagonal(&[1.0, 0.0].into())),
        Err(LqrError::RNotPositiveDefinite { .. })
    ));
    assert!(matches!(LqrWeights::new(q * f64::NAN, r), Err(LqrError::NonFinite { name: "Q" })));
    // Q may be singular (semi-definite).
    assert!(LqrWeights::new(Matrix3::from_diagonal(&[1.0, 0.0, 1.0].into()), r).is_ok());
    assert_eq!(finite_horizon_lqr(&paper_system(0.0), &paper_weights(), 0), Err(LqrError::ZeroHorizon));
}

fn entry() -> impl Strategy<Value = f64> {
    -2.0..2.0f64
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 200, rng_seed: proptest::test_runner::RngSeed::Fixed(0x1a_2b), ..ProptestConfig::default() })]

    /// Random (A, B), stabilisable or not: the fixed-size recursion equals the dense oracle.
    #[test]
    fn finite_horizon_matches_dense_oracle(
        a in proptest::array::uniform9(entry()),
        b in proptest::array::uniform6(entry()),
        qd in proptest::array::uniform3(0.0..10.0f64),
        rd in proptest::array::uniform2(0.1..10.0f64),
        horizon in 1usize..80,
        uncontrollable in any::<bool>(),
    ) {
        let a = Matrix3::from_row_slice(&a) * 0.6;
        let mut b = Matrix3x2::from_row_slice(&b);
        if uncontrollable {
            // Make the third state unreachable and marginally stable: not stabilisable.
            b.row_mut(2).fill(0.0);
            let mut a2 = a;
            a2.row_mut(2).fill(0.0);
            a2[(2, 2)] = 1.0;
            return check(a2, b, qd, rd, horizon);
        }
        check(a, b, qd, rd, horizon)?;
    }

    /// P is symmetric positive semi-definite for any admissible problem.
    #[test]
    fn p_is_symmetric_psd(theta in -4.0..4.0f64, w in 0.1..2.0f64, dt in 0.001..0.5f64, horizon in 1usize..200) {
        let (a, b) = DiffDrive::new(w).unwrap().frozen_heading(theta);
        let sys = c2d_zoh::<3, 2, 5>(&a, &b, dt).unwrap();
        let g = finite_horizon_lqr(&sys, &paper_weights(), horizon).unwrap();
        prop_assert!((g.p - g.p.transpose()).abs().max() <= 1e-12 * g.p.abs().max());
        let min_eig = g.p.symmetric_eigenvalues().min();
        prop_assert!(min_eig >= -1e-9 * g.p.abs().max(), "min eigenvalue {}", min_eig);
    }
}

fn check(
    a: Matrix3<f64>,
    b: Matrix3x2<f64>,
    qd: [f64; 3],
    rd: [f64; 2],
    horizon: usize,
) -> Result<(), TestCaseError> {
    let q = Matrix3::from_diagonal(&qd.into());
    let r = Matrix2::from_diagonal(&rd.into());
    let sys = DiscreteSystem { a, b, dt_s: 0.01 };
    let g = finite_horizon_lqr(&sys, &LqrWeights::new(q, r).unwrap(), horizon).unwrap();
    let d = |m: &[f64], rows, cols| DMatrix::from_column_slice(rows, cols, m);
    let (k, p) = oracle(
        &d(a.as_slice(), 3, 3),
        &d(b.as_slice(), 3, 2),
        &d(q.as_slice(), 3, 3),
        &d(r.as_slice(), 2, 2),
        horizon,
    );
    let tol = |m: &DMatrix<f64>| 1e-9 * (1.0 + m.abs().max());
    prop_assert!((g.k - &k).abs().max() <= tol(&k), "K {} vs {}", g.k, k);
    prop_assert!((g.p - &p).abs().max() <= tol(&p), "P {} vs {}", g.p, p);
    Ok(())
}
