//! The replay plant: for the speed driven, the next IMU sample of real recorded ground.
//!
//! The mapping (docs/REPLAY.md says why this one): at speed `v` the plant plays the recorded
//! speed nearest to `v` (in `ln v`), its stretches one after the other in recorded order, with
//! the vibration (the sample minus the recordings' mean, gravity) scaled by `k`, so that the
//! measure the regulator reads has the [`MedianCurve`]'s median `m̃(v)` there. `a_w` is linear
//! in the vibration: `k = m̃(v) / m̂ᵢ`. `r` is the share of a window's power at or above 5 Hz,
//! gravity's DC included, and that DC is almost all of the power, so `r` scales with `k²`:
//! `k = √(m̃(v) / m̂ᵢ)`. `m̂ᵢ` is the median of that speed's loop as the meter reads it played
//! (its windows fall elsewhere than the recording's did): at a recorded speed the plant's median
//! is the recording's, and where the plant moves from one recorded speed to the next its median
//! does not step. Each window keeps its real spectrum and its real scatter about the median.

use lqri_core::ratio::{RatioConfig, WindowEnd};
use lqri_core::{Measure, MeasureMeter};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::curve::MedianCurve;
use crate::error::ReplayError;
use crate::ground::RecordedGround;

/// Length of a cross-fade, s: where two stretches of a recording are joined (baked into the
/// plant's loop of each speed), and where the plant moves from one recorded speed to another.
pub const FADE_S: f64 = 0.1;
/// Slowest speed the plant scales for, m/s (`lqri tune`'s slowest driving speed): below it the
/// ground of this speed plays, since standing still is not ground and a scale of 0 would give
/// a sensor that never changes.
pub const MIN_DRIVING_MPS: f64 = lqri_fit::observe::MIN_SPEED_MPS;
/// How much nearer (in `ln v`) another recorded speed must be before the plant moves to it:
/// a speed wavering about the midpoint does not flip between two recordings.
const SWITCH_MARGIN_LN: f64 = 0.02;
/// Window starts per window length at which a loop's played median is taken: every place a
/// run's windows can fall in the loop, to a tenth of a window.
const MEDIAN_PHASES: usize = 10;

/// A cross-fade from one recorded speed's loop to the current one, under way.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Fade {
    from: usize,
    done: usize,
}

/// Real ground as a plant. Deterministic: a pure function of the ground, the measure, the slope
/// and the seed, and of the speeds asked for.
#[derive(Debug, Clone, PartialEq)]
pub struct ReplayPlant {
    fs_hz: f64,
    gravity_mps2: f64,
    /// Per recorded speed: its vibration, stretches joined by cross-fades into one loop.
    loops: Vec<Vec<f64>>,
    /// With the vector sum: per recorded speed, its x and y, joined the same way (sample for
    /// sample beside `loops`), and their means over the ground (else empty).
    horizontal: Vec<[Vec<f64>; 2]>,
    horizontal_mean_mps2: [f64; 2],
    aw_factors: Option<[f64; 3]>,
    ln_speed: Vec<f64>,
    /// Per recorded speed: the logarithm of its loop's median measure, played as it is.
    ln_played: Vec<f64>,
    /// The measure whose median curve it follows.
    measure: Measure,
    /// `r` is a power (`k²`), `a_w` an amplitude (`k`).
    power: f64,
    curve: MedianCurve,
    cursor: Vec<usize>,
    current: usize,
    fade: Option<Fade>,
    fade_samples: usize,
}

impl ReplayPlant {
    /// The plant of `ground` following the median of `measure`, with `slope_beyond` (in
    /// `measure`) past its recorded speeds; `seed` picks where in each recorded speed's loop the
    /// replay starts.
    pub fn new(
        ground: &RecordedGround,
        measure: Measure,
        slope_beyond: f64,
        seed: u64,
    ) -> Result<Self, ReplayError> {
        let gravity_mps2 = ground.gravity_mps2();
        let fade_samples = ((FADE_S * ground.fs_hz).round() as usize).max(1);
        let loops: Vec<Vec<f64>> = ground
            .speeds
            .iter()
            .map(|s| {
                let centred: Vec<Vec<f64>> =
                    s.stretches.iter().map(|st| st.iter().map(|a| a - gravity_mps2).collect()).collect();
                joined_loop(&centred, fade_samples)
            })
            .collect();
        let horizontal_mean_mps2 = horizontal_means(ground);
        let horizontal = horizontal_loops(ground, fade_samples);
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let cursor = loops.iter().map(|l| rng.random_range(0..l.len().max(1))).collect();
        let mut plant = Self {
            fs_hz: ground.fs_hz,
            gravity_mps2,
            loops,
            horizontal,
            horizontal_mean_mps2,
            aw_factors: ground.aw_factors,
            ln_speed: ground.speeds.iter().map(|s| s.speed_mps.ln()).collect(),
            ln_played: Vec::new(),
            measure,
            power: match measure {
                Measure::Ratio => 2.0,
                Measure::Iso2631 => 1.0,
            },
            curve: MedianCurve::of(ground, measure, slope_beyond),
            cursor,
            current: 0,
            fade: None,
            fade_samples,
        };
        let config = meter_config(ground.fs_hz, measure, ground.aw_factors);
        plant.ln_played = (ground.speeds.iter().enumerate())
            .map(|(i, s)| {
                let m = plant.loop_median(i, &config)?;
                // A loop the meter reads no window of keeps the recording's median.
                Ok(if m > 0.0 { m } else { s.median(measure) }.ln())
            })
            .collect::<Result<_, ReplayError>>()?;
        Ok(plant)
    }

    /// Median `measure` of loop `index` played as it is (`k = 1`), over a window starting at
    /// every [`MEDIAN_PHASES`]-th of a window around it, the loop's end wrapping to its start as a
    /// run's windows do (0 without a window).
    fn loop_median(&self, index: usize, config: &RatioConfig) -> Result<f64, ReplayError> {
        // The meter's own window, so that each window pushed is one start's.
        let window = config.window_samples();
        let Some(l) = self.loops.get(index).filter(|l| l.len() >= window && window > 0) else {
            return Ok(0.0);
        };
        let [mx, my] = self.horizontal_mean_mps2;
        let xy = |axis: usize, at: usize| self.horizontal_at(index, axis, at);
        // One meter: its windows are the pushed samples, one window's worth per start, and a
        // window's measure is of its own samples alone.
        let mut meter = MeasureMeter::new(config).map_err(ReplayError::Meter)?;
        let hop = (window / MEDIAN_PHASES).max(1);
        let mut values = Vec::with_capacity(l.len() / hop + 1);
        for start in (0..l.len()).step_by(hop) {
            for (at, z) in
                (start..start + window).map(|j| j % l.len()).filter_map(|at| Some((at, *l.get(at)?)))
            {
                let sample = [mx + xy(0, at), my + xy(1, at), self.gravity_mps2 + z];
                if let Some(WindowEnd::Ratio(m)) = meter.push_accel(sample) {
                    values.push(m);
                }
            }
        }
        Ok(if values.is_empty() { 0.0 } else { lqri_core::stats::median(values.iter().copied()) })
    }

    /// The IMU's sampling rate, Hz: one [`Self::sample`] per period.
    pub fn fs_hz(&self) -> f64 {
        self.fs_hz
    }

    /// The measure it follows.
    pub fn measure(&self) -> Measure {
        self.measure
    }

    /// Its median curve.
    pub fn curve(&self) -> &MedianCurve {
        &self.curve
    }

    /// Samples in recorded speed `index`'s loop (0 if there is none).
    pub fn loop_samples(&self, index: usize) -> usize {
        self.loops.get(index).map_or(0, Vec::len)
    }

    /// The recorded speed the plant plays at `speed_mps`, from scratch (no hysteresis).
    pub fn nearest(&self, speed_mps: f64) -> usize {
        let x = speed_mps.abs().max(MIN_DRIVING_MPS).ln();
        let distance = |l: &f64| (l - x).abs();
        (self.ln_speed.iter().enumerate())
            .min_by(|a, b| distance(a.1).total_cmp(&distance(b.1)))
            .map_or(0, |(i, _)| i)
    }

    /// Starts at recorded speed `index` with no fade (for a run that starts at a speed).
    pub fn start_at(&mut self, speed_mps: f64) {
        self.current = self.nearest(speed_mps);
        self.fade = None;
    }

    /// The next vertical acceleration sample, m/s² (gravity included), with the robot at
    /// `speed_mps` (its magnitude counts; a non-finite speed counts as standing).
    pub fn sample(&mut self, speed_mps: f64) -> f64 {
        self.sample_xyz(speed_mps)[2]
    }

    /// The vector sum's factors, when its ground was read for it: it plays x and y too.
    pub fn aw_factors(&self) -> Option<[f64; 3]> {
        self.aw_factors
    }

    /// The next sample of x, y and z, m/s², with the robot at `speed_mps`: x and y (0 unless
    /// [`Self::aw_factors`] says the ground has them) from the same instant of the same
    /// recording as z, scaled by the same factor (the curve of the measure it follows:
    /// docs/REPLAY.md).
    pub fn sample_xyz(&mut self, speed_mps: f64) -> [f64; 3] {
        let v = if speed_mps.is_finite() { speed_mps.abs() } else { 0.0 }.max(MIN_DRIVING_MPS);
        self.follow(v);
        let ln_m = self.curve.ln_at(v);
        let mut vibration = self.next_of(self.current, ln_m);
        if let Some(mut fade) = self.fade {
            // Equal power: the two loops are unrelated signals.
            let x = (fade.done as f64 + 0.5) / self.fade_samples as f64;
            let (out, inn) = ((0.5 * std::f64::consts::PI * x).cos(), (0.5 * std::f64::consts::PI * x).sin());
            let from = self.next_of(fade.from, ln_m);
            for (v, f) in vibration.iter_mut().zip(from) {
                *v = inn * *v + out * f;
            }
            fade.done += 1;
            self.fade = (fade.done < self.fade_samples).then_some(fade);
        }
        let [mx, my] = self.horizontal_mean_mps2;
        [mx + vibration[0], my + vibration[1], self.gravity_mps2 + vibration[2]]
    }

    /// Moves to another recorded speed when it is nearer by the margin.
    fn follow(&mut self, v: f64) {
        let best = self.nearest(v);
        let (Some(here), Some(there)) = (self.ln_speed.get(self.current), self.ln_speed.get(best)) else {
            return;
        };
        let x = v.ln();
        if best != self.current && (here - x).abs() - (there - x).abs() > SWITCH_MARGIN_LN {
            self.fade = Some(Fade { from: self.current, done: 0 });
            self.current = best;
        }
    }

    /// Loop `index`'s next sample of x, y and z (x and y 0 without them), scaled from its
    /// played median to `ln_m`.
    fn next_of(&mut self, index: usize, ln_m: f64) -> [f64; 3] {
        let (Some(l), Some(c), Some(&own)) =
            (self.loops.get(index), self.cursor.get_mut(index), self.ln_played.get(index))
        else {
            return [0.0; 3];
        };
        let at = *c;
        let Some(&a) = l.get(at) else { return [0.0; 3] };
        *c = (*c + 1) % l.len();
        let k = ((ln_m - own) / self.power).exp();
        if !k.is_finite() {
            return [0.0; 3];
        }
        [k * self.horizontal_at(index, 0, at), k * self.horizontal_at(index, 1, at), k * a]
    }

    /// Loop `index`'s sample `at` of horizontal `axis` (0: x, 1: y), less its mean; 0 without
    /// the vector sum's axes.
    fn horizontal_at(&self, index: usize, axis: usize, at: usize) -> f64 {
        (self.horizontal.get(index).and_then(|h| h.get(axis)).and_then(|l| l.get(at)).copied()).unwrap_or(0.0)
    }
}

/// The meter's settings for `measure` at `fs_hz`. A ground read for the vector sum
/// (`aw_factors`) is measured in `a_w` over its three axes, as the node measures it; in `r` it is
/// measured on z alone, so that its `r` is the plant's own.
pub fn meter_config(fs_hz: f64, measure: Measure, aw_factors: Option<[f64; 3]>) -> RatioConfig {
    let mut config = RatioConfig { fs_hz, measure, ..RatioConfig::default() };
    if let Some(k) = aw_factors.filter(|_| measure == Measure::Iso2631) {
        config.aw_axes = lqri_core::comfort::AwAxes::VectorSum;
        config.aw_factors = k;
    }
    config
}

/// The mean x and y over every kept sample of `ground` (0 without them): a tilted IMU's share
/// of gravity, put back as it was recorded.
fn horizontal_means(ground: &RecordedGround) -> [f64; 2] {
    let (mut sum, mut n) = ([0.0; 2], 0usize);
    for xy in ground.speeds.iter().flat_map(|s| s.horizontal.iter().flatten()) {
        sum[0] += xy[0];
        sum[1] += xy[1];
        n += 1;
    }
    if n == 0 { [0.0; 2] } else { sum.map(|s| s / n as f64) }
}

/// With the vector sum, each recorded speed's x and y loops. Each stretch is centred on its own
/// mean: a tilt differs from run to run and heading to heading (snow's runs by up to 1.9 m/s²
/// in x), and Wd, flat below 2 Hz, would read each join between two tilts as a step of
/// vibration the recordings never had. The ground's mean is put back as one offset.
fn horizontal_loops(ground: &RecordedGround, fade: usize) -> Vec<[Vec<f64>; 2]> {
    if ground.aw_factors.is_none() {
        return Vec::new();
    }
    let axis = |stretches: &[Vec<[f64; 2]>], pick: fn(&[f64; 2]) -> f64| {
        let each: Vec<Vec<f64>> = stretches.iter().map(|st| st.iter().map(pick).collect()).collect();
        centred_loop(each, fade)
    };
    ground.speeds.iter().map(|s| [axis(&s.horizontal, |xy| xy[0]), axis(&s.horizontal, |xy| xy[1])]).collect()
}

/// The stretches, each less its own mean, joined into one loop.
fn centred_loop(mut stretches: Vec<Vec<f64>>, fade: usize) -> Vec<f64> {
    for st in &mut stretches {
        let mean = st.iter().sum::<f64>() / st.len().max(1) as f64;
        st.iter_mut().for_each(|a| *a -= mean);
    }
    joined_loop(&stretches, fade)
}

/// The stretches joined into one loop: each join (and the loop's own, last to first) is an
/// equal-power cross-fade of `fade` samples, the end of one stretch into the start of the next,
/// so no step is left anywhere for the meter to read as vibration. A stretch too short to fade
/// is taken whole.
fn joined_loop(stretches: &[Vec<f64>], fade: usize) -> Vec<f64> {
    let usable: Vec<&[f64]> = stretches.iter().filter(|s| s.len() > 2 * fade).map(Vec::as_slice).collect();
    let Some(&last) = usable.last() else {
        return stretches.iter().flatten().copied().collect();
    };
    let mut out = Vec::with_capacity(usable.iter().map(|s| s.len()).sum());
    let mut before = last;
    for &s in &usable {
        // Every usable stretch is longer than two fades.
        let (tail, (head, body)) = (before.split_at(before.len() - fade).1, s.split_at(fade));
        for (j, (a, b)) in tail.iter().zip(head).enumerate() {
            let w = 0.5 * std::f64::consts::PI * (j as f64 + 0.5) / fade as f64;
            out.push(w.cos() * a + w.sin() * b);
        }
        out.extend_from_slice(body.split_at(body.len() - fade).0);
        before = s;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stretches_at_different_tilts_join_without_a_step() {
        // Two stretches of a horizontal axis 2 m/s² apart (two runs, two tilts), each with a
        // little vibration: the loop is the vibration alone, with no step at either join.
        let wiggle = |offset: f64| (0..100).map(|i| offset + 0.05 * (f64::from(i) * 0.7).sin()).collect();
        let l = centred_loop(vec![wiggle(1.0), wiggle(3.0)], 10);
        assert!(
            l.iter().all(|a| a.abs() < 0.15),
            "{:?}",
            l.iter().copied().fold(0.0, |m: f64, a| m.max(a.abs()))
        );
    }

    #[test]
    fn a_single_stretch_loops_without_a_step() {
        // A ramp: its end and its start differ by 1; the loop fades one into the other.
        let ramp: Vec<f64> = (0..100).map(|i| f64::from(i) / 99.0).collect();
        let l = joined_loop(&[ramp], 10);
        assert_eq!(l.len(), 90);
        let steps: Vec<f64> = l.windows(2).map(|w| (w[1] - w[0]).abs()).collect();
        let largest = steps.iter().copied().fold(0.0, f64::max);
        // Inside the stretch a step is 1/99; across the fade at most a few of them.
        assert!(largest < 0.2, "largest step {largest}");
        assert!((l[0] - l[l.len() - 1]).abs() < 0.2);
    }
}
