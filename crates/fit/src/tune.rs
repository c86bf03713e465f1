//! `lqri tune`: a robot's own logs reduced to `(speed, r)` on straight, steady driving, a
//! power law fitted per group, and the set point, slope and sampling rate a controller needs.

use lqri_core::Gravity;
use serde::Serialize;

use crate::error::FitError;
use crate::observe::{Lost, WindowObs, observe_summed};
use crate::power_law::{CommonSlope, PowerLaw};
use crate::runs::RunLog;

pub use crate::left_out::LeftOut;

/// The windows of one log, sorted into what the fit can use and what it cannot.
#[derive(Debug, Clone, PartialEq)]
pub struct LogWindows {
    /// The log's name.
    pub name: String,
    /// Its group's label.
    pub label: String,
    /// `(speed m/s, r)` of the steady, straight windows with vibration in them (`r > 0`).
    pub steady: Vec<(f64, f64)>,
    /// Windows left out, by reason.
    pub left_out: LeftOut,
    /// Windows with a ratio, in all.
    pub windows: usize,
    /// Speed samples set aside as wrong in the steady windows
    /// ([`MAX_SET_ASIDE_SHARE`](crate::observe::MAX_SET_ASIDE_SHARE)).
    pub set_aside_samples: usize,
    /// Speed samples the speed source rejected (a non-finite stamp, speed or yaw rate).
    pub rejected_speed_samples: u64,
    /// IMU samples whose stamps were out of order (sorted) or repeated (dropped).
    pub reordered_stamps: u64,
    /// IMU samples beyond the default range ±16 g on an axis read: their windows are left out
    /// (counted as non-finite), as the node drops them.
    pub beyond_range_samples: u64,
    /// The log's sampling rate, Hz.
    pub fs_hz: f64,
    /// Mean vertical acceleration, m/s².
    pub mean_az_mps2: f64,
}

impl LogWindows {
    /// The windows of `log`, in the group `label`, with `r` as the node computes it: a log
    /// whose vertical acceleration has gravity removed (mean about 0) gets `g` added back, as
    /// `imu.gravity = "removed"` does. A mean far from both +g and 0 (an axis in g, a sensor
    /// mounted upside down) is refused: the node's `r` would not be the one fitted.
    pub fn of(log: &RunLog, label: &str) -> Result<Self, FitError> {
        Self::of_measure(log, label, lqri_core::Measure::Ratio)
    }

    /// [`Self::of`] with each window's `measure`: `r`, or its `a_w` (m/s²).
    pub fn of_measure(log: &RunLog, label: &str, measure: lqri_core::Measure) -> Result<Self, FitError> {
        Self::of_axes(log, label, measure, None)
    }

    /// [`Self::of`] with each window's ISO 2631-1 vector sum (m/s²) over the three axes of a
    /// log read by [`load_run_xyz`](crate::load_run_xyz), with the factors `[k_x, k_y, k_z]`.
    pub fn of_vector_sum(log: &RunLog, label: &str, factors: [f64; 3]) -> Result<Self, FitError> {
        crate::imu_check::vector_sum_axes(&log.az)
            .map_err(|message| FitError::Imu { run: log.name.clone(), message })?;
        Self::of_axes(log, label, lqri_core::Measure::Iso2631, Some(factors))
    }

    /// Every window of the log: those judged ([`Self::windows`]) and those its grid lost to a
    /// gap or a non-finite (or out-of-range) sample.
    pub fn windows_in_all(&self) -> usize {
        self.windows + self.left_out.gaps + self.left_out.non_finite_imu
    }

    fn of_axes(
        log: &RunLog,
        label: &str,
        measure: lqri_core::Measure,
        factors: Option<[f64; 3]>,
    ) -> Result<Self, FitError> {
        // Stamps in floating-point seconds give 100.0000000000199 Hz for a 100 Hz driver: the
        // millihertz is far below what a rate is known to.
        let fs_hz = (lqri_logs::median_rate_hz(&log.az)? * 1e3).round() / 1e3;
        // As the node takes them in: beyond the range no measurement, a removed gravity put back.
        let mut az = log.az.clone();
        let crate::imu_check::AsRead { mean_az_mps2, beyond_range_samples, .. } =
            crate::imu_check::as_the_node_reads(&mut az.signals)
                .map_err(|message| FitError::Imu { run: log.name.clone(), message })?;
        let (windows, lost): (Vec<WindowObs>, Lost) = observe_summed(&az, &log.track, None, factors)?;
        let mut left_out = LeftOut { gaps: lost.gaps, non_finite_imu: lost.non_finite, ..LeftOut::default() };
        let mut steady = Vec::with_capacity(windows.len());
        for w in &windows {
            match (w.left_out, w.speed_mps) {
                (Some(why), _) => left_out.count(why),
                (None, Some(v)) => match measure {
                    lqri_core::Measure::Ratio if w.r > crate::observe::MIN_RATIO && w.r.is_finite() => {
                        steady.push((v.abs(), w.r))
                    }
                    lqri_core::Measure::Iso2631 => match w.aw_mps2.filter(|a| a.is_finite() && *a > 1e-9) {
                        Some(a) => steady.push((v.abs(), a)),
                        None => left_out.no_vibration += 1,
                    },
                    lqri_core::Measure::Ratio => left_out.no_vibration += 1,
                },
                (None, _) => left_out.no_vibration += 1,
            }
        }
        let set_aside_samples = windows.iter().filter(|w| w.steady()).map(|w| w.set_aside).sum();
        Ok(Self {
            name: log.name.clone(),
            label: label.to_owned(),
            left_out,
            windows: windows.len(),
            set_aside_samples,
            rejected_speed_samples: log.track.rejected,
            reordered_stamps: lost.reordered,
            beyond_range_samples,
            steady,
            fs_hz,
            mean_az_mps2,
        })
    }
}

/// One group's fit.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct GroupTune {
    /// Its label.
    pub label: String,
    /// Its logs.
    pub logs: Vec<String>,
    /// Steady windows behind the fit.
    pub windows: usize,
    /// Windows left out, by reason.
    pub left_out: LeftOut,
    /// Speed samples set aside as wrong in its steady windows.
    pub set_aside_samples: usize,
    /// `r = c·v^s` with its scatter.
    pub fit: PowerLaw,
    /// The speed at which the fitted `r` is `r0`, m/s: the oracle speed the tuned controller
    /// drives at on this ground.
    pub oracle_speed_mps: Option<f64>,
    /// The fitted `r` at the target speed: the `r0` this group would give.
    pub r_at_target: f64,
}

/// Where the slope came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum SlopeSource {
    /// Fitted to the groups that span speeds.
    Fitted,
    /// No group spans speeds: the measure's default ([`lqri_core::Measure::default_slope`]).
    Default,
    /// The groups span speeds, but the slope fitted to them is not above 0 (the measure does
    /// not grow with speed in these logs): the measure's default.
    NotRising,
}

/// What tuning found.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Tuning {
    /// The set point.
    pub r0: f64,
    /// The slope `d ln r / d ln v` common to the groups.
    pub slope: f64,
    /// Where it came from.
    pub slope_source: SlopeSource,
    /// The fitted slope's standard error and span of speeds (`None` for the default slope).
    pub slope_fit: Option<CommonSlope>,
    /// With [`SlopeSource::NotRising`]: the slope fitted, and not used.
    pub not_rising_slope: Option<f64>,
    /// The logs' sampling rate, Hz (the first log's).
    pub fs_hz: f64,
    /// Whether the logs' vertical acceleration holds gravity.
    pub gravity: Gravity,
    /// The groups in order of first appearance.
    pub groups: Vec<GroupTune>,
    /// The index in `groups` of the one `r0` is set on.
    pub target_group: usize,
}

impl Tuning {
    /// The group `r0` is set on (always there in what [`tune`] returns).
    pub fn target(&self) -> Option<&GroupTune> {
        self.groups.get(self.target_group)
    }

    /// The groups whose `r` at the target speed differs from the target group's by more than
    /// the scatter of either (a window's spread), with the factor theirs / the target's: which
    /// group sets `r0` then matters.
    pub fn disagreeing(&self) -> Vec<(&GroupTune, f64)> {
        let Some(target) = self.target() else { return Vec::new() };
        self.groups
            .iter()
            .filter(|g| !std::ptr::eq(*g, target))
            .map(|g| (g, g.r_at_target / target.r_at_target))
            .filter(|(g, factor)| factor.ln().abs() > g.fit.scatter_ln.max(target.fit.scatter_ln))
            .collect()
    }

    /// A fitted slope that rests on a span of speeds under [`NARROW_SPAN`].
    pub fn narrow_slope(&self) -> Option<CommonSlope> {
        self.slope_fit.filter(|s| s.span < NARROW_SPAN)
    }
}

/// A slope fitted over speeds within a ratio under this (fastest / slowest in a group) is
/// uncertain: `r` grows by only 1.5^s over the span, comparable with a window's scatter.
pub const NARROW_SPAN: f64 = 1.5;

/// What the set point is tuned to.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Target<'a> {
    /// The speed the robot should drive at on the target group's ground, m/s.
    pub speed_mps: f64,
    /// A set point given instead of the fit's `r` at that speed.
    pub r0: Option<f64>,
    /// The label of the group `r0` is set on (`None`: the first).
    pub group: Option<&'a str>,
    /// The measure the logs' windows are of: its slope is taken when no group spans speeds.
    pub measure: lqri_core::Measure,
}

/// Tunes on `logs` (grouped by label, in order of first appearance): `r0` given, or the target
/// group's fitted `r` at the target speed.
pub fn tune(logs: &[LogWindows], target: &Target<'_>) -> Result<Tuning, FitError> {
    let mut labels: Vec<&str> = Vec::new();
    for log in logs {
        if !labels.contains(&log.label.as_str()) {
            labels.push(&log.label);
        }
    }
    let members = |label: &str| -> Vec<&LogWindows> { logs.iter().filter(|l| l.label == label).collect() };
    let pooled: Vec<Vec<(f64, f64)>> = labels
        .iter()
        .map(|label| members(label).iter().flat_map(|l| l.steady.iter().copied()).collect())
        .collect();
    let slices: Vec<&[(f64, f64)]> = pooled.iter().map(Vec::as_slice).collect();
    // One slope for every group, each group its level: a log at a single speed says where its
    // ground is, not how r grows with speed.
    let target_group = match target.group {
        None => 0,
        Some(label) => labels
            .iter()
            .position(|l| *l == label)
            .ok_or_else(|| FitError::NoSuchGroup { label: label.to_owned(), groups: labels.join(", ") })?,
    };
    let common = PowerLaw::common_slope(&slices).filter(|c| c.slope.is_finite());
    let (slope, slope_source) = match common {
        Some(c) if c.slope > 0.0 => (c.slope, SlopeSource::Fitted),
        Some(_) => (target.measure.default_slope(), SlopeSource::NotRising),
        None => (target.measure.default_slope(), SlopeSource::Default),
    };
    let slope_fit = common.filter(|_| slope_source == SlopeSource::Fitted);
    let not_rising_slope = common.filter(|_| slope_source == SlopeSource::NotRising).map(|c| c.slope);
    let mut groups = labels
        .iter()
        .zip(&pooled)
        .map(|(label, windows)| group_tune(label, &members(label), windows, slope, target.speed_mps))
        .collect::<Result<Vec<_>, _>>()?;
    let Some(chosen) = groups.get(target_group) else {
        return Err(FitError::NothingToFit { detail: "no log given".into() });
    };
    let r0 = target.r0.unwrap_or(chosen.r_at_target);
    for g in &mut groups {
        g.oracle_speed_mps = g.fit.speed_at(r0);
    }
    let fs_hz = logs.first().map_or(f64::NAN, |l| l.fs_hz);
    // Within 1 %, as the replay groups a terrain's logs: one IMU's logs differ by its clock.
    if let (Some(first), Some(other)) =
        (logs.first(), logs.iter().find(|l| (l.fs_hz / fs_hz - 1.0).abs() > 0.01))
    {
        return Err(FitError::Rates {
            first: first.name.clone(),
            first_hz: first.fs_hz,
            log: other.name.clone(),
            hz: other.fs_hz,
        });
    }
    let gravity = common_gravity(logs)?;
    if !(0.1..=20.0).contains(&slope) {
        return Err(FitError::NothingToFit {
            detail: format!(
                "the fitted slope d ln r / d ln v is {slope:.3}, outside [0.1, 20]: r hardly grows with speed in these logs, so a speed limit cannot be set from it"
            ),
        });
    }
    Ok(Tuning { r0, slope, slope_source, slope_fit, not_rising_slope, fs_hz, gravity, groups, target_group })
}

/// One group's fit with the common `slope`, from its `members`' pooled steady `windows`; an
/// error says why a group has nothing to fit.
fn group_tune(
    label: &str,
    members: &[&LogWindows],
    windows: &[(f64, f64)],
    slope: f64,
    target_speed_mps: f64,
) -> Result<GroupTune, FitError> {
    let names: Vec<String> = members.iter().map(|l| l.name.clone()).collect();
    let fit = PowerLaw::with_slope(windows, slope).ok_or_else(|| {
        let all: usize = members.iter().map(|l| l.windows_in_all()).sum();
        let why = members.iter().fold(LeftOut::default(), |sum, l| sum.add(l.left_out));
        let rejected: u64 = members.iter().map(|l| l.rejected_speed_samples).sum();
        // The group is named by its logs when it has no label of its own.
        let logs = names.join(", ");
        let group = if logs == label { format!("group {label}") } else { format!("group {label} ({logs})") };
        let overlap = if why.no_speed > 0 && rejected == 0 { " (do the IMU's and the speed's stamps overlap?)" } else { "" };
        FitError::NothingToFit {
            detail: format!(
                "{group}: no straight, steady window with vibration in it, of {all} windows: {}{overlap}; {rejected} speed samples rejected as non-finite",
                why.describe()
            ),
        }
    })?;
    let left_out = members.iter().fold(LeftOut::default(), |sum, l| sum.add(l.left_out));
    Ok(GroupTune {
        label: label.to_owned(),
        logs: names,
        windows: windows.len(),
        left_out,
        set_aside_samples: members.iter().map(|l| l.set_aside_samples).sum(),
        fit,
        oracle_speed_mps: None,
        r_at_target: fit.ratio_at(target_speed_mps),
    })
}

/// The gravity setting every log agrees on.
fn common_gravity(logs: &[LogWindows]) -> Result<Gravity, FitError> {
    let gravities: Vec<Option<Gravity>> =
        logs.iter().map(|l| crate::imu_check::gravity_of(l.mean_az_mps2)).collect();
    match gravities.first().copied().flatten() {
        Some(g) if gravities.iter().all(|o| *o == Some(g)) => Ok(g),
        _ => Err(FitError::NothingToFit {
                detail: "the logs disagree on gravity (some hold it in az, some do not): tune one IMU setting at a time".into(),
        }),
    }
}
