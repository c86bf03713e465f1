//! The window measure the regulator reads, chosen in the configuration (`ratio.measure`): the
//! paper's high-frequency content ratio `r` (dimensionless, the default), or ISO 2631-1's
//! frequency-weighted r.m.s. acceleration `a_w` (m/s², Wk on the vertical axis, Annex A), of
//! the same 1 s windows of the same samples. The set point `regulator.r0` takes the measure's
//! unit; the scale-free law reads only `measure / r0`, so it applies to either unchanged.

use serde::{Deserialize, Serialize};

use crate::comfort::{AwAxes, Exposure, VectorSum, WK, WeighedExposure};

/// Which measure a window gives.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Measure {
    /// The high-frequency content ratio `r` (paper eq. 5; SPEC §5).
    #[default]
    Ratio,
    /// `a_w`, m/s²: the window less its mean, no taper, its one-sided power spectrum weighted
    /// by |Wk(f)|² (ISO 2631-1 Annex A), square-rooted.
    Iso2631,
}

/// The lowest set point `a_w` accepted, m/s²: about what ISO 2631-1 puts at the threshold of
/// perception (Annex C.3: half of alert, fit persons just feel a Wk-weighted peak of 0.015 m/s²).
pub const MIN_AW_SET_POINT_MPS2: f64 = 0.01;
/// The highest set point `a_w` accepted, m/s²: five times the onset of ISO 2631-1's
/// "extremely uncomfortable" (Annex C.2.3, 2 m/s²).
pub const MAX_AW_SET_POINT_MPS2: f64 = 10.0;
/// The upper edge of the Wk band, Hz (ISO 2631-1 Annex A, band limiting at 100 Hz).
pub const WK_BAND_TOP_HZ: f64 = 100.0;

impl Measure {
    /// Its name in a configuration: `ratio` or `iso2631`.
    pub fn as_str(self) -> &'static str {
        match self {
            Measure::Ratio => "ratio",
            Measure::Iso2631 => "iso2631",
        }
    }

    /// The slope `d ln m / d ln v` `lqri tune` writes for this measure when no log fits one,
    /// and the benchmark and the replay use with `a_w` (a hand-written configuration keeps
    /// `regulator.slope`'s own default, 2, whatever its measure): the regulator's default 2
    /// for `r`; for `a_w` 0.8, measured. `a_w` is an amplitude where `r` is (nearly) a power,
    /// so a spectrum that kept its shape would give half of `r`'s; a robot's vibration moves
    /// to where Wk falls as it speeds up, and `a_w` grows more slowly still: 0.60–0.82 on the
    /// real Husky's asphalt, ice and snow (BorealTC; sandy loam 2.1), about 0.9 on the simulated
    /// Husky's asphalt and ice, 1.3 on the simulated Jackal's concrete. At 0.5 m/s² with 1,
    /// the replay's ice missed its share bar; with 0.7, the simulated Jackal's grass and mulch
    /// theirs; 0.8 met both, and costs the replay's vector sum on asphalt its share bar
    /// (docs/COMFORT.md).
    pub const fn default_slope(self) -> f64 {
        match self {
            Measure::Ratio => crate::regulator::DEFAULT_SLOPE,
            Measure::Iso2631 => 0.8,
        }
    }

    /// The measure named `name` in a configuration (`ratio`, `iso2631`).
    pub fn from_name(name: &str) -> Option<Self> {
        [Measure::Ratio, Measure::Iso2631].into_iter().find(|m| m.as_str() == name)
    }

    /// Its symbol: `r` or `a_w`.
    pub fn symbol(self) -> &'static str {
        match self {
            Measure::Ratio => "r",
            Measure::Iso2631 => "a_w",
        }
    }

    /// Its unit, empty for the dimensionless ratio.
    pub fn unit(self) -> &'static str {
        match self {
            Measure::Ratio => "",
            Measure::Iso2631 => "m/s²",
        }
    }

    /// The set points that make sense for it: the ratio's open, `(0, 1)`; `a_w`'s closed,
    /// `[0.01, 10]` m/s².
    pub fn set_point_range(self) -> (f64, f64) {
        match self {
            Measure::Ratio => (0.0, 1.0),
            Measure::Iso2631 => (MIN_AW_SET_POINT_MPS2, MAX_AW_SET_POINT_MPS2),
        }
    }

    /// Whether `set_point` is one the measure takes: finite and within
    /// [`Self::set_point_range`], open for the ratio, closed for `a_w`.
    pub fn admits_set_point(self, set_point: f64) -> bool {
        let (low, high) = self.set_point_range();
        set_point.is_finite()
            && match self {
                Measure::Ratio => set_point > low && set_point < high,
                Measure::Iso2631 => (low..=high).contains(&set_point),
            }
    }

    /// What an IMU at `fs_hz` leaves out of the measure, if anything, as a configuration
    /// names it: `a_w`'s band reaches 100 Hz, and above the Nyquist frequency `fs_hz / 2` no
    /// content is seen where it is.
    pub fn band_warning(self, fs_hz: f64) -> Option<String> {
        let left_out = self.band_left_out(fs_hz)?;
        Some(format!("ratio.measure = \"iso2631\" with ratio.fs_hz = {fs_hz}: {left_out}"))
    }

    /// A set point that is likely the ratio's default left in place: with `a_w` the measure,
    /// `regulator.r0 = 0.1` is 0.1 m/s², a third of Annex C's "not uncomfortable" and a crawl on
    /// most ground, so it is said (not refused: it may be meant).
    pub fn set_point_warning(self, r0: f64) -> Option<String> {
        let default = crate::regulator::RegulatorConfig::default().r0;
        (self == Measure::Iso2631 && r0 == default).then(|| {
            format!(
                "regulator.r0 = {default} is the ratio's default, and with ratio.measure = \"iso2631\" it is {default} m/s^2 \
                 (Annex C: below 0.315 is \"not uncomfortable\"; 0.5 is \"a little uncomfortable\"): set r0 in m/s^2 \
                 if that is not the set point meant"
            )
        })
    }

    /// [`Self::band_warning`]'s finding alone, for whoever names the rate otherwise (a log's
    /// analysis). Content above the Nyquist frequency is either filtered out by the IMU, and
    /// `a_w` reads low, or folded below it, where Wk may weigh it more: a 40 Hz tone sampled
    /// at 50 Hz is read at 10 Hz, and its `a_w` ×3.1 high.
    pub fn band_left_out(self, fs_hz: f64) -> Option<String> {
        // A rate estimated from stamps is 100.000000000002 Hz, or 199.9998: judged and shown
        // to what it means.
        let nyquist = (0.5 * fs_hz * 100.0).round() / 100.0;
        if self != Measure::Iso2631 || nyquist >= WK_BAND_TOP_HZ {
            return None;
        }
        Some(format!(
            "Wk's band reaches {WK_BAND_TOP_HZ} Hz, and this IMU's Nyquist limit of {nyquist} Hz leaves out \
             {nyquist}-{WK_BAND_TOP_HZ} Hz (|Wk| {:.2} there falling to {:.2}): a_w reads low by what the ground puts \
             there if the IMU filters it out, and may read high if it does not (the content folds below {nyquist} Hz)",
            WK.magnitude(nyquist),
            WK.magnitude(WK_BAND_TOP_HZ),
        ))
    }
}

/// What `a_w` as the measure asks of the rest of a configuration: its one signal on z (Wk
/// weighs the vertical), and the scale-free law (the paper's `ki` is in m/s per unit of `r`).
pub(crate) fn check_fits(config: &crate::ControllerConfig) -> Result<(), crate::error::ConfigError> {
    use crate::config::Axis;
    use crate::error::ConfigError;
    let signals = &config.imu.signals;
    let all_three = [Axis::X, Axis::Y, Axis::Z].iter().all(|a| signals.iter().any(|s| s.axis == *a));
    // The signals' axes as a configuration writes them: `[x, z]`.
    let given = || {
        let axes: Vec<String> = signals.iter().map(|s| format!("{:?}", s.axis).to_lowercase()).collect();
        format!("[{}]", axes.join(", "))
    };
    if config.ratio.aw_axes == AwAxes::VectorSum && !all_three {
        return Err(ConfigError::new(
            "imu.signals",
            given(),
            "one signal on each of x, y and z with ratio.aw_axes = \"vector-sum\" (ISO 2631-1 sums \
             the three axes)",
        ));
    }
    if config.ratio.measure != Measure::Iso2631 {
        return Ok(());
    }
    let vertical = signals.len() == 1 && signals.first().is_some_and(|s| s.axis == Axis::Z);
    if config.ratio.aw_axes == AwAxes::Vertical && !vertical {
        return Err(ConfigError::new(
            "imu.signals",
            given(),
            "one signal on z with ratio.measure = \"iso2631\" (Wk weights the vertical; with \
             ratio.aw_axes = \"vector-sum\", one on each of x, y and z)",
        ));
    }
    if config.regulator.law == crate::regulator::RegulatorLaw::Paper {
        return Err(ConfigError::new(
            "regulator.law",
            "paper",
            "\"scale-free\" with ratio.measure = \"iso2631\" (the paper's gain ki is in m/s per unit of r)",
        ));
    }
    Ok(())
}

/// Each completed window's measure, from its ratio and its samples. Whichever the measure,
/// the vertical signal's `a_w` is taken too (what a person on board feels is reported even
/// where `r` is regulated), and its weighted signal feeds the exposure since the start (VDV,
/// MTVV). Buffers are made once, so a window allocates nothing.
#[derive(Debug)]
pub(crate) struct WindowMeasure {
    measure: Measure,
    aw: Option<Weighed>,
    /// With `ratio.aw_axes = "vector-sum"`: the horizontal signals `(x, y)` and their meters.
    sum: Option<(usize, usize, VectorSum)>,
}

#[derive(Debug)]
struct Weighed {
    /// Which of the meter's signals is the vertical one.
    signal: usize,
    weighed: WeighedExposure,
    last_mps2: Option<f64>,
    /// The `a_w` (the total, with the vector sum) of a window weighed and not yet judged.
    pending: Option<f64>,
}

/// Where the vector sum's axes are among a meter's signals, and its factors.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct SumAxes {
    /// The x signal's index.
    pub(crate) x: usize,
    /// The y signal's index.
    pub(crate) y: usize,
    /// `[k_x, k_y, k_z]`.
    pub(crate) factors: [f64; 3],
}

impl WindowMeasure {
    /// For windows of `window_samples` samples at `fs_hz` (validated settings) whose signal
    /// `vertical` is the vertical acceleration (`None`: no signal is; with `a_w` as the
    /// measure, validation made sure one is), and `sum` the vector sum's horizontal axes when
    /// `a_w` is taken over three.
    pub(crate) fn new(
        measure: Measure,
        (fs_hz, window_samples): (f64, usize),
        vertical: Option<usize>,
        sum: Option<SumAxes>,
    ) -> Self {
        // The ratio meter's settings passed validation, which bounds both the rate and the
        // window's length within what the a_w meter takes, and the factors.
        let aw = vertical.and_then(|signal| {
            let weighed = WeighedExposure::new(fs_hz, window_samples, WK).ok()?;
            Some(Weighed { signal, weighed, last_mps2: None, pending: None })
        });
        let sum = sum.and_then(|a| Some((a.x, a.y, VectorSum::new(fs_hz, window_samples, a.factors).ok()?)));
        Self { measure, aw, sum }
    }

    /// The controller's: the configured measure and axes over `config`'s IMU signals.
    pub(crate) fn of_config(config: &crate::ControllerConfig) -> Self {
        use crate::config::Axis;
        let at = |axis: Axis| config.imu.signals.iter().position(|s| s.axis == axis);
        let ratio = &config.ratio;
        let sum = match (ratio.aw_axes, at(Axis::X), at(Axis::Y)) {
            (AwAxes::VectorSum, Some(x), Some(y)) => Some(SumAxes { x, y, factors: ratio.aw_factors }),
            _ => None,
        };
        Self::new(ratio.measure, (ratio.fs_hz, ratio.window_samples()), at(Axis::Z), sum)
    }

    /// The measure of a window whose ratio was `r` and whose samples are `window(i)` for
    /// signal `i`; `None` when `a_w` is the measure and cannot be taken of them. Its `a_w`
    /// joins the exposure once the window is [judged](Self::judged) sound.
    pub(crate) fn of<'a>(&mut self, r: f64, window: impl Fn(usize) -> Option<&'a [f64]>) -> Option<f64> {
        let sum = &mut self.sum;
        let aw = self.aw.as_mut().and_then(|w| {
            let mut aw = match window(w.signal) {
                Some(samples) => w.weighed.weigh(samples),
                None => {
                    w.weighed.restart();
                    None
                }
            };
            // The total over three axes is the measure and what is reported; the exposure
            // stays the vertical's (VDV and MTVV per axis, Wk's).
            if let Some((x, y, meter)) = sum.as_mut() {
                aw = aw.and_then(|z| meter.total(window(*x)?, window(*y)?, z));
                if aw.is_none() {
                    // No total: the window is not the exposure's either.
                    w.weighed.restart();
                }
            }
            w.pending = aw;
            if aw.is_none() {
                w.last_mps2 = None;
            }
            aw
        });
        match self.measure {
            Measure::Ratio => Some(r),
            Measure::Iso2631 => aw,
        }
    }

    /// The controller's verdict on the window just measured: a sound one joins the exposure
    /// and is the last `a_w`; one the IMU's checks refused (gravity contradicted, a sensor
    /// stuck) is neither: its dose would stand for the rest of the run (a burst of spikes had
    /// taken the VDV from 0.95 to 45 m/s^1.75, and a stuck sensor read "not uncomfortable").
    pub(crate) fn judged(&mut self, sound: bool) {
        let Some(w) = &mut self.aw else { return };
        let Some(aw) = w.pending.take() else { return };
        if sound {
            w.weighed.add_weighed();
            w.last_mps2 = Some(aw);
        } else {
            w.weighed.restart();
            w.last_mps2 = None;
        }
    }

    /// The samples are not contiguous from here on (a gap, a dropped window): the running
    /// r.m.s. starts over; the dose goes on.
    pub(crate) fn break_here(&mut self) {
        if let Some(w) = &mut self.aw {
            w.weighed.restart();
        }
    }

    /// The `a_w` of the last window measured, m/s²: the vertical's, or with the vector sum
    /// the total over three axes.
    pub(crate) fn last_aw_mps2(&self) -> Option<f64> {
        self.aw.as_ref().and_then(|w| w.last_mps2)
    }

    /// The exposure since the start, when a signal is vertical.
    pub(crate) fn exposure(&self) -> Option<&Exposure> {
        self.aw.as_ref().map(|w| w.weighed.exposure())
    }
}

/// A meter of one signal whose windows give the configured measure: the ratio meter, and with
/// `a_w` the same window's weighted r.m.s. It is what the controller's window gives, without
/// the controller's checks of the IMU (terrain curves, replayed ground).
#[derive(Debug)]
pub struct MeasureMeter {
    meter: crate::ratio::RatioMeter,
    measure: WindowMeasure,
}

impl MeasureMeter {
    /// A meter of `config`'s windows: of one signal, the vertical; with `config.aw_axes =
    /// "vector-sum"`, of x, y and z (push with [`Self::push_accel`]), whose `a_w` is ISO 2631-1's
    /// total with `config.aw_factors` and whose `r` is the three's, weighted equally.
    pub fn new(config: &crate::ratio::RatioConfig) -> Result<Self, crate::error::ConfigError> {
        let window = (config.fs_hz, config.window_samples());
        if config.aw_axes == AwAxes::VectorSum {
            // `RatioMeter::new` validates the configuration, its factors with it.
            let meter = crate::ratio::RatioMeter::new(config, &[1.0 / 3.0; 3])?;
            let sum = SumAxes { x: 0, y: 1, factors: config.aw_factors };
            let measure = WindowMeasure::new(config.measure, window, Some(2), Some(sum));
            return Ok(Self { meter, measure });
        }
        let meter = crate::ratio::RatioMeter::new(config, &[1.0])?;
        let measure = WindowMeasure::new(config.measure, window, Some(0), None);
        Ok(Self { meter, measure })
    }

    /// One sample; what became of the window it completed, if it did:
    /// [`WindowEnd::Ratio`](crate::ratio::WindowEnd::Ratio) carries the configured measure.
    /// (A vector-sum meter takes [`Self::push_accel`]: one value is a sample it rejects.)
    pub fn push(&mut self, value: f64) -> Option<crate::ratio::WindowEnd> {
        self.push_all(&[value])
    }

    /// One IMU sample of x, y and z, m/s², as the configuration reads it: the vertical alone,
    /// or all three for a vector-sum meter.
    pub fn push_accel(&mut self, accel_mps2: [f64; 3]) -> Option<crate::ratio::WindowEnd> {
        if self.meter.config().aw_axes == AwAxes::VectorSum {
            self.push_all(&accel_mps2)
        } else {
            self.push_all(&accel_mps2[2..])
        }
    }

    fn push_all(&mut self, values: &[f64]) -> Option<crate::ratio::WindowEnd> {
        use crate::ratio::WindowEnd;
        match self.meter.push(values)? {
            WindowEnd::Ratio(r) => {
                let meter = &self.meter;
                let end = self.measure.of(r, |i| meter.last_window(i));
                // No IMU checks here: every window measured is sound.
                self.measure.judged(true);
                Some(end.map_or(WindowEnd::Discarded, WindowEnd::Ratio))
            }
            WindowEnd::Discarded => {
                self.measure.break_here();
                Some(WindowEnd::Discarded)
            }
        }
    }

    /// The measure it gives.
    pub fn measure(&self) -> Measure {
        self.meter.config().measure
    }

    /// The exposure since the start over the windows measured (the signal taken as vertical).
    pub fn exposure(&self) -> Option<&Exposure> {
        self.measure.exposure()
    }

    /// The last window's `a_w`, m/s².
    pub fn last_aw_mps2(&self) -> Option<f64> {
        self.measure.last_aw_mps2()
    }
}
