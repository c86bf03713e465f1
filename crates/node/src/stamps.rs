//! A sender's stamps on the node's clock. The core needs one clock for samples and ticks (the
//! watchdog compares them); the stamps keep the samples' true spacing, which the arrival times
//! blur. What is not fresh data must not look fresh: a stamp repeated or going back is the
//! time the last one was mapped to (the controller rejects it), and a sender's clock that goes
//! back for good (a driver restarted) is believed only once its stamps have advanced again for
//! [`StampMapper::RESET_S`] (a driver replaying cached messages never gets there).

/// Maps a sender's stamps onto the node's clock. The offset follows the least delayed
/// messages: it drops at once to a smaller `arrival − stamp` and creeps up towards a larger one
/// by 1 % a message (so a sender's clock that drifts is followed within about a hundred
/// messages); it is re-learnt when the sender's clock jumps ahead by more than
/// [`StampMapper::JUMP_S`], or back (after [`StampMapper::RESET_S`] of advancing stamps). A
/// mapped time is never later than the arrival.
#[derive(Debug, Clone, Copy, Default)]
pub struct StampMapper {
    offset_s: Option<f64>,
    /// The last stamp taken and the time it was mapped to.
    last: Option<(f64, f64)>,
    /// After a jump back: the first stamp since and the latest, while they advance.
    probation: Option<(f64, f64)>,
}

impl StampMapper {
    /// A stamp this far from its arrival (after the offset) means the sender's clock jumped.
    pub const JUMP_S: f64 = 1.0;
    /// How long a sender's stamps must advance after a jump back before the new clock is
    /// believed, s. A pair of cached messages replayed in turn, or any loop shorter than this,
    /// never is.
    pub const RESET_S: f64 = 2.0;

    /// The node-clock time of a message stamped `stamp_s` that arrived at `arrival_s`. A zero
    /// or non-finite stamp (a sender that does not stamp) gives the arrival time. A stamp that
    /// does not advance past the last one taken gives the time the last one was mapped to, so
    /// that the controller rejects it as not new.
    pub fn map(&mut self, stamp_s: f64, arrival_s: f64) -> f64 {
        if !(stamp_s.is_finite() && stamp_s > 0.0) {
            return arrival_s;
        }
        if let Some((last_stamp, last_mapped)) = self.last
            && stamp_s <= last_stamp
        {
            // A repeat, a small step back, or a clock gone back: stale unless the new clock has
            // advanced for long enough.
            if last_stamp - stamp_s <= Self::JUMP_S || !self.advanced_since_jump(stamp_s) {
                return last_mapped;
            }
            self.offset_s = None;
        }
        self.probation = None;
        let lag = arrival_s - stamp_s;
        let offset = match self.offset_s {
            Some(o) if (lag - o).abs() <= Self::JUMP_S => {
                if lag < o {
                    lag
                } else {
                    o + 0.01 * (lag - o)
                }
            }
            _ => lag,
        };
        self.offset_s = Some(offset);
        let mapped = (stamp_s + offset).min(arrival_s);
        self.last = Some((stamp_s, mapped));
        mapped
    }

    /// A stamp far behind the last one taken: whether the stamps since the jump have advanced,
    /// one after another, for [`StampMapper::RESET_S`]. One that does not advance starts the
    /// count again.
    fn advanced_since_jump(&mut self, stamp_s: f64) -> bool {
        match self.probation {
            Some((first, latest)) if stamp_s > latest => {
                self.probation = Some((first, stamp_s));
                stamp_s - first >= Self::RESET_S
            }
            _ => {
                self.probation = Some((stamp_s, stamp_s));
                false
            }
        }
    }
}

/// Times for messages that carry no stamp, on the node's clock. Several that arrive in one
/// step share its time, and the controller would reject all but the first as not new (at
/// 100 Hz, 226 of 1400 samples and all but one window in 34). They are laid out instead one
/// sender's period after the last, kept within a period of their arrival (a sender a little
/// faster or slower than configured is followed, not left behind), and after the last one laid
/// out.
#[derive(Debug, Clone, Copy)]
pub struct Unstamped {
    period_s: f64,
    last_s: Option<f64>,
}

impl Unstamped {
    /// For a sender of `rate_hz` (the configured IMU rate).
    pub fn new(rate_hz: f64) -> Self {
        Self { period_s: 1.0 / rate_hz, last_s: None }
    }

    /// The time of the `k`-th (from 0) of `n` unstamped messages that arrived by `arrival_s`.
    pub fn time(&mut self, arrival_s: f64, k: usize, n: usize) -> f64 {
        let n = n.max(k + 1);
        let latest = arrival_s - (n - 1 - k) as f64 * self.period_s;
        let t = match self.last_s {
            None => latest,
            Some(last) => {
                let t = (last + self.period_s).clamp(latest - self.period_s, latest);
                // Come faster than the period: shared out between the last and the arrival.
                if t > last { t } else { last + (arrival_s - last) / (n - k) as f64 }
            }
        };
        self.last_s = Some(t);
        t
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stamps_keep_their_spacing_on_the_node_clock() {
        let mut m = StampMapper::default();
        // Sender clock 1000 s ahead; arrivals delayed by 1–3 ms of jitter.
        let arrivals = [0.003, 0.011, 0.021, 0.032, 0.041];
        let mapped: Vec<f64> =
            arrivals.iter().enumerate().map(|(i, a)| m.map(1000.0 + 0.01 * i as f64, *a)).collect();
        // After the least delayed message (the 2nd, 1 ms) the spacing stays within 1 % of
        // the jitter of 10 ms.
        for pair in mapped[1..].windows(2) {
            assert!((pair[1] - pair[0] - 0.01).abs() < 1e-4, "{mapped:?}");
        }
        assert!(mapped.iter().zip(&arrivals).all(|(t, a)| t <= a));
        // A clock jump ahead re-learns the offset; an unstamped message keeps its arrival time.
        assert!((m.map(5000.0, 0.05) - 0.05).abs() < 1e-12);
        assert_eq!(m.map(0.0, 0.06), 0.06);
    }

    #[test]
    fn a_message_republished_with_the_same_stamp_never_looks_new() {
        // A sender stuck on one message: its mapped time must not advance, or the watchdog
        // would take it for fresh data (the offset's re-learning once made it so every 1.4 s).
        let mut m = StampMapper::default();
        let first = m.map(100.0, 0.0);
        for k in 1..1000 {
            assert_eq!(m.map(100.0, k as f64 * 0.02), first, "message {k}");
        }
        // A small step back is not new either.
        assert_eq!(m.map(99.5, 20.0), first);
    }

    #[test]
    fn two_cached_messages_replayed_in_turn_never_look_new() {
        // A driver replaying two cached messages, stamps 2 s apart, alternating at 50 Hz: once
        // the later one is taken, neither is ever new again.
        let mut m = StampMapper::default();
        m.map(100.0, 0.0);
        let second = m.map(102.0, 0.02);
        for k in 2..2000 {
            let stamp = if k % 2 == 0 { 100.0 } else { 102.0 };
            assert_eq!(m.map(stamp, k as f64 * 0.02), second, "message {k}");
        }
    }

    #[test]
    fn a_sender_clock_reset_is_believed_after_its_stamps_advance_for_two_seconds() {
        let mut m = StampMapper::default();
        let mut last = 0.0;
        for k in 0..100 {
            last = m.map(1000.0 + k as f64 * 0.01, k as f64 * 0.01);
        }
        // The driver restarts: its stamps begin again at 5 s, at 100 Hz.
        let mut believed = None;
        for k in 0..400 {
            let (stamp, arrival) = (5.0 + k as f64 * 0.01, 1.0 + k as f64 * 0.01);
            let t = m.map(stamp, arrival);
            if t != last && believed.is_none() {
                believed = Some(k);
                assert!((t - arrival).abs() < 1e-9, "re-learnt: mapped {t}, arrived {arrival}");
            }
        }
        // 2 s of stamps at 100 Hz: the 201st message after the reset is the first taken.
        assert_eq!(believed, Some(200));
    }

    #[test]
    fn unstamped_messages_of_one_step_are_laid_out_at_the_period() {
        let mut u = Unstamped::new(100.0);
        // One a step: its arrival.
        assert_eq!(u.time(1.00, 0, 1), 1.00);
        // Two in the next: 10 ms apart, ending at the arrival.
        let (a, b) = (u.time(1.02, 0, 2), u.time(1.02, 1, 2));
        assert!((a - 1.01).abs() < 1e-12 && (b - 1.02).abs() < 1e-12, "{a} {b}");
        // Three that came faster than the period: shared out, each after the last.
        let t: Vec<f64> = (0..3).map(|k| u.time(1.035, k, 3)).collect();
        assert!(t[0] > 1.02 && t.windows(2).all(|w| w[1] > w[0]) && (t[2] - 1.035).abs() < 1e-12, "{t:?}");
        // After a step with none, one: a period after the last, not its late arrival.
        assert!((u.time(1.055, 0, 1) - 1.045).abs() < 1e-12);
    }

    #[test]
    fn a_jittery_unstamped_sender_is_laid_out_regularly() {
        // 100 Hz, 0 to 2 a step of 10 ms: every step between two samples is the period.
        let mut u = Unstamped::new(100.0);
        let pattern = [1usize, 0, 2, 1, 1, 2, 0, 1, 0, 2];
        let mut times = Vec::new();
        for (step, n) in pattern.iter().cycle().take(1000).enumerate() {
            for k in 0..*n {
                times.push(u.time(step as f64 * 0.01, k, *n));
            }
        }
        for w in times.windows(2) {
            assert!(w[1] > w[0] && w[1] - w[0] <= 0.01 + 1e-9, "{w:?}");
        }
    }
}
