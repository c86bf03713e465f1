//! How far the mean of the recent windows' `ln(r/r0)` lies from their median, measured while
//! the scale-free law is at rest and held through its transients.
//!
//! The law balances the mean of `ln(r/r0)`; the oracle is defined by the median of `r`. On
//! ground whose `ln r` is skewed the two part: real asphalt is skewed to the rough side (its
//! mean 0.09 above the median at 0.787 m/s) and the law drove 10 % slow; real ice in `a_w` to
//! the smooth side (0.045 below) and it drove 6 % fast. Taking this offset off each window
//! balances the median instead. It is measured on each window's ground part, `ln(r/r0)` less
//! `s·ln V` (the part the law's own limit puts there): in a start the climb, and at rest the
//! limit's wander, would otherwise hide the ground's skew (real asphalt at 0.787 m/s: 33 of 40
//! runs within 10 % of the oracle's time on `ln(r/r0)` itself, 38 on its ground part). It is
//! measured over the windows so far once there are [`SKEW_FIRST_WINDOWS`], then over the last
//! [`SKEW_WINDOWS`], and only at rest (the mean of their `ln(r/r0)` within half the ground's
//! scatter of the offset in use): in a start or a change of ground the offset is held, which
//! leaves the law's recursion as it was, its transients with it; only its resting point moves
//! (docs/REGULATOR.md).

/// Windows the offset is measured over.
pub const SKEW_WINDOWS: usize = 32;
/// Windows the offset is first measured over, from a start: a 50 m run at 0.8 m/s is 63
/// windows, and waiting for the whole ring left it balancing the mean for half of them
/// (real asphalt at 0.787 m/s: 25 of 40 runs within 10 % of the oracle's time, 29 with 12).
pub const SKEW_FIRST_WINDOWS: usize = 12;
/// At rest: the ring's mean within this many of the ground's scatter `σ` of the offset.
pub const SKEW_REST_SIGMAS: f64 = 0.5;
/// The offset's bound, in `ln r` (a factor of 1.65 in `r`).
pub const SKEW_CAP: f64 = 0.5;
/// The share of the way a measurement at rest moves the offset: a smoothing of its noise
/// (0.3 took it too slowly to asphalt's offset: 37 of 40 runs where 0.6 gives 38).
pub const SKEW_STEP: f64 = 0.6;
/// The scatter below which `σ` is taken as this, for the rest band (a ground that gives one
/// value every window has no scatter, and the band must not close).
const MIN_SIGMA: f64 = 0.05;

/// The last [`SKEW_WINDOWS`] values of `ln(r/r0)` and of their ground parts, in rings, and
/// the offset (no allocation).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Skew {
    recent: [f64; SKEW_WINDOWS],
    ground: [f64; SKEW_WINDOWS],
    len: usize,
    next: usize,
    offset: f64,
}

impl Skew {
    pub(crate) const EMPTY: Self =
        Self { recent: [0.0; SKEW_WINDOWS], ground: [0.0; SKEW_WINDOWS], len: 0, next: 0, offset: 0.0 };

    /// Mean less median of the windows' ground parts at rest, as far as measured (0 at first).
    pub(crate) fn offset(&self) -> f64 {
        self.offset
    }

    /// One more window's `ln(r/r0)`, `y`, and its ground part (`y` less `s·ln V`, the limit
    /// it was driven under), with the ground's scatter `sigma` now.
    pub(crate) fn push(&mut self, y: f64, ground: f64, sigma: f64) {
        if let (Some(slot), Some(part)) = (self.recent.get_mut(self.next), self.ground.get_mut(self.next)) {
            *slot = y;
            *part = ground;
        }
        self.next = (self.next + 1) % SKEW_WINDOWS;
        self.len = (self.len + 1).min(SKEW_WINDOWS);
        if self.len < SKEW_FIRST_WINDOWS {
            return;
        }
        // Until the ring is full its first `len` slots hold the windows so far.
        let n = self.len;
        let (Some(recent), Some(ground)) = (self.recent.get(..n), self.ground.get(..n)) else { return };
        // At rest: the windows' own mean, which the law brings to the offset, is near it.
        let rest = recent.iter().sum::<f64>() / n as f64;
        if (rest - self.offset).abs() > SKEW_REST_SIGMAS * sigma.max(MIN_SIGMA) {
            return;
        }
        let mut sorted = self.ground;
        let Some(held) = sorted.get_mut(..n) else { return };
        let mean = ground.iter().sum::<f64>() / n as f64;
        held.sort_unstable_by(f64::total_cmp);
        let (Some(a), Some(b)) = (held.get(n / 2), held.get((n - 1) / 2)) else {
            return;
        };
        let measured = (mean - 0.5 * (a + b)).clamp(-SKEW_CAP, SKEW_CAP);
        self.offset += SKEW_STEP * (measured - self.offset);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The mean less the median of the last `n` of `values`, the slow obvious way.
    fn mean_less_median_of_last(values: &[f64], n: usize) -> f64 {
        let mut last: Vec<f64> = values.iter().rev().take(n).copied().collect();
        let mean = last.iter().sum::<f64>() / last.len() as f64;
        last.sort_by(f64::total_cmp);
        mean - 0.5 * (last[(n - 1) / 2] + last[n / 2])
    }

    /// A skewed stationary series: most windows a little below 0, one in eight far above.
    fn skewed(i: usize) -> f64 {
        if i % 8 == 0 { 1.4 } else { -0.2 + 0.01 * (i % 3) as f64 }
    }

    #[test]
    fn at_rest_it_finds_the_mean_less_the_median() {
        let mut s = Skew::EMPTY;
        let mut ring = Vec::new();
        for i in 0..400 {
            // The law at rest on this ground balances y less the offset: its mean sits there.
            let y = skewed(i) + s.offset();
            ring.push(y);
            s.push(y, y, 0.5);
        }
        let want = mean_less_median_of_last(&ring, SKEW_WINDOWS);
        assert!((s.offset() - want).abs() < 0.01, "{} against {want}", s.offset());
        assert!(s.offset() > 0.1, "skewed to the rough side: {}", s.offset());
    }

    #[test]
    fn it_is_first_measured_over_the_first_windows() {
        let mut s = Skew::EMPTY;
        for i in 0..SKEW_FIRST_WINDOWS - 1 {
            s.push(skewed(i), skewed(i), 0.5);
        }
        assert_eq!(s.offset(), 0.0, "too few windows yet");
        s.push(skewed(SKEW_FIRST_WINDOWS - 1), skewed(SKEW_FIRST_WINDOWS - 1), 0.5);
        // Twelve windows: 1.4 twice, the rest about −0.2; the mean lies above the median.
        let held: Vec<f64> = (0..SKEW_FIRST_WINDOWS).map(skewed).collect();
        let want = SKEW_STEP * mean_less_median_of_last(&held, SKEW_FIRST_WINDOWS);
        assert!((s.offset() - want).abs() < 1e-12, "{} against {want}", s.offset());
    }

    #[test]
    fn through_a_transient_it_holds() {
        let mut s = Skew::EMPTY;
        for i in 0..200 {
            s.push(skewed(i), skewed(i), 0.5);
        }
        let held = s.offset();
        // A start from far below the set point: y climbs from -2 to 0 over 64 windows.
        for i in 0..64 {
            let y = -2.0 + 2.0 * i as f64 / 64.0;
            s.push(y, y, 0.5);
        }
        assert_eq!(s.offset(), held, "the transient's mean is far from the offset");
        // Bounded whatever the ground.
        let mut s = Skew::EMPTY;
        for i in 0..400 {
            let y = if i % 4 == 0 { 9.0 } else { 0.0 };
            s.push(y, y, 5.0);
        }
        assert!(s.offset() <= SKEW_CAP + 1e-12);
    }

    #[test]
    fn the_limits_own_wander_does_not_hide_the_grounds_skew() {
        // At rest, the limit dips by 0.3 in ln V one window in six (as after a lone bump),
        // which moves y by s·ln V (s = 2): skewed to the smooth side by the law itself. The
        // offset is measured on what is left, the ground's own skew.
        let s_slope = 2.0;
        let mut s = Skew::EMPTY;
        let mut ground = Vec::new();
        for i in 0..400 {
            let ln_v = if i % 6 == 1 { -0.3 } else { 0.0 };
            let part = skewed(i) + s.offset();
            ground.push(part);
            s.push(part + s_slope * ln_v, part, 0.5);
        }
        let want = mean_less_median_of_last(&ground, SKEW_WINDOWS);
        assert!((s.offset() - want).abs() < 0.01, "{} against {want}", s.offset());
    }
}
