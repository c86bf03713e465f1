//! The regulator's settings: which law, its gains and its limits.

use serde::{Deserialize, Serialize};

use crate::error::{ConfigError, field_path};
use crate::measure::Measure;

/// Which law turns the ratio into the speed limit.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum RegulatorLaw {
    /// Eq. 6: `V_max = V0 + I`, `I` integrating `K_i·(r0 − r)·Δt_win`. Its gain is in m/s per
    /// unit of ratio, so it must be retuned wherever `r` has another scale.
    Paper,
    /// `ln V_max` integrating `(g/s)·ln(r0/r)`, less the recent windows' skew so that it
    /// balances the median of `r`, its first windows at least `1/(n+1)`: dimensionless in `r` and in speed, so one gain setting
    /// holds for any robot, IMU and terrain (docs/REGULATOR.md).
    #[default]
    ScaleFree,
}

impl RegulatorLaw {
    /// The name used in configuration files.
    pub fn as_str(self) -> &'static str {
        match self {
            RegulatorLaw::Paper => "paper",
            RegulatorLaw::ScaleFree => "scale-free",
        }
    }

    /// The law called `name`.
    pub fn from_name(name: &str) -> Option<Self> {
        [RegulatorLaw::Paper, RegulatorLaw::ScaleFree].into_iter().find(|l| l.as_str() == name)
    }
}

/// Gains and limits of the speed regulator (paper defaults, SPEC §6).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RegulatorConfig {
    /// The law: `paper` (eq. 6) or `scale-free`.
    pub law: RegulatorLaw,
    /// Nominal speed `V0`, m/s: the limit before any window has been measured.
    pub v0_mps: f64,
    /// Largest speed limit `V_lim`, m/s, at least `V0`.
    pub v_lim_mps: f64,
    /// Set point `r0` of the window measure, in its unit: the high-frequency content ratio in
    /// `(0, 1)`, or `a_w` in m/s² with `ratio.measure = "iso2631"`
    /// ([`Measure::set_point_range`]).
    pub r0: f64,
    /// Integral gain `K_i`, (m/s) per unit ratio per second; 4 on one surface, 2 on rough or
    /// mixed terrain in the paper.
    pub ki: f64,
    /// Gain `g` of the scale-free law, dimensionless, per window, in `(0, 2)`: each window
    /// moves `ln V_max` by `(g/s)·ln(r0/r)`. Where `r ∝ v^s'` the error in `ln V_max` is
    /// multiplied by `1 − g·s'/s` per window (from the start's gains on: the first windows take
    /// `max(g, 1/(n+1))`): stable while `g·s'/s < 2`, without overshoot while it is at most 1.
    pub gain: f64,
    /// Slope `s = d ln r / d ln v` the scale-free law assumes, in `[0.1, 20]`: from
    /// `lqri tune`, or the default, which suits ground whose slope is from 1 to 4.
    pub slope: f64,
    /// Floor of the limit `V_min`, m/s, in `[0, V0]` (above 0 for the scale-free law, which
    /// works on `ln V`): the projection's lower bound (the paper: 0, so a rough surface can
    /// stop the robot). A regulator at its floor is reported as such.
    pub v_min_mps: f64,
    /// Anti-windup headroom, m/s: after a window in which the robot's peak measured speed `v`
    /// stayed more than half of it below `V_max`, the limit may not rise above `v + headroom`
    /// and comes down to it (never below the floor); a window with no speed measured counts
    /// as unused. `inf` turns it off (the paper's regulator, whose limit winds up to `V_lim`
    /// near the waypoint: claim C4).
    pub windup_headroom_mps: f64,
}

impl Default for RegulatorConfig {
    fn default() -> Self {
        Self { law: RegulatorLaw::ScaleFree, v_min_mps: 0.1, windup_headroom_mps: 0.1, ..Self::paper() }
    }
}

impl RegulatorConfig {
    /// The paper's regulator (SPEC §6): eq. 6 with no floor and no anti-windup.
    pub fn paper() -> Self {
        Self {
            law: RegulatorLaw::Paper,
            v0_mps: 1.0,
            v_lim_mps: 2.0,
            r0: 0.1,
            ki: 4.0,
            gain: DEFAULT_GAIN,
            slope: DEFAULT_SLOPE,
            v_min_mps: 0.0,
            windup_headroom_mps: f64::INFINITY,
        }
    }
}

impl RegulatorConfig {
    /// Checks every field; `prefix` is the table the fields sit in. The set point is taken as
    /// a ratio; [`Self::validate_for`] takes it in another measure's unit.
    pub fn validate(&self, prefix: &str) -> Result<(), ConfigError> {
        self.validate_for(prefix, Measure::Ratio)
    }

    /// [`Self::validate`] with the set point `r0` in `measure`'s unit.
    pub fn validate_for(&self, prefix: &str, measure: Measure) -> Result<(), ConfigError> {
        let field = |name: &str| field_path(prefix, name);
        if !(self.v0_mps.is_finite() && self.v0_mps > 0.0 && self.v0_mps <= MAX_SPEED_MPS) {
            return Err(ConfigError::new(field("v0_mps"), self.v0_mps, format!("(0, {MAX_SPEED_MPS}] m/s")));
        }
        if !(self.v_lim_mps.is_finite() && self.v_lim_mps >= self.v0_mps && self.v_lim_mps <= MAX_SPEED_MPS) {
            return Err(ConfigError::new(
                field("v_lim_mps"),
                self.v_lim_mps,
                format!("a speed from v0_mps = {} to {MAX_SPEED_MPS} m/s", self.v0_mps),
            ));
        }
        if !(self.v_min_mps.is_finite() && self.v_min_mps >= 0.0 && self.v_min_mps <= self.v0_mps) {
            return Err(ConfigError::new(
                field("v_min_mps"),
                self.v_min_mps,
                format!("a speed from 0 to v0_mps = {} m/s", self.v0_mps),
            ));
        }
        if self.law == RegulatorLaw::ScaleFree && self.v_min_mps < MIN_FLOOR_MPS {
            return Err(ConfigError::new(
                field("v_min_mps"),
                self.v_min_mps,
                format!(
                    "a speed from {MIN_FLOOR_MPS} to v0_mps = {} m/s with law = \"scale-free\" (it works on ln V)",
                    self.v0_mps
                ),
            ));
        }
        if self.windup_headroom_mps.is_nan() || self.windup_headroom_mps <= 0.0 {
            return Err(ConfigError::new(
                field("windup_headroom_mps"),
                self.windup_headroom_mps,
                "a speed above 0 m/s (inf: no anti-windup)",
            ));
        }
        if !measure.admits_set_point(self.r0) {
            let (low, high) = measure.set_point_range();
            let allowed = match measure {
                Measure::Ratio => "(0, 1)".to_owned(),
                Measure::Iso2631 => {
                    format!("[{low}, {high}] m/s² (a_w, with ratio.measure = \"iso2631\")")
                }
            };
            return Err(ConfigError::new(field("r0"), self.r0, allowed));
        }
        if !(self.ki.is_finite() && self.ki > 0.0 && self.ki <= 1e6) {
            return Err(ConfigError::new(
                field("ki"),
                self.ki,
                "a gain above 0, at most 1e6 (m/s per unit ratio per s)",
            ));
        }
        if !(self.gain.is_finite() && self.gain > 0.0 && self.gain < 2.0) {
            return Err(ConfigError::new(
                field("gain"),
                self.gain,
                "(0, 2), dimensionless (1 or less: no overshoot)",
            ));
        }
        if !(self.slope.is_finite() && (0.1..=20.0).contains(&self.slope)) {
            return Err(ConfigError::new(field("slope"), self.slope, "[0.1, 20] (d ln r / d ln v)"));
        }
        Ok(())
    }
}

/// The scale-free law's default gain `g`.
pub const DEFAULT_GAIN: f64 = 0.25;
/// The scale-free law's default slope `s`.
pub const DEFAULT_SLOPE: f64 = 2.0;
/// Lowest floor the scale-free law accepts, m/s.
pub const MIN_FLOOR_MPS: f64 = 0.01;

/// Largest speed any limit may take, m/s: far above every ground robot this is for.
pub const MAX_SPEED_MPS: f64 = 20.0;
