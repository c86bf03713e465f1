//! The vehicle's dynamics: lagging, acceleration-limited wheels, and a rigid body on its tyres
//! (no suspension) with heave and pitch (SPEC §10).
//!
//! Body model, small angles, heights from static equilibrium, `a = wheelbase/2`:
//!
//! ```text
//! F_f = k(u_f − z − aφ) + c(u̇_f − ż − aφ̇)      front axle: both front tyres
//! F_r = k(u_r − z + aφ) + c(u̇_r − ż + aφ̇)      rear axle
//! m z̈ = F_f + F_r
//! I φ̈ = a(F_f − F_r) + m·h·a_x                  longitudinal acceleration pitches the body
//! ```
//!
//! `u_f`, `u_r` are the axles' road heights (mean of left and right). The pitch term is what
//! makes abrupt speed changes shake the body (controller-induced vibration, paper §4.3).
//!
//! A tyre can push but not pull: an axle's force relative to equilibrium is bounded below by
//! minus its static load, `−m·g/2` (the wheel leaves the ground). While both axles are loaded
//! the model is linear and stepped exactly (zero-order hold); a step in which an axle would
//! lift is integrated in substeps with the forces clamped.

use nalgebra::{SMatrix, SVector};

use lqri_core::discretize::c2d_zoh;

use crate::error::SimError;
use crate::vehicle::VehicleParams;

/// Body state `[z, ż, φ, φ̇]` (m, m/s, rad, rad/s).
pub type BodyState = SVector<f64, 4>;
/// Body inputs `[u_f, u̇_f, u_r, u̇_r, a_x]` (m, m/s, m, m/s, m/s²).
pub type BodyInput = SVector<f64, 5>;
/// Inputs of one contact regime: the body inputs and a constant 1 (for the weight of an
/// airborne axle).
type RegimeInput = SVector<f64, 6>;

/// Standard gravity, m/s².
pub const G_MPS2: f64 = 9.80665;

/// Which axles touch the ground.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Contact {
    /// Front axle in contact.
    pub front: bool,
    /// Rear axle in contact.
    pub rear: bool,
}

impl Contact {
    /// Both axles on the ground.
    pub const BOTH: Self = Self { front: true, rear: true };

    /// This contact's entry of a regime table indexed by bit 0 the front axle, bit 1 the rear.
    fn regime<T>(self, table: &[T; 4]) -> &T {
        let [neither, front, rear, both] = table;
        match (self.front, self.rear) {
            (false, false) => neither,
            (true, false) => front,
            (false, true) => rear,
            (true, true) => both,
        }
    }
}

/// The outcome of one body step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BodyStep {
    /// The new state.
    pub x: BodyState,
    /// Heave acceleration at its end, m/s².
    pub z_dd_mps2: f64,
    /// Pitch acceleration at its end, rad/s².
    pub phi_dd_radps2: f64,
    /// Which axles are in contact at its end (the next step's regime).
    pub contact: Contact,
}

/// The body's model, discretised exactly in each of the four contact regimes.
#[derive(Debug, Clone, PartialEq)]
pub struct BodyModel {
    a_c: SMatrix<f64, 4, 4>,
    b_c: SMatrix<f64, 4, 5>,
    /// `(A_d, B_d)` by regime: index bit 0 = front axle in contact, bit 1 = rear.
    regimes: [(SMatrix<f64, 4, 4>, SMatrix<f64, 4, 6>); 4],
    mass_kg: f64,
    inertia_kgm2: f64,
    half_base_m: f64,
    cg_height_m: f64,
    stiffness: f64,
    damping: f64,
    /// Static load of one axle, N.
    axle_load_n: f64,
}

impl BodyModel {
    /// The model of `v`, discretised with a zero-order hold of `dt_s` (inputs held at the
    /// step's mean).
    pub fn new(v: &VehicleParams, dt_s: f64) -> Result<Self, SimError> {
        let (m, i, k, c, a, h) = (
            v.mass_kg,
            v.pitch_inertia_kgm2,
            v.axle_stiffness_n_per_m,
            v.axle_damping_ns_per_m,
            v.wheelbase_m / 2.0,
            v.cg_height_m,
        );
        let load = m * G_MPS2 / 2.0;
        let regime = |front: bool, rear: bool| {
            let (kf, cf) = if front { (k, c) } else { (0.0, 0.0) };
            let (kr, cr) = if rear { (k, c) } else { (0.0, 0.0) };
            // An airborne axle no longer carries its static load.
            let (ff, fr) = (if front { 0.0 } else { -load }, if rear { 0.0 } else { -load });
            #[rustfmt::skip]
            let a_c = SMatrix::<f64, 4, 4>::new(
                0.0, 1.0, 0.0, 0.0,
                -(kf + kr) / m, -(cf + cr) / m, -(kf - kr) * a / m, -(cf - cr) * a / m,
                0.0, 0.0, 0.0, 1.0,
                -(kf - kr) * a / i, -(cf - cr) * a / i, -(kf + kr) * a * a / i, -(cf + cr) * a * a / i,
            );
            #[rustfmt::skip]
            let b_c = SMatrix::<f64, 4, 6>::new(
                0.0, 0.0, 0.0, 0.0, 0.0, 0.0,
                kf / m, cf / m, kr / m, cr / m, 0.0, (ff + fr) / m,
                0.0, 0.0, 0.0, 0.0, 0.0, 0.0,
                a * kf / i, a * cf / i, -a * kr / i, -a * cr / i, m * h / i, a * (ff - fr) / i,
            );
            (a_c, b_c)
        };
        let mut regimes = [(SMatrix::zeros(), SMatrix::zeros()); 4];
        for (index, slot) in regimes.iter_mut().enumerate() {
            let (a_c, b_c) = regime(index & 1 == 1, index & 2 == 2);
            let d = c2d_zoh::<4, 6, 10>(&a_c, &b_c, dt_s).map_err(|e| {
                SimError::field("vehicle", format!("a body model that can be discretised ({e})"))
            })?;
            *slot = (d.a, d.b);
        }
        let (a_c, b_c6) = regime(true, true);
        Ok(Self {
            a_c,
            b_c: b_c6.fixed_view::<4, 5>(0, 0).into_owned(),
            regimes,
            mass_kg: m,
            inertia_kgm2: i,
            half_base_m: a,
            cg_height_m: h,
            stiffness: k,
            damping: c,
            axle_load_n: load,
        })
    }

    /// The continuous linear model `(A_c, B_c)`, `ẋ = A_c x + B_c w`, with both axles loaded.
    pub fn continuous(&self) -> (&SMatrix<f64, 4, 4>, &SMatrix<f64, 4, 5>) {
        (&self.a_c, &self.b_c)
    }

    /// One step from inputs `w0` to `w1` (held at their mean) in the regime `contact` found at
    /// the end of the previous step.
    pub fn step(&self, x: &BodyState, contact: Contact, w0: &BodyInput, w1: &BodyInput) -> BodyStep {
        let mean = (w0 + w1) * 0.5;
        let [u_f, du_f, u_r, du_r, a_x]: [f64; 5] = mean.into();
        let w = RegimeInput::new(u_f, du_f, u_r, du_r, a_x, 1.0);
        let (a_d, b_d) = contact.regime(&self.regimes);
        let x = a_d * x + b_d * w;
        let (front, rear) = self.axle_forces(&x, w1);
        let contact = Contact { front: front > -self.axle_load_n, rear: rear > -self.axle_load_n };
        let (z_dd_mps2, phi_dd_radps2) = self.accelerations_from(front, rear, w1.a);
        BodyStep { x, z_dd_mps2, phi_dd_radps2, contact }
    }

    /// Axle forces relative to equilibrium, front and rear, N, as the tyres would give them
    /// (before the no-pull limit).
    fn axle_forces(&self, x: &BodyState, w: &BodyInput) -> (f64, f64) {
        let (k, c, a) = (self.stiffness, self.damping, self.half_base_m);
        let front = k * (w[0] - x[0] - a * x[2]) + c * (w[1] - x[1] - a * x[3]);
        let rear = k * (w[2] - x[0] + a * x[2]) + c * (w[3] - x[1] + a * x[3]);
        (front, rear)
    }

    fn accelerations_from(&self, front: f64, rear: f64, a_x: f64) -> (f64, f64) {
        let (f, r) = (front.max(-self.axle_load_n), rear.max(-self.axle_load_n));
        let z_dd = (f + r) / self.mass_kg;
        let phi_dd = (self.half_base_m * (f - r) + self.mass_kg * self.cg_height_m * a_x) / self.inertia_kgm2;
        (z_dd, phi_dd)
    }

    /// `[z̈, φ̈]` at state `x` and inputs `w`, m/s² and rad/s², each axle's force bounded below
    /// by minus its static load.
    pub fn accelerations(&self, x: &BodyState, w: &BodyInput) -> (f64, f64) {
        let (front, rear) = self.axle_forces(x, w);
        self.accelerations_from(front, rear, w[4])
    }

    /// The state at rest on inputs `w` (static equilibrium, no transient).
    pub fn equilibrium(&self, w: &BodyInput, wheelbase_m: f64) -> BodyState {
        let (uf, ur) = (w[0], w[2]);
        BodyState::new(0.5 * (uf + ur), 0.0, (uf - ur) / wheelbase_m, 0.0)
    }
}

/// One wheel's speed: a first-order lag towards its command, with an acceleration limit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WheelDrive {
    alpha: f64,
    max_step_mps: f64,
}

impl WheelDrive {
    /// The drive of `v` stepped every `dt_s`.
    pub fn new(v: &VehicleParams, dt_s: f64) -> Self {
        Self {
            alpha: 1.0 - (-dt_s / v.wheel_time_constant_s).exp(),
            max_step_mps: v.wheel_accel_limit_mps2 * dt_s,
        }
    }

    /// The speed after one step from `speed` towards `command`, m/s.
    pub fn step(&self, speed_mps: f64, command_mps: f64) -> f64 {
        speed_mps + ((command_mps - speed_mps) * self.alpha).clamp(-self.max_step_mps, self.max_step_mps)
    }
}
