//! The speed limit: an integral regulator with projection (paper §4.3, eq. 6, or the
//! scale-free law of docs/REGULATOR.md) and the scaling of the tracking command down to it
//! (eq. 7). SPEC §6–7.

mod config;
mod scatter;
mod skew;

pub use config::{DEFAULT_GAIN, DEFAULT_SLOPE, MAX_SPEED_MPS, MIN_FLOOR_MPS, RegulatorConfig, RegulatorLaw};

use crate::error::ConfigError;
use crate::model::WheelSpeeds;

/// The robot's measured speeds over one window, m/s (magnitudes).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WindowSpeeds {
    /// The lowest.
    pub min_mps: f64,
    /// The highest.
    pub peak_mps: f64,
}

impl WindowSpeeds {
    /// A window driven at one speed.
    pub fn steady(speed_mps: f64) -> Self {
        Self { min_mps: speed_mps, peak_mps: speed_mps }
    }

    /// With one more measured speed.
    pub fn with(self, speed_mps: f64) -> Self {
        Self { min_mps: self.min_mps.min(speed_mps), peak_mps: self.peak_mps.max(speed_mps) }
    }

    /// The robot started, stopped or braked hard within the window (its lowest speed under
    /// half its highest): the window's `r` was not measured at one speed.
    pub fn changing(&self) -> bool {
        self.min_mps < 0.5 * self.peak_mps
    }

    /// The robot stood, or crept below half the floor `v_min_mps`, the whole window: it
    /// drove at no speed the regulator sets, so the window says nothing of the ground at one.
    pub fn standing(&self, v_min_mps: f64) -> bool {
        self.peak_mps < 0.5 * v_min_mps
    }
}

/// The scale-free law takes `r/r0` within `[1/RATIO_RANGE, RATIO_RANGE]`: a window with no
/// high-frequency content at all (`r = 0`) moves `ln V` a bounded step, not an infinite one.
pub const RATIO_RANGE: f64 = 1e3;
/// Two windows in a row above this multiple of `r0`, their mean `ln(r/r0)` beyond the
/// ground's own scatter as well, take the scale-free law's fast way down: gain 1 (at least).
pub const FAST_DOWN_RATIO: f64 = 2.0;
/// One window above this multiple of `r0` takes the fast way down on its own, whatever the
/// ground's scatter (so does a pair whose mean `ln(r/r0)` is above its logarithm).
pub const FAST_DOWN_CAP: f64 = 8.0;
/// How many standard deviations of the mean of two windows (the ground's own scatter over
/// √2) a pair must be beyond `FAST_DOWN_RATIO·r0` to take the fast way down.
pub const FAST_DOWN_SIGMAS: f64 = 2.0;

pub use scatter::SCATTER_WINDOWS;
pub use skew::{SKEW_CAP, SKEW_FIRST_WINDOWS, SKEW_REST_SIGMAS, SKEW_STEP, SKEW_WINDOWS};

/// The speed limit, window after window. With the paper's law, eq. 6:
/// `I ← proj_[V_min−V0, V_lim−V0](I + K_i·(r0 − r)·Δt_win)`, `V_max = V0 + I`. With the
/// scale-free law: `ln V ← proj_[ln V_min, ln V_lim](ln V + (g_n/s)·(ln(r0/r) + b))`, `b` the
/// recent windows' mean less median of their ground parts `ln(r/r0) − s·ln V`, measured at
/// rest (`skew`; not on the fast way down), `g_n = max(g, 1/(n+1))` at its `n`-th window since
/// the start. Either way with the anti-windup bound of
/// [`RegulatorConfig::windup_headroom_mps`].
#[derive(Debug, Clone, PartialEq)]
pub struct SpeedRegulator {
    config: RegulatorConfig,
    window_s: f64,
    /// The paper's integrator `I`, m/s.
    integral_mps: f64,
    /// The scale-free law's `ln V_max` (V in m/s).
    ln_v: f64,
    /// Eq. 6's last step was cut by the floor.
    at_floor: bool,
    /// The scale-free law's recent windows, for the ground's scatter.
    scatter: scatter::Scatter,
    /// The scale-free law's recent windows, for the offset of their mean from their median.
    skew: skew::Skew,
    /// Windows the scale-free law has updated on since its start (saturating).
    updates: u32,
}

impl SpeedRegulator {
    /// A regulator updated once per window of `window_s` seconds; `I` starts at 0.
    pub fn new(config: &RegulatorConfig, window_s: f64) -> Result<Self, ConfigError> {
        config.validate("")?;
        if !(window_s.is_finite() && window_s > 0.0) {
            return Err(ConfigError::new("window_s", window_s, "a finite duration above 0 s"));
        }
        Ok(Self::from_valid(config, window_s))
    }

    /// A regulator from settings already validated.
    pub(crate) fn from_valid(config: &RegulatorConfig, window_s: f64) -> Self {
        Self {
            config: *config,
            window_s,
            integral_mps: 0.0,
            ln_v: config.v0_mps.ln(),
            at_floor: false,
            scatter: scatter::Scatter::EMPTY,
            skew: skew::Skew::EMPTY,
            updates: 0,
        }
    }

    /// The settings the regulator was made with.
    pub fn config(&self) -> &RegulatorConfig {
        &self.config
    }

    /// Current speed limit `V_max`, m/s, in `[V_min, V_lim]`.
    pub fn v_max_mps(&self) -> f64 {
        let c = &self.config;
        let v = match c.law {
            RegulatorLaw::Paper => c.v0_mps + self.integral_mps,
            RegulatorLaw::ScaleFree => self.ln_v.exp(),
        };
        v.clamp(c.v_min_mps, c.v_lim_mps)
    }

    /// True when eq. 6's last step was cut by the floor `V_min`: the ground is rougher than
    /// `r0` even there. (A limit brought down by the anti-windup is not at its floor.)
    pub fn at_floor(&self) -> bool {
        self.at_floor
    }

    /// Integrator state `I = V_max − V0`, m/s.
    pub fn integral_mps(&self) -> f64 {
        match self.config.law {
            RegulatorLaw::Paper => self.integral_mps,
            RegulatorLaw::ScaleFree => self.v_max_mps() - self.config.v0_mps,
        }
    }

    /// One window's update with its ratio `r` and the robot's measured speeds during the
    /// window (`None`: not measured); returns the new `V_max`. A non-finite `r` is ignored
    /// (the limit holds); so is a window in which the robot [stood](WindowSpeeds::standing)
    /// (at a goal, or while Nav2 pauses: a stop must not cost the next leg its speed), and,
    /// with the scale-free law, one over which the speed [changed](WindowSpeeds::changing);
    /// either, unless it shook the robot beyond `FAST_DOWN_RATIO·r0` (an odometry that says
    /// the robot stands while it drives on rough ground must not keep the limit up).
    pub fn update(&mut self, r: f64, speeds: Option<WindowSpeeds>) -> f64 {
        let calm = r <= FAST_DOWN_RATIO * self.config.r0;
        let standing = speeds.is_some_and(|w| w.standing(self.config.v_min_mps)) && calm;
        if r.is_finite() && !standing {
            match self.config.law {
                RegulatorLaw::Paper => self.update_paper(r, speeds),
                // The scale-free law estimates where r meets r0 from r at the speed driven: a
                // window that spans a start or a stop holds the limit instead, unless it shook
                // the robot far beyond r0, which lowers the limit whatever the speed did.
                RegulatorLaw::ScaleFree if speeds.is_some_and(|w| w.changing()) && calm => {}
                RegulatorLaw::ScaleFree => self.update_scale_free(r, speeds),
            }
        }
        self.v_max_mps()
    }

    /// The anti-windup bound on the new limit, m/s, from what the robot showed in the window:
    /// it bounds only what the robot could have shown. A window driven steadily more than half
    /// the headroom below `V_max` (Nav2 slower than the limit) brings the limit to that speed
    /// plus the headroom; one whose speed changed (a start, a stop) keeps the limit from rising
    /// beyond its peak plus the headroom but does not pull it down (the robot was accelerating
    /// towards it, not declining it); with no measured speed, the limit may not rise.
    fn windup_bound_mps(&self, speeds: Option<WindowSpeeds>) -> Option<f64> {
        let c = &self.config;
        if !c.windup_headroom_mps.is_finite() {
            return None;
        }
        let v_max = self.v_max_mps();
        let Some(w) = speeds.filter(|w| w.peak_mps.is_finite()) else {
            return Some(v_max);
        };
        let shown = (w.peak_mps.abs() + c.windup_headroom_mps).max(c.v_min_mps);
        if w.changing() {
            return Some(shown.max(v_max));
        }
        // Half the headroom of hysteresis, so a robot driving steadily below the limit holds
        // it still instead of making it hop.
        (v_max > w.peak_mps.abs() + 0.5 * c.windup_headroom_mps).then_some(shown)
    }

    fn update_paper(&mut self, r: f64, speeds: Option<WindowSpeeds>) {
        let c = &self.config;
        let (low, high) = (c.v_min_mps - c.v0_mps, c.v_lim_mps - c.v0_mps);
        let raw = self.integral_mps + c.ki * (c.r0 - r) * self.window_s;
        self.at_floor = raw <= low;
        let mut integral = raw.clamp(low, high);
        if let Some(bound) = self.windup_bound_mps(speeds) {
            integral = integral.min(bound - c.v0_mps);
        }
        self.integral_mps = integral;
    }

    fn update_scale_free(&mut self, r: f64, speeds: Option<WindowSpeeds>) {
        let c = &self.config;
        let ratio = (r.max(0.0) / c.r0).clamp(RATIO_RANGE.recip(), RATIO_RANGE);
        let y = ratio.ln();
        // Far rougher than the set point, the limit comes down at once to where the slope puts
        // r0 (gain 1) rather than a fraction of the way: the payload is being shaken now. Far
        // means two windows in a row beyond 2·r0 and beyond the ground's own scatter, or one
        // beyond 8·r0. On real ground (ln r scattering by 0.4–0.9) a threshold of 2·r0 alone
        // fired on up to one window in five at the set point; one window beyond the scatter
        // still fired on real asphalt's lone bumps (×3–×6 over its median, 6 windows in 50):
        // either way the law settled 6–21 % below the oracle's speed (docs/REGULATOR.md).
        let sigma = self.scatter.sigma();
        let cap = FAST_DOWN_CAP.ln();
        let pair = (FAST_DOWN_RATIO.ln() + FAST_DOWN_SIGMAS * sigma / std::f64::consts::SQRT_2).min(cap);
        let beyond = FAST_DOWN_RATIO.ln();
        let fast = y > cap
            || (y > beyond
                && self.scatter.last().is_some_and(|before| before > beyond && 0.5 * (y + before) > pair));
        self.scatter.push(y);
        // The law balances the median of r, not the mean of ln r, so that skewed ground (real
        // asphalt's bumps, real ice's smooth stretches) rests at the oracle's speed; the fast
        // way down reads the window as it is.
        let balanced = if fast { y } else { y - self.skew.offset() };
        // Its ground part: what is left of y once the limit it was driven under is taken off.
        self.skew.push(y, y - c.slope * self.ln_v, sigma);
        // From a start, the n-th window (from 0) moves at least 1/(n+1) of the way: the limit
        // is the running mean of the windows' estimates of where r meets r0 until that falls
        // below the gain, as a recursive mean learns. A start from V0 far from the oracle's
        // speed otherwise costs ~1/λ windows of the gap (real asphalt: 4 % of a 50 m run).
        let first = 1.0 / (1.0 + f64::from(self.updates));
        self.updates = self.updates.saturating_add(1);
        let gain = if fast { c.gain.max(1.0) } else { c.gain.max(first) };
        let raw = self.ln_v - (gain / c.slope) * balanced;
        let (low, high) = (c.v_min_mps.ln(), c.v_lim_mps.ln());
        self.at_floor = raw <= low;
        let mut ln_v = raw.clamp(low, high);
        if let Some(bound) = self.windup_bound_mps(speeds) {
            ln_v = ln_v.min(bound.ln());
        }
        self.ln_v = ln_v;
    }

    /// New settings from the next window on, `V_max` kept where it is (within the new
    /// `[V_min, V_lim]`): a set point or a gain changed while the robot drives takes effect
    /// without a jump back to `V0`. Under either law the state is re-expressed from `V_max`,
    /// so a change of law keeps the limit too.
    pub fn retune(&mut self, config: &RegulatorConfig) {
        let v = self.v_max_mps().clamp(config.v_min_mps, config.v_lim_mps);
        self.config = *config;
        self.integral_mps = v - config.v0_mps;
        // The paper's law may sit at 0; the scale-free law's floor is above 0 (validated), so
        // its logarithm is finite whenever it is used.
        self.ln_v = v.ln();
    }

    /// Back to `I = 0`, `V_max = V0`.
    pub fn reset(&mut self) {
        self.integral_mps = 0.0;
        self.ln_v = self.config.v0_mps.ln();
        self.at_floor = false;
        self.scatter = scatter::Scatter::EMPTY;
        self.skew = skew::Skew::EMPTY;
        self.updates = 0;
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
        let mut reg = SpeedRegulator::new(&RegulatorConfig::paper(), 1.0).unwrap();
        assert_eq!(reg.v_max_mps(), 1.0);
        // r = 0.2: e = −0.1, K_i·e·Δt = −0.4 per window.
        assert!((reg.update(0.2, None) - 0.6).abs() < 1e-12);
        assert!((reg.update(0.2, None) - 0.2).abs() < 1e-12);
        assert_eq!(reg.update(0.2, None), 0.0); // projected at −V0
        assert_eq!(reg.integral_mps(), -1.0);
        assert!(reg.at_floor());
        // r = 0: +0.4 per window, up to V_lim, whatever the robot does (no anti-windup).
        for _ in 0..10 {
            reg.update(0.0, Some(WindowSpeeds::steady(0.0)));
        }
        assert_eq!(reg.v_max_mps(), 2.0);
        assert_eq!(reg.update(f64::NAN, None), 2.0);
    }

    #[test]
    fn the_floor_holds_and_is_reported() {
        let c = RegulatorConfig { v_min_mps: 0.25, ..RegulatorConfig::paper() };
        let mut reg = SpeedRegulator::new(&c, 1.0).unwrap();
        for _ in 0..10 {
            reg.update(0.9, Some(WindowSpeeds::steady(1.0)));
        }
        assert_eq!(reg.v_max_mps(), 0.25);
        assert!(reg.at_floor());
        reg.update(0.05, Some(WindowSpeeds::steady(0.25)));
        assert!(!reg.at_floor() && reg.v_max_mps() > 0.25);
    }

    #[test]
    fn an_unused_limit_does_not_wind_up_and_comes_down_to_the_speed_used() {
        let c = RegulatorConfig { windup_headroom_mps: 0.1, ..RegulatorConfig::paper() };
        let mut reg = SpeedRegulator::new(&c, 1.0).unwrap();
        // Smooth ground (r = 0) while the robot drives at 0.5 m/s under a limit of 1 m/s: the
        // paper's law would climb to V_lim; this one comes down to 0.5 + 0.1.
        for _ in 0..10 {
            reg.update(0.0, Some(WindowSpeeds::steady(0.5)));
        }
        assert!((reg.v_max_mps() - 0.6).abs() < 1e-12, "{}", reg.v_max_mps());
        // Used (within the headroom): eq. 6 as usual, +0.4 per window.
        assert!((reg.update(0.0, Some(WindowSpeeds::steady(0.55))) - 1.0).abs() < 1e-12);
        // Rough ground: down as eq. 6 says, whatever the speed.
        assert!((reg.update(0.2, Some(WindowSpeeds::steady(0.2))) - 0.3).abs() < 1e-12);
        // No speed measured: the limit is not known to be used, so it does not rise.
        let v = reg.v_max_mps();
        assert!(reg.update(0.0, None) <= v);
    }

    #[test]
    fn retuning_keeps_the_limit_and_takes_the_new_settings_from_the_next_window() {
        let mut reg = SpeedRegulator::new(&RegulatorConfig::default(), 1.0).unwrap();
        for _ in 0..5 {
            let v = reg.v_max_mps();
            reg.update(0.2, Some(WindowSpeeds::steady(v)));
        }
        let v = reg.v_max_mps();
        assert!(v < 0.9, "{v}");
        // A new set point and a new V0: the limit stays where it was.
        let c = RegulatorConfig { r0: 0.05, v0_mps: 1.5, ..RegulatorConfig::default() };
        reg.retune(&c);
        assert!((reg.v_max_mps() - v).abs() < 1e-12);
        // The next window is judged against the new set point: r = 0.1 is now too rough.
        assert!(reg.update(0.1, Some(WindowSpeeds::steady(v))) < v - 1e-3);
        // A V_lim under the limit brings it down at once, and a change of law keeps it.
        let low = RegulatorConfig { v_lim_mps: 0.3, v0_mps: 0.3, ..c };
        reg.retune(&low);
        assert!((reg.v_max_mps() - 0.3).abs() < 1e-12);
        reg.retune(&RegulatorConfig { law: RegulatorLaw::Paper, ..low });
        assert!((reg.v_max_mps() - 0.3).abs() < 1e-12);
        assert!((reg.integral_mps() - 0.0).abs() < 1e-12);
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
        assert!(e.to_string().contains("from v0_mps = 1"), "{e}");
        let c = RegulatorConfig { v_min_mps: 1.5, ..Default::default() };
        assert_eq!(c.validate("regulator").unwrap_err().field, "regulator.v_min_mps");
        let c = RegulatorConfig { windup_headroom_mps: 0.0, ..Default::default() };
        assert_eq!(c.validate("regulator").unwrap_err().field, "regulator.windup_headroom_mps");
    }
}
