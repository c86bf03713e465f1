//! The IMU's rate against the configured one, block after block.

/// Compares the IMU's measured rate with the configured `ratio.fs_hz` over each block of at
/// least 200 samples and 2 s: the ratio's windows count samples, so a wrong rate mislabels
/// frequencies. A mismatch is told when it begins and again when the rate moves by more than
/// 20 % from the one told (a flood of messages is told once, not once a block); a rate back
/// within 5 % clears it, so a later change is told again. (It was checked once, at start.)
/// A silence longer than the IMU's watchdog (`watchdog.imu_timeout_s`) starts the block again:
/// it is an outage the watchdog tells, not a rate (3 s without an IMU at 100 Hz read as
/// 39.9 Hz, and the node said to set `fs_hz` to it).
#[derive(Debug)]
pub(super) struct RateCheck {
    pub(super) fs_hz: f64,
    pub(super) silence_s: f64,
    first: Option<f64>,
    count: u64,
    last: f64,
    /// The mismatched rate last told, while the mismatch lasts.
    pub(super) told_hz: Option<f64>,
}

impl RateCheck {
    /// Samples and seconds a block needs at least.
    const BLOCK_SAMPLES: u64 = 200;
    const BLOCK_S: f64 = 2.0;

    pub(super) fn new(fs_hz: f64, silence_s: f64) -> Self {
        Self { fs_hz, silence_s, first: None, count: 0, last: 0.0, told_hz: None }
    }

    pub(super) fn push(&mut self, t: f64) {
        if !t.is_finite() {
            return;
        }
        if self.first.is_some() && t - self.last > self.silence_s {
            (self.first, self.count) = (None, 0);
        }
        self.first.get_or_insert(t);
        self.count += 1;
        self.last = t;
    }

    /// `(measured, configured)` at the end of a block, if they differ by more than 5 % and
    /// that was not told yet.
    pub(super) fn check(&mut self) -> Option<(f64, f64)> {
        let first = self.first?;
        if self.count < Self::BLOCK_SAMPLES || self.last - first < Self::BLOCK_S {
            return None;
        }
        let measured = (self.count - 1) as f64 / (self.last - first);
        (self.first, self.count) = (None, 0);
        if (measured / self.fs_hz - 1.0).abs() <= 0.05 {
            self.told_hz = None;
            return None;
        }
        if self.told_hz.is_some_and(|told| (measured / told - 1.0).abs() <= 0.2) {
            return None;
        }
        self.told_hz = Some(measured);
        Some((measured, self.fs_hz))
    }
}

#[cfg(test)]
mod tests {
    use super::RateCheck;

    fn fed(check: &mut RateCheck, from_s: f64, hz: f64, n: u32) -> Option<(f64, f64)> {
        let mut told = None;
        for i in 0..n {
            check.push(from_s + f64::from(i) / hz);
            told = told.or(check.check());
        }
        told
    }

    #[test]
    fn a_silence_is_not_a_rate_and_a_wrong_rate_is_told() {
        let mut check = RateCheck::new(100.0, 0.5);
        assert_eq!(fed(&mut check, 0.0, 100.0, 150), None);
        // 3 s of silence, then 100 Hz again: no block spans the silence.
        assert_eq!(fed(&mut check, 4.5, 100.0, 600), None);
        // A real 50 Hz IMU is told.
        let told = fed(&mut check, 20.0, 50.0, 300).map(|(m, _)| m);
        assert!(told.is_some_and(|m| (m - 50.0).abs() < 0.5), "{told:?}");
    }
}
