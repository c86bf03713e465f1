//! A run's exposure, from its weighted acceleration sample by sample (ISO 2631-1 §6.3):
//! - the vibration dose value `VDV = (∫ a_w(t)⁴ dt)^¼`, m/s^1.75 (§6.3.2);
//! - the maximum transient vibration value `MTVV`, the largest running r.m.s. with linear
//!   integration over `τ` = 1 s (§6.3.1);
//! - the r.m.s. over the run, the peak, and the crest factor (peak over r.m.s.; the basic
//!   method is held adequate up to 9, §6.2.1).
//!
//! The running r.m.s. starts over after a gap (the samples are not contiguous). Everything
//! is allocated at construction.

/// The running r.m.s.'s integration time, s (ISO 2631-1 §6.3.1 recommends 1 s).
pub const MTVV_TAU_S: f64 = 1.0;

/// Below this r.m.s. a run has no vibration, m/s²: a constant signal, weighted, is rounding
/// (about 1e-30 m/s² at 1 g), and its crest factor would be one of rounding errors.
pub const NO_VIBRATION_MPS2: f64 = 1e-9;

/// What a run's weighted samples add up to.
#[derive(Debug, Clone, PartialEq)]
pub struct Exposure {
    dt_s: f64,
    /// The last `τ·f_s` squared samples, in a ring.
    recent: Vec<f64>,
    /// Their sum, kept by adding and taking away, and summed afresh each time the ring comes
    /// round: O(1) a sample on the control path, with no drift over hours.
    recent_sum: f64,
    next: usize,
    filled: usize,
    fourth_sum: f64,
    square_sum: f64,
    samples: u64,
    peak_mps2: f64,
    mtvv_mps2: Option<f64>,
}

impl Exposure {
    /// An exposure of samples at `fs_hz` (finite, above 0; the caller's meter checked it).
    pub fn new(fs_hz: f64) -> Self {
        let n = ((MTVV_TAU_S * fs_hz).round() as usize).max(1);
        Self {
            dt_s: 1.0 / fs_hz,
            recent: vec![0.0; n],
            recent_sum: 0.0,
            next: 0,
            filled: 0,
            fourth_sum: 0.0,
            square_sum: 0.0,
            samples: 0,
            peak_mps2: 0.0,
            mtvv_mps2: None,
        }
    }

    /// One weighted sample, m/s² (a non-finite one is ignored).
    pub fn push(&mut self, a_mps2: f64) {
        if !a_mps2.is_finite() {
            return;
        }
        let square = a_mps2 * a_mps2;
        self.fourth_sum += square * square;
        self.square_sum += square;
        self.samples += 1;
        self.peak_mps2 = self.peak_mps2.max(a_mps2.abs());
        let full = self.filled == self.recent.len();
        if let Some(slot) = self.recent.get_mut(self.next) {
            // A slot not yet filled since a restart holds what came before the gap.
            let old = if full { *slot } else { 0.0 };
            self.recent_sum += square - old;
            *slot = square;
        }
        self.next = (self.next + 1) % self.recent.len();
        self.filled = (self.filled + 1).min(self.recent.len());
        if self.next == 0 && self.filled == self.recent.len() {
            self.recent_sum = self.recent.iter().sum();
        }
        if self.filled == self.recent.len() {
            let running = (self.recent_sum.max(0.0) / self.recent.len() as f64).sqrt();
            self.mtvv_mps2 = Some(self.mtvv_mps2.map_or(running, |m| m.max(running)));
        }
    }

    /// A gap: the running r.m.s. starts over (the dose and the r.m.s. go on).
    pub fn restart(&mut self) {
        self.filled = 0;
        self.next = 0;
        self.recent_sum = 0.0;
    }

    /// `VDV`, m/s^1.75.
    pub fn vdv(&self) -> f64 {
        (self.fourth_sum * self.dt_s).powf(0.25)
    }

    /// `MTVV`, m/s²; `None` before `τ` of contiguous samples.
    pub fn mtvv_mps2(&self) -> Option<f64> {
        self.mtvv_mps2
    }

    /// The r.m.s. over every sample, m/s² (0 with none).
    pub fn rms_mps2(&self) -> f64 {
        if self.samples == 0 { 0.0 } else { (self.square_sum / self.samples as f64).sqrt() }
    }

    /// The largest |sample|, m/s².
    pub fn peak_mps2(&self) -> f64 {
        self.peak_mps2
    }

    /// Peak over r.m.s. (NaN with no vibration: an r.m.s. under [`NO_VIBRATION_MPS2`], where
    /// the ratio would be one of rounding errors).
    pub fn crest_factor(&self) -> f64 {
        let rms = self.rms_mps2();
        if rms > NO_VIBRATION_MPS2 { self.peak_mps2 / rms } else { f64::NAN }
    }

    /// Seconds of samples taken.
    pub fn duration_s(&self) -> f64 {
        self.samples as f64 * self.dt_s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_sine_has_its_textbook_dose_running_rms_and_crest_factor() {
        // a(t) = A·sin(2πft) over T: ∫a⁴ = 3A⁴T/8, r.m.s. A/√2, peak A, crest √2.
        let (fs, f, amplitude, seconds) = (1000.0, 5.0, 0.8, 20.0);
        let mut e = Exposure::new(fs);
        let n = (fs * seconds) as usize;
        for i in 0..n {
            e.push(amplitude * (2.0 * std::f64::consts::PI * f * i as f64 / fs).sin());
        }
        let vdv = (3.0 * amplitude.powi(4) * seconds / 8.0).powf(0.25);
        assert!((e.vdv() / vdv - 1.0).abs() < 1e-9, "{} vs {vdv}", e.vdv());
        let rms = amplitude / std::f64::consts::SQRT_2;
        assert!((e.rms_mps2() / rms - 1.0).abs() < 1e-9);
        assert!((e.mtvv_mps2().unwrap() / rms - 1.0).abs() < 1e-9);
        assert!((e.crest_factor() - std::f64::consts::SQRT_2).abs() < 1e-6);
        assert!((e.duration_s() - seconds).abs() < 1e-9);
    }

    #[test]
    fn rounding_has_no_crest_factor() {
        let mut e = Exposure::new(100.0);
        for i in 0..300 {
            e.push(if i % 7 == 0 { 3e-30 } else { 1e-30 });
        }
        assert!(e.crest_factor().is_nan());
    }

    #[test]
    fn a_burst_sets_the_mtvv_and_a_gap_restarts_the_running_rms() {
        let mut e = Exposure::new(100.0);
        for _ in 0..300 {
            e.push(0.1);
        }
        // Half a second at 1 m/s², then a gap: the running r.m.s. over 1 s never holds the
        // burst whole with anything but the quiet before it.
        for _ in 0..50 {
            e.push(1.0);
        }
        let burst = ((50.0 * 1.0 + 50.0 * 0.01) / 100.0f64).sqrt();
        assert!((e.mtvv_mps2().unwrap() - burst).abs() < 1e-12);
        e.restart();
        for _ in 0..99 {
            e.push(5.0);
        }
        // 99 samples after the gap: no full second yet, so the MTVV is still the burst's.
        assert!((e.mtvv_mps2().unwrap() - burst).abs() < 1e-12);
        e.push(5.0);
        assert!((e.mtvv_mps2().unwrap() - 5.0).abs() < 1e-12);
    }

    #[test]
    fn the_running_sum_follows_a_sum_taken_afresh() {
        // A slow, obvious oracle: the MTVV from every 1 s stretch summed whole, over hours of
        // samples with bursts a thousand times the quiet and gaps between them.
        let fs = 60.0;
        let mut e = Exposure::new(fs);
        let (mut stretch, mut oracle): (Vec<f64>, f64) = (Vec::new(), 0.0);
        for k in 0..200_000u32 {
            if k % 7919 == 0 {
                e.restart();
                stretch.clear();
            }
            let burst = if k % 1000 < 20 { 1e3 } else { 1.0 };
            let a = burst * (0.37 * f64::from(k)).sin();
            e.push(a);
            stretch.push(a * a);
            if stretch.len() >= 60 {
                let tail = &stretch[stretch.len() - 60..];
                oracle = oracle.max((tail.iter().sum::<f64>() / 60.0).sqrt());
            }
        }
        let mtvv = e.mtvv_mps2().unwrap();
        assert!((mtvv / oracle - 1.0).abs() < 1e-12, "{mtvv} against {oracle}");
    }
}
