//! The gain schedule: relinearise eq. 3 about the current heading, discretise it, and
//! recompute the finite-horizon gain every `relinearize_period_s` (paper §3.2; SPEC §3).
//!
//! With the heading frozen, `A_c = 0` and `B(θ) = T(θ)·B(0)`, `T(θ)` the rotation by `θ` about
//! the vertical (x–y rotated, θ kept). `A_d = I` and `B_d = Δt·B` commute with it, so when `Q`
//! is unchanged by the rotation (`T Q Tᵀ = Q`: x and y weighted alike, no cross terms) every
//! Riccati step keeps `P(θ) = T P(0) Tᵀ`, and the gain is `K(θ) = K(0)·T(θ)ᵀ` exactly. Such a
//! schedule solves once, at build time, and rotates: [`GainPath::Rotated`].

use nalgebra::{Matrix2, Matrix2x3, Matrix3};
use serde::{Deserialize, Serialize};

use crate::discretize::c2d_zoh;
use crate::error::{ConfigError, LqrError, field_path as join};
use crate::lqr::{LqrWeights, finite_horizon_lqr};
use crate::model::DiffDrive;

/// LQR weights, horizon and schedule (eq. 4 defaults).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct LqrConfig {
    /// State weight `Q` (rows x, y, θ), symmetric positive semi-definite.
    #[serde(deserialize_with = "crate::exact::matrix")]
    pub q: [[f64; 3]; 3],
    /// Input weight `R` (rows v_L, v_R), symmetric positive definite.
    #[serde(deserialize_with = "crate::exact::matrix")]
    pub r: [[f64; 2]; 2],
    /// Riccati steps of the finite-horizon LQR.
    pub horizon: usize,
    /// Discretisation period `Δt`, s: the controller's tick period.
    pub dt_s: f64,
    /// Time between relinearisations, s; 0 relinearises at every tick.
    pub relinearize_period_s: f64,
}

impl Default for LqrConfig {
    fn default() -> Self {
        // A gain linearised about a heading the robot has long left steers it badly: after a
        // 90° corner the frozen-heading gain of the old heading has no gain on the new
        // direction of travel, and the robot creeps until the next relinearisation. With the
        // paper's isotropic Q the gain at the current heading is a rotation of K(0), so it is
        // taken at every tick.
        Self { relinearize_period_s: 0.0, ..Self::paper() }
    }
}

impl LqrConfig {
    /// The paper's LQR (eq. 4), relinearised every 5 s (SPEC §3).
    pub fn paper() -> Self {
        Self {
            q: [[5.0, 0.0, 0.0], [0.0, 5.0, 0.0], [0.0, 0.0, 0.5]],
            r: [[1.0, 0.0], [0.0, 1.0]],
            horizon: 50,
            dt_s: 0.01,
            relinearize_period_s: 5.0,
        }
    }
}

/// Largest horizon accepted: far past where the gain has converged, and still bounded work
/// per relinearisation.
pub const MAX_HORIZON: usize = 10_000;
/// Largest magnitude of a weight entry: the gain depends only on ratios of weights, and
/// beyond this the Riccati recursion loses its digits.
pub const MAX_WEIGHT: f64 = 1e6;

impl LqrConfig {
    /// Validated weights.
    pub fn weights(&self, prefix: &str) -> Result<LqrWeights<3, 2>, ConfigError> {
        let q = Matrix3::from_row_iterator(self.q.iter().flatten().copied());
        let r = Matrix2::from_row_iterator(self.r.iter().flatten().copied());
        LqrWeights::new(q, r).map_err(|e| {
            let (name, allowed) = match e {
                LqrError::NotSymmetric { name: "R", .. } | LqrError::NonFinite { name: "R" } => {
                    ("r", "a finite symmetric matrix")
                }
                LqrError::RNotPositiveDefinite { .. } => ("r", "a positive definite matrix"),
                LqrError::QNotPositiveSemiDefinite { .. } => ("q", "a positive semi-definite matrix"),
                _ => ("q", "a finite symmetric matrix"),
            };
            let value = if name == "q" { format!("{:?}", self.q) } else { format!("{:?}", self.r) };
            ConfigError::new(join(prefix, name), format!("{value} ({e})"), allowed)
        })
    }

    /// How the gain follows the heading with these weights.
    pub fn gain_path(&self) -> GainPath {
        let q = &self.q;
        let isotropic =
            q[0][0] == q[1][1] && [q[0][1], q[1][0], q[0][2], q[2][0], q[1][2], q[2][1]] == [0.0; 6];
        if isotropic { GainPath::Rotated } else { GainPath::Resolved }
    }

    /// Checks every field; `prefix` is the table the fields sit in.
    pub fn validate(&self, prefix: &str) -> Result<(), ConfigError> {
        for (name, entries) in [("q", self.q.as_flattened()), ("r", self.r.as_flattened())] {
            if let Some(v) = entries.iter().find(|v| !(v.is_finite() && v.abs() <= MAX_WEIGHT)) {
                return Err(ConfigError::new(
                    join(prefix, name),
                    v,
                    format!("entries within ±{MAX_WEIGHT:e}"),
                ));
            }
        }
        self.weights(prefix)?;
        if !(1..=MAX_HORIZON).contains(&self.horizon) {
            return Err(ConfigError::new(
                join(prefix, "horizon"),
                self.horizon,
                format!("1 to {MAX_HORIZON} steps"),
            ));
        }
        if !(self.dt_s.is_finite() && (1e-4..=1.0).contains(&self.dt_s)) {
            return Err(ConfigError::new(join(prefix, "dt_s"), self.dt_s, "[0.0001, 1] s (10 kHz to 1 Hz)"));
        }
        if !(self.relinearize_period_s.is_finite() && (0.0..=3600.0).contains(&self.relinearize_period_s)) {
            return Err(ConfigError::new(
                join(prefix, "relinearize_period_s"),
                self.relinearize_period_s,
                "[0, 3600] s (0 = every tick)",
            ));
        }
        Ok(())
    }
}

/// How a schedule gets the gain at a heading.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum GainPath {
    /// `K(0)`, solved once, rotated by the heading: exact, for a `Q` that rotation leaves
    /// unchanged.
    Rotated,
    /// Eq. 3 discretised and the Riccati recursion run again at each relinearisation: for a
    /// `Q` whose x and y weights differ (or that couples them to the heading).
    Resolved,
}

impl GainPath {
    /// In words, for `lqri config` and the docs.
    pub fn describe(self) -> &'static str {
        match self {
            GainPath::Rotated => {
                "K(0) solved once and rotated by the heading (lqr.q weighs x and y alike): exact, no Riccati solve while driving"
            }
            GainPath::Resolved => {
                "re-solved about the heading at each relinearisation (lqr.q weighs x and y differently, or couples them to θ)"
            }
        }
    }
}

/// The gain in use and when it was computed. Recomputing allocates nothing.
#[derive(Debug, Clone)]
pub struct GainSchedule {
    model: DiffDrive,
    weights: LqrWeights<3, 2>,
    horizon: usize,
    dt_s: f64,
    period_s: f64,
    /// `K(0)` on the rotated path.
    k0: Option<Matrix2x3<f64>>,
    current: Option<ScheduledGain>,
    recomputations: u64,
    solves: u64,
}

/// A gain and its linearisation point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ScheduledGain {
    /// `K`, rows v_L, v_R; columns x, y, θ.
    pub k: Matrix2x3<f64>,
    /// Heading `θ0` it was linearised about, rad.
    pub theta0_rad: f64,
    /// Time it was computed, s.
    pub computed_at_s: f64,
}

impl GainSchedule {
    /// A schedule for `model` with validated settings (on the rotated path, `K(0)` is solved
    /// here).
    pub fn new(model: DiffDrive, config: &LqrConfig) -> Result<Self, ConfigError> {
        config.validate("")?;
        let weights = config.weights("")?;
        let k0 = match config.gain_path() {
            GainPath::Rotated => Some(
                gain_for(&model, &weights, config.horizon, config.dt_s, 0.0)
                    .map_err(|e| ConfigError::new("q", format!("{:?}", config.q), e.to_string()))?,
            ),
            GainPath::Resolved => None,
        };
        Ok(Self::from_valid(model, weights, config, k0))
    }

    /// A schedule from settings already validated, with `K(0)` where the path is rotated.
    pub(crate) fn from_valid(
        model: DiffDrive,
        weights: LqrWeights<3, 2>,
        config: &LqrConfig,
        k0: Option<Matrix2x3<f64>>,
    ) -> Self {
        Self {
            model,
            weights,
            horizon: config.horizon,
            dt_s: config.dt_s,
            period_s: config.relinearize_period_s,
            k0,
            current: None,
            recomputations: 0,
            solves: u64::from(k0.is_some()),
        }
    }

    /// The path this schedule takes.
    pub fn path(&self) -> GainPath {
        if self.k0.is_some() { GainPath::Rotated } else { GainPath::Resolved }
    }

    /// The gain for heading `theta_rad` at time `t_s`: the one in use, or a fresh one if the
    /// period has elapsed, the clock went backwards, or there is none yet.
    pub fn gain_at(&mut self, t_s: f64, theta_rad: f64) -> Result<ScheduledGain, LqrError> {
        if let Some(g) = self.current {
            let age = t_s - g.computed_at_s;
            if self.period_s > 0.0 && (0.0..self.period_s).contains(&age) {
                return Ok(g);
            }
        }
        let k = match self.k0 {
            Some(k0) => rotated(&k0, theta_rad),
            None => {
                self.solves += 1;
                gain_for(&self.model, &self.weights, self.horizon, self.dt_s, theta_rad)?
            }
        };
        let g = ScheduledGain { k, theta0_rad: theta_rad, computed_at_s: t_s };
        self.current = Some(g);
        self.recomputations += 1;
        Ok(g)
    }

    /// The gain in use, if any.
    pub fn current(&self) -> Option<&ScheduledGain> {
        self.current.as_ref()
    }

    /// How many gains were taken into use (relinearisations).
    pub fn recomputations(&self) -> u64 {
        self.recomputations
    }

    /// How many Riccati recursions were run: one at build time on the rotated path, one per
    /// relinearisation on the other.
    pub fn solves(&self) -> u64 {
        self.solves
    }

    /// Forgets the gain in use, so the next call recomputes.
    pub fn invalidate(&mut self) {
        self.current = None;
    }
}

/// `K(0)·T(θ)ᵀ`: the x and y columns rotated by `θ`, the heading column kept.
pub fn rotated(k0: &Matrix2x3<f64>, theta_rad: f64) -> Matrix2x3<f64> {
    let (s, c) = theta_rad.sin_cos();
    // Tᵀ's x–y block.
    let xy = k0.fixed_columns::<2>(0) * Matrix2::new(c, s, -s, c);
    Matrix2x3::from_columns(&[xy.column(0), xy.column(1), k0.column(2)])
}

/// Linearise about `θ0` (eq. 3), discretise (ZOH, `Δt`), and run the finite-horizon LQR.
pub fn gain_for(
    model: &DiffDrive,
    weights: &LqrWeights<3, 2>,
    horizon: usize,
    dt_s: f64,
    theta0_rad: f64,
) -> Result<Matrix2x3<f64>, LqrError> {
    let (a, b) = model.frozen_heading(theta0_rad);
    let sys = c2d_zoh::<3, 2, 5>(&a, &b, dt_s).map_err(|_| LqrError::NonFinite { name: "A_d, B_d" })?;
    Ok(finite_horizon_lqr(&sys, weights, horizon)?.k)
}
