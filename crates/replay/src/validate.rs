//! Is the plant real enough to judge a regulator on? Each recorded speed is left out in turn,
//! the plant built from the others plays it at constant speed through the project's meter, and
//! its windows' median measure (`r`, or `a_w` when that is what the regulator reads) and
//! scatter are compared with the held-out recording's.

use lqri_core::ratio::WindowEnd;
use lqri_core::{Measure, MeasureMeter};
use lqri_fit::power_law::PowerLaw;
use serde::Serialize;

use crate::error::ReplayError;
use lqri_core::stats::median;

use crate::ground::{RecordedGround, ln_sd};
use crate::plant::{ReplayPlant, meter_config};

/// A held-out prediction passes within this factor of the recorded median.
pub const WITHIN_FACTOR: f64 = 1.5;
/// The plant's bar: at least this share of held-out speeds within [`WITHIN_FACTOR`].
pub const BAR_SHARE: f64 = 0.8;
/// Fewest windows a plant plays at a constant speed to measure its median: several laps of a
/// short loop, whose windows then fall at other places in it each lap.
pub const MIN_PLAYED_WINDOWS: usize = 300;

/// One recorded speed predicted from the rest of its terrain.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct HeldOut {
    /// The terrain.
    pub terrain: String,
    /// The held-out speed, m/s.
    pub speed_mps: f64,
    /// Its recorded windows.
    pub windows: usize,
    /// The recorded speed the plant played for it, m/s.
    pub from_speed_mps: f64,
    /// Between two remaining speeds (else beyond them, on `slope_beyond`).
    pub interpolated: bool,
    /// The slope used beyond the remaining speeds ([`slope_beyond`]).
    pub slope_beyond: f64,
    /// Median measure the plant gave (`r`, or `a_w` in m/s²: [`Validation::measure`]).
    pub predicted_r_median: f64,
    /// Median measure of the recording.
    pub recorded_r_median: f64,
    /// Predicted over recorded median.
    pub factor: f64,
    /// Standard deviation of the measure's logarithm over the plant's windows.
    pub predicted_ln_r_sd: f64,
    /// The same over the recording's windows.
    pub recorded_ln_r_sd: f64,
    /// `factor` within ×/÷ [`WITHIN_FACTOR`].
    pub within: bool,
}

/// The leave-one-out table and its bar.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Validation {
    /// The measure predicted: `ratio` or `iso2631`.
    pub measure: &'static str,
    /// Every held-out speed of every terrain with at least two.
    pub held_out: Vec<HeldOut>,
    /// Share within the factor, of the held-out speeds and the unpredictable ones.
    pub share_within: f64,
    /// Held-out speeds that could not be predicted: the rest of their terrain was one speed,
    /// and no other terrain had two to give a slope.
    pub unpredictable: usize,
    /// At least [`BAR_SHARE`] within [`WITHIN_FACTOR`] (false with nothing to hold out).
    pub passes: bool,
}

/// The slope the grounds share in `measure` (`d ln m / d ln v` fitted within each ground with
/// two speeds or more), as `lqri tune` fits it, rising or not.
pub fn common_slope(grounds: &[&RecordedGround], measure: Measure) -> Option<f64> {
    let windows: Vec<Vec<(f64, f64)>> = grounds.iter().map(|g| g.windows(measure)).collect();
    let refs: Vec<&[(f64, f64)]> = windows.iter().map(Vec::as_slice).collect();
    PowerLaw::common_slope(&refs).map(|c| c.slope).filter(|s| s.is_finite())
}

/// The slope `ground`'s plant goes beyond its recorded speeds with, in `measure`: with two
/// speeds or more its own, the least-squares line through its speeds' medians (the curve's own
/// points, each speed one point: a fit to the windows leans on the speed with the most of
/// them), since a terrain's own evidence says most of how it shakes; else the slope `others`
/// share. A slope that does not rise is not taken: beyond the recorded speeds it would make the
/// ground rougher the slower the robot drives (the shared snow's total falls from 0.394 to
/// 0.551 m/s, −0.30). Where every slope fitted is such, the measure's default is taken, as
/// `lqri tune` keeps it; with no slope to fit at all, none.
pub fn slope_beyond(
    ground: &RecordedGround,
    others: &[&RecordedGround],
    measure: Measure,
) -> Result<f64, ReplayError> {
    let medians: Vec<(f64, f64)> = ground.speeds.iter().map(|s| (s.speed_mps, s.median(measure))).collect();
    let own = (medians.len() >= 2)
        .then(|| PowerLaw::common_slope(&[&medians]).map(|c| c.slope))
        .flatten()
        .filter(|s| s.is_finite());
    let shared = common_slope(others, measure);
    let rising = |s: &f64| *s > 0.0;
    if let Some(s) = own.filter(rising).or(shared.filter(rising)) {
        return Ok(s);
    }
    if own.is_none() && shared.is_none() {
        return Err(ReplayError::NoSlope);
    }
    Ok(measure.default_slope())
}

/// The windows of `plant` driven at a constant `speed_mps` for `windows` windows, through the
/// robot's meter at the plant's rate, in the measure the plant follows: each window's `r`, or its
/// `a_w` (m/s²). (A plant read in another measure than it follows would not follow its curve.)
pub fn played(plant: &mut ReplayPlant, speed_mps: f64, windows: usize) -> Result<Vec<f64>, ReplayError> {
    let measure = plant.measure();
    let config = meter_config(plant.fs_hz(), measure, plant.aw_factors());
    let mut meter = MeasureMeter::new(&config).map_err(ReplayError::Meter)?;
    plant.start_at(speed_mps);
    let mut out = Vec::with_capacity(windows);
    // A window the meter drops (none on a plant's finite samples) ends the count all the same.
    let mut ended = 0;
    while ended < windows {
        if let Some(end) = meter.push_accel(plant.sample_xyz(speed_mps)) {
            ended += 1;
            if let WindowEnd::Ratio(r) = end {
                out.push(r);
            }
        }
    }
    Ok(out)
}

/// How many windows to play at a speed whose loop is `loop_samples` long: the whole loop once,
/// and at least [`MIN_PLAYED_WINDOWS`].
pub fn windows_to_play(loop_samples: usize, window_samples: usize) -> usize {
    (loop_samples / window_samples.max(1)).max(MIN_PLAYED_WINDOWS)
}

/// The leave-one-out check over `grounds`, of `measure`'s windows.
pub fn leave_one_out(grounds: &[RecordedGround], measure: Measure) -> Result<Validation, ReplayError> {
    let (mut held_out, mut unpredictable) = (Vec::new(), 0);
    for (g, ground) in grounds.iter().enumerate() {
        if ground.speeds.len() < 2 {
            continue;
        }
        for (i, held) in ground.speeds.iter().enumerate() {
            let rest = ground.without(i);
            let others: Vec<&RecordedGround> =
                grounds.iter().enumerate().filter(|(j, _)| *j != g).map(|(_, x)| x).collect();
            let Ok(slope) = slope_beyond(&rest, &others, measure) else {
                unpredictable += 1;
                continue;
            };
            let mut plant = ReplayPlant::new(&rest, measure, slope, 0)?;
            let from = plant.nearest(held.speed_mps);
            let n = windows_to_play(plant.loop_samples(from), rest.window_samples);
            let predicted = played(&mut plant, held.speed_mps, n)?;
            let recorded = held.values(measure);
            let (p, r) = (median(predicted.iter().copied()), median(recorded.iter().copied()));
            let factor = p / r;
            held_out.push(HeldOut {
                terrain: ground.label.clone(),
                speed_mps: held.speed_mps,
                windows: held.windows(),
                from_speed_mps: rest.speeds.get(from).map_or(f64::NAN, |s| s.speed_mps),
                interpolated: plant.curve().inside(held.speed_mps),
                slope_beyond: slope,
                predicted_r_median: p,
                recorded_r_median: r,
                factor,
                predicted_ln_r_sd: ln_sd(&predicted),
                recorded_ln_r_sd: ln_sd(recorded),
                within: (1.0 / WITHIN_FACTOR..=WITHIN_FACTOR).contains(&factor),
            });
        }
    }
    // A speed that could not be predicted counts against the plant, not out of the count.
    let within = held_out.iter().filter(|h| h.within).count();
    let tried = held_out.len() + unpredictable;
    let share_within = if tried == 0 { 0.0 } else { within as f64 / tried as f64 };
    Ok(Validation {
        measure: measure.as_str(),
        passes: !held_out.is_empty() && share_within >= BAR_SHARE,
        share_within,
        unpredictable,
        held_out,
    })
}
