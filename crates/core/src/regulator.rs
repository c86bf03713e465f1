//! The speed limit: an integral regulator with projection (paper §4.3, eq. 6) and the scaling
//! of the tracking command down to it (eq. 7). SPEC §6–7.

use serde::{Deserialize, Serialize};

use crate::error::{ConfigError, field_path};
use crate::model::WheelSpeeds;

/// Gains and limits of the speed regulator (paper defaults, SPEC §6).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RegulatorConfig {
    /// Nominal speed `V0`, m/s: the limit before any window has been measured.
    pub v0_mps: f64,
    /// Largest speed limit `V_lim`, m/s, at least `V0`.
    pub v_lim_mps: f64,
    /// Set point `r0` of the high-frequency content ratio, in `(0, 1)`.
    pub r0: f64,
    /// Integral gain `K_i`, (m/s) per unit ratio per second; 4 on one surface, 2 on rough or
    /// mixed terrain in the paper.
    pub ki: f64,
}

impl Default for RegulatorConfig {
    fn default() -> Self {
        Self { v0_mps: 1.0, v_lim_mps: 2.0, r0: 0.1, ki: 4.0 }
    }
}

impl RegulatorConfig {
    /// Checks every field; `prefix` is the table the fields sit in.
    pub fn validate(&self, prefix: &str) -> Result<(), ConfigError> {
        let field = |name: &str| field_path(prefix, name);
        if !(self.v0_mps.is_finite() && self.v0_mps > 0.0) {
            return Err(ConfigError::new(field("v0_mps"), self.v0_mps, "a finite speed above 0 m/s"));
        }
        if !(self.v_lim_mps.is_finite() && self.v_lim_mps >= self.v0_mps) {
            return Err(ConfigError::new(
                field("v_lim_mps"),
                self.v_lim_mps,
                format!("a finite speed of at least v0_mps = {} m/s", self.v0_mps),
            ));
        }
        if !(self.r0.is_finite() && self.r0 > 0.0 && self.r0 < 1.0) {
            return Err(ConfigError::new(field("r0"), self.r0, "(0, 1)"));
        }
        if !(self.ki.is_finite() && self.ki > 0.0) {
            return Err(ConfigError::new(field("ki"), self.ki, "a finite gain above 0"));
        }
        Ok(())
    }
}

/// Eq. 6: `I ← proj_[−V0, V_lim−V0](I + K_i·(r0 − r)·Δt_win)`, `V_max = V0 + I`.
#[derive(Debug, Clone, PartialEq)]
pub struct SpeedRegulator {
    config: RegulatorConfig,
    window_s: f64,
    integral_mps: f64,
}

impl SpeedRegulator {
    /// A regulator updated once per window of `window_s` seconds; `I` starts at 0.
    pub fn new(config: &RegulatorConfig, window_s: f64) -> Result<Self, ConfigError> {
        config.validate("")?;
        if !(window_s.is_finite() && window_s > 0.0) {
            return Err(ConfigError::new("window_s", window_s, "a finite duration above 0 s"));
        }
        Ok(Self { config: config.clone(), window_s, integral_mps: 0.0 })
    }

    /// The settings the regulator was made with.
    pub fn config(&self) -> &RegulatorConfig {
        &self.config
    }

    /// Current speed limit `V_max`, m/s, in `[0, V_lim]`.
    pub fn v_max_mps(&self) -> f64 {
        (self.config.v0_mps + self.integral_mps).clamp(0.0, self.config.v_lim_mps)
    }

    /// Integrator state `I`, m/s.
    pub fn integral_mps(&self) -> f64 {
        self.integral_mps
    }

    /// One window's update with its ratio `r`; returns the new `V_max`. A non-finite `r` is
    /// ignored (the limit holds).
    pub fn update(&mut self, r: f64) -> f64 {
        if r.is_finite() {
            let c = &self.config;
            let step = c.ki * (c.r0 - r) * self.window_s;
            self.integral_mps = (self.integral_mps + step).clamp(-c.v0_mps, c.v_lim_mps - c.v0_mps);
        }
        self.v_max_mps()
    }

    /// Back to `I = 0`, `V_max = V0`.
    pub fn reset(&mut self) {
        self.integral_mps = 0.0;
    }
}

/// Eq. 7: if `V_cmd = |v_L + v_R|/2` exceeds `v_max_mps`, scale both wheels by
/// `V_max / V_cmd`; otherwise return them unchanged.
pub fn limit_speed(wheels: WheelSpeeds, v_max_mps: f64) -> WheelSpeeds {
    let v_cmd = wheels.body_speed_mps();
    if v_cmd > v_max_mps {
        let s = v_max_mps.max(0.0) / v_cmd;
        WheelSpeeds { left_mps: wheels.left_mps * s, right_mps: wheels.right_mps * s }
    } else {
        wheels
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn integrates_and_projects() {
        let mut reg = SpeedRegulator::new(&RegulatorConfig::default(), 1.0).unwrap();
        assert_eq!(reg.v_max_mps(), 1.0);
        // r = 0.2: e = −0.1, K_i·e·Δt = −0.4 per window.
        assert!((reg.update(0.2) - 0.6).abs() < 1e-12);
        assert!((reg.update(0.2) - 0.2).abs() < 1e-12);
        assert_eq!(reg.update(0.2), 0.0); // projected at −V0
        assert_eq!(reg.integral_mps(), -1.0);
        // r = 0: +0.4 per window, up to V_lim.
        for _ in 0..10 {
            reg.update(0.0);
        }
        assert_eq!(reg.v_max_mps(), 2.0);
        assert_eq!(reg.update(f64::NAN), 2.0);
    }

    #[test]
    fn scaling_caps_body_speed_and_keeps_direction() {
        let w = WheelSpeeds { left_mps: 3.0, right_mps: 5.0 };
        let l = limit_speed(w, 1.0);
        assert!((l.body_speed_mps() - 1.0).abs() < 1e-15);
        assert!((l.right_mps / l.left_mps - 5.0 / 3.0).abs() < 1e-15);
        assert_eq!(limit_speed(w, 10.0), w);
        assert_eq!(limit_speed(w, 0.0), WheelSpeeds::ZERO);
    }

    #[test]
    fn validation_names_field_and_range() {
        let c = RegulatorConfig { v_lim_mps: 0.5, ..Default::default() };
        let e = c.validate("regulator").unwrap_err();
        assert_eq!(e.field, "regulator.v_lim_mps");
        assert!(e.to_string().contains("at least v0_mps = 1"));
    }
}
