//! The body's roll on its tyres: what the left and right tracks' difference does to it.
//!
//! The four tyres have one stiffness and damping each (half an axle's), at `±t/2` from the
//! centre line, so for small angles roll is apart from heave and pitch (the tracks' mean drives
//! those, [`crate::body`]):
//!
//! ```text
//! I_x ψ̈ = (k·t/2)(Δ − t·ψ) + (c·t/2)(Δ̇ − t·ψ̇),    Δ = mean over the axles of (u_left − u_right)
//! ```
//!
//! `ψ` is the left side up, `k`, `c` an axle's stiffness and damping, `t` the track. At rest on
//! a slope across the path `ψ = Δ/t`. The tyres' no-pull limit, which heave and pitch have, is
//! not applied to roll: a roll that would lift one side's wheels is beyond this model.

use nalgebra::{SMatrix, SVector};

use lqri_core::discretize::c2d_zoh;

use crate::error::SimError;
use crate::vehicle::VehicleParams;

/// Roll state `[ψ, ψ̇]` (rad, rad/s).
pub type RollState = SVector<f64, 2>;
/// Roll input `[Δ, Δ̇]` (m, m/s): the tracks' height difference, left less right.
pub type RollInput = SVector<f64, 2>;

/// The roll model, discretised exactly with a zero-order hold.
#[derive(Debug, Clone, PartialEq)]
pub struct RollModel {
    a_c: SMatrix<f64, 2, 2>,
    b_c: SMatrix<f64, 2, 2>,
    a_d: SMatrix<f64, 2, 2>,
    b_d: SMatrix<f64, 2, 2>,
}

impl RollModel {
    /// The roll of `v`, stepped every `dt_s` (inputs held at the step's mean); `None` for a
    /// vehicle with no roll inertia given (its body does not roll).
    pub fn new(v: &VehicleParams, dt_s: f64) -> Result<Option<Self>, SimError> {
        if v.roll_inertia_kgm2 <= 0.0 {
            return Ok(None);
        }
        let (i, k, c, t) =
            (v.roll_inertia_kgm2, v.axle_stiffness_n_per_m, v.axle_damping_ns_per_m, v.track_width_m);
        #[rustfmt::skip]
        let a_c = SMatrix::<f64, 2, 2>::new(
            0.0, 1.0,
            -k * t * t / (2.0 * i), -c * t * t / (2.0 * i),
        );
        #[rustfmt::skip]
        let b_c = SMatrix::<f64, 2, 2>::new(
            0.0, 0.0,
            k * t / (2.0 * i), c * t / (2.0 * i),
        );
        let d = c2d_zoh::<2, 2, 4>(&a_c, &b_c, dt_s)
            .map_err(|e| SimError::field("vehicle", format!("a roll model that can be discretised ({e})")))?;
        Ok(Some(Self { a_c, b_c, a_d: d.a, b_d: d.b }))
    }

    /// The continuous model `(A_c, B_c)`, `ẋ = A_c x + B_c w`.
    pub fn continuous(&self) -> (&SMatrix<f64, 2, 2>, &SMatrix<f64, 2, 2>) {
        (&self.a_c, &self.b_c)
    }

    /// One step from inputs `w0` to `w1` (held at their mean); the new state and its roll
    /// acceleration `ψ̈` at the step's end, rad/s².
    pub fn step(&self, x: &RollState, w0: &RollInput, w1: &RollInput) -> (RollState, f64) {
        let x = self.a_d * x + self.b_d * ((w0 + w1) * 0.5);
        let psi_dd = (self.a_c * x + self.b_c * w1).y;
        (x, psi_dd)
    }

    /// At rest on inputs `w`: `ψ = Δ/t`, no rate.
    pub fn equilibrium(w: &RollInput, track_m: f64) -> RollState {
        RollState::new(w.x / track_m, 0.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_sine_across_the_tracks_rolls_the_body_as_its_transfer_function_says() {
        let v = VehicleParams::husky();
        let dt = 1e-3;
        let roll = RollModel::new(&v, dt).unwrap().unwrap();
        let (a, b) = roll.continuous();
        let (wn2, two_zeta_wn) = (-a[(1, 0)], -a[(1, 1)]);
        for f_hz in [1.0, 5.0, 12.0, 25.0] {
            let w = std::f64::consts::TAU * f_hz;
            let amplitude = 1e-3;
            let input = |t: f64| RollInput::new(amplitude * (w * t).sin(), amplitude * w * (w * t).cos());
            let (mut x, mut peak) = (RollState::zeros(), 0.0f64);
            let steps = (40.0 / dt) as usize;
            for n in 0..steps {
                let (t0, t1) = (n as f64 * dt, (n + 1) as f64 * dt);
                x = roll.step(&x, &input(t0), &input(t1)).0;
                if t1 > 30.0 {
                    peak = peak.max(x.x.abs());
                }
            }
            // ψ/Δ = (b_k + b_c·s)/(s² + 2ζω_n s + ω_n²) at s = jω.
            let num = nalgebra::Complex::new(b[(1, 0)], b[(1, 1)] * w);
            let den = nalgebra::Complex::new(wn2 - w * w, two_zeta_wn * w);
            let want = amplitude * (num / den).norm();
            assert!((peak / want - 1.0).abs() < 0.01, "{f_hz} Hz: {peak} against {want}");
        }
        // Quasi-static: ψ = Δ/t.
        assert!((b[(1, 0)] / wn2 - 1.0 / v.track_width_m).abs() < 1e-12);
        // The Husky's roll mode by hand: k = 166.8 kN/m and c = 1634 N·s/m an axle (its 13 Hz,
        // 40 % heave), t = 0.555 m, I_x = 50·(0.67² + 0.39²)/12 = 2.504 kg·m²: K = k·t²/2 =
        // 25.69 kN·m/rad, ω_n = √(K/I_x) = 101.3 rad/s (16.1 Hz), ζ = (c·t²/2)/(2√(K·I_x)) = 0.50.
        let (f_n, zeta) = (wn2.sqrt() / std::f64::consts::TAU, two_zeta_wn / (2.0 * wn2.sqrt()));
        assert!((f_n - 16.12).abs() < 0.02 && (zeta - 0.496).abs() < 0.002, "{f_n} Hz, ζ {zeta}");
    }

    #[test]
    fn a_vehicle_without_roll_inertia_does_not_roll() {
        let v = VehicleParams { roll_inertia_kgm2: 0.0, ..VehicleParams::husky() };
        assert!(RollModel::new(&v, 1e-3).unwrap().is_none());
    }
}
