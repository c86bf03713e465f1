//! The rotated gain `K(0)·T(θ)ᵀ` against the full solve (eq. 3, ZOH, Riccati) at the same
//! heading, and which path a configuration takes.

use lqri_core::ControllerConfig;
use lqri_core::lqr::LqrWeights;
use lqri_core::model::DiffDrive;
use lqri_core::schedule::{GainPath, GainSchedule, LqrConfig, gain_for, rotated};
use nalgebra::{Matrix2, Matrix3};
use proptest::prelude::*;

/// The largest entry of `a − b` over the largest of `a`, for a relative bound.
fn relative_gap(a: &nalgebra::Matrix2x3<f64>, b: &nalgebra::Matrix2x3<f64>) -> f64 {
    (a - b).amax() / a.amax().max(1e-300)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 200, ..ProptestConfig::default() })]

    #[test]
    fn the_rotated_gain_is_the_solved_gain(
        theta in -7.0..7.0f64,
        q_xy in 0.01..100.0f64,
        q_theta in 0.0..100.0f64,
        r_diag in (0.01..10.0f64, 0.01..10.0f64),
        r_off in -0.9..0.9f64,
        w in 0.1..2.0f64,
        dt in 0.001..0.5f64,
        horizon in 1usize..300,
    ) {
        let off = r_off * (r_diag.0 * r_diag.1).sqrt();
        let weights = LqrWeights::new(
            Matrix3::from_diagonal(&[q_xy, q_xy, q_theta].into()),
            Matrix2::new(r_diag.0, off, off, r_diag.1),
        ).unwrap();
        let model = DiffDrive::new(w).unwrap();
        let k0 = gain_for(&model, &weights, horizon, dt, 0.0).unwrap();
        let solved = gain_for(&model, &weights, horizon, dt, theta).unwrap();
        let gap = relative_gap(&solved, &rotated(&k0, theta));
        prop_assert!(gap < 1e-12, "θ {theta}: {gap:e}\n{solved}\n{}", rotated(&k0, theta));
    }
}

#[test]
fn rotation_does_not_hold_for_unequal_weights() {
    // The oracle is not vacuous: x weighted 5, y 1, the rotated gain is wrong by tens of percent.
    let weights =
        LqrWeights::new(Matrix3::from_diagonal(&[5.0, 1.0, 0.5].into()), Matrix2::identity()).unwrap();
    let model = DiffDrive::new(0.4).unwrap();
    let k0 = gain_for(&model, &weights, 50, 0.01, 0.0).unwrap();
    let solved = gain_for(&model, &weights, 50, 0.01, 1.0).unwrap();
    assert!(relative_gap(&solved, &rotated(&k0, 1.0)) > 0.1);
}

#[test]
fn each_configuration_says_its_path() {
    assert_eq!(LqrConfig::default().gain_path(), GainPath::Rotated);
    assert_eq!(LqrConfig::paper().gain_path(), GainPath::Rotated);
    let mut c = LqrConfig::default();
    c.q[1][1] = 4.0;
    assert_eq!(c.gain_path(), GainPath::Resolved);
    let mut c = LqrConfig::default();
    c.q[0][2] = 0.1;
    c.q[2][0] = 0.1;
    assert_eq!(c.gain_path(), GainPath::Resolved);
}

#[test]
fn the_robot_default_solves_once_and_is_never_stale() {
    let model = DiffDrive::new(0.5634).unwrap();
    let mut s = GainSchedule::new(model, &LqrConfig::default()).unwrap();
    assert_eq!(s.path(), GainPath::Rotated);
    let weights = LqrConfig::default().weights("").unwrap();
    for (i, theta) in [0.0, 0.3, 1.7, -2.9, 3.1].into_iter().enumerate() {
        let g = s.gain_at(i as f64 * 0.01, theta).unwrap();
        assert_eq!(g.theta0_rad, theta, "the gain of this tick's heading");
        let solved = gain_for(&model, &weights, 50, 0.01, theta).unwrap();
        assert!(relative_gap(&solved, &g.k) < 1e-12);
    }
    assert_eq!((s.solves(), s.recomputations()), (1, 5));
}

#[test]
fn a_held_gain_is_held_on_either_path() {
    // The paper's 5 s: the gain of the heading at the last relinearisation, on both paths.
    let model = DiffDrive::new(0.4).unwrap();
    let mut anisotropic = LqrConfig::paper();
    anisotropic.q[1][1] = 4.0;
    for config in [LqrConfig::paper(), anisotropic] {
        let mut s = GainSchedule::new(model, &config).unwrap();
        let first = s.gain_at(0.0, 0.2).unwrap();
        assert_eq!(s.gain_at(4.9, 1.5).unwrap(), first);
        assert_eq!(s.gain_at(5.0, 1.5).unwrap().theta0_rad, 1.5);
        assert_eq!(s.recomputations(), 2);
        let solves = if config.gain_path() == GainPath::Rotated { 1 } else { 2 };
        assert_eq!(s.solves(), solves);
    }
}

#[test]
fn validation_of_the_rotated_path_still_refuses_a_gain_without_position() {
    let mut c = ControllerConfig::default();
    c.lqr.q = [[0.0; 3], [0.0; 3], [0.0, 0.0, 1.0]];
    assert_eq!(c.lqr.gain_path(), GainPath::Rotated);
    let e = c.validate().unwrap_err().to_string();
    assert!(e.contains("no term on position"), "{e}");
}
