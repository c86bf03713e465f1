//! A sender's stamps on the node's clock. The core needs one clock for samples and ticks (the
//! watchdog compares them); the stamps keep the samples' true spacing, which the arrival times
//! blur. What is not fresh data must not look fresh: a stamp repeated or going back has no
//! time (NaN: the controller rejects it), and a sender's clock that goes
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
    /// After a jump back: the first stamp since, the latest, and the first one's arrival,
    /// while they advance.
    probation: Option<(f64, f64, f64)>,
}

impl StampMapper {
    /// A stamp this far from its arrival (after the offset) means the sender's clock jumped.
    pub const JUMP_S: f64 = 1.0;
    /// How long a sender's stamps must advance after a jump back before the new clock is
    /// believed, s. A pair of cached messages replayed in turn, or any loop shorter than this,
    /// never is.
    pub const RESET_S: f64 = 2.0;

    /// The node-clock time of a message stamped `stamp_s` that arrived at `arrival_s`. A zero
    /// stamp (a sender that does not stamp) gives the arrival time; a negative or non-finite
    /// one, no time (NaN). A stamp that
    /// does not advance past the last one taken is no time at all (NaN), which the controller
    /// rejects and counts. (It used to be the time the last one was mapped to: when the
    /// controller had refused that message for its values, an absurd pose, a replayed older
    /// pose mapped there looked fresh, and the robot drove on it.)
    pub fn map(&mut self, stamp_s: f64, arrival_s: f64) -> f64 {
        // Zero is a sender that does not stamp; a stamp that is no time (a negative one, a
        // nanosecond field of 10⁹ or more) is no data. Both used to take the arrival time, so
        // a frozen driver stamping -5 s looked fresh for ever.
        if stamp_s == 0.0 {
            return arrival_s;
        }
        if !(stamp_s.is_finite() && stamp_s > 0.0) {
            return f64::NAN;
        }
        if let Some((last_stamp, _)) = self.last
            && stamp_s <= last_stamp
        {
            // A repeat, a small step back, or a clock gone back: stale unless the new clock has
            // advanced for long enough.
            if last_stamp - stamp_s <= Self::JUMP_S || !self.advanced_since_jump(stamp_s, arrival_s) {
                return f64::NAN;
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
    /// one after another, for [`StampMapper::RESET_S`] of their own time and of the node's.
    /// One that does not advance starts the count again. (The node's time counts too: two
    /// cached messages replayed in turn, stamps exactly 2 s apart, advanced 2 s in one step.)
    fn advanced_since_jump(&mut self, stamp_s: f64, arrival_s: f64) -> bool {
        match self.probation {
            Some((first, latest, since)) if stamp_s > latest => {
                self.probation = Some((first, stamp_s, since));
                stamp_s - first >= Self::RESET_S && arrival_s - since >= Self::RESET_S
            }
            _ => {
                self.probation = Some((stamp_s, stamp_s, arrival_s));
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
    /// The sender's period, s: the configured one until it is measured.
    period_s: f64,
    last_s: Option<f64>,
    /// Since when arrivals are counted for the measured period, and how many.
    since_s: Option<f64>,
    count: u64,
}

impl Unstamped {
    /// Arrivals are counted this long for each measurement of the sender's period, s.
    pub const MEASURE_S: f64 = 2.0;

    /// For a sender of `rate_hz` (the configured IMU rate) until its own is measured.
    pub fn new(rate_hz: f64) -> Self {
        Self { period_s: 1.0 / rate_hz, last_s: None, since_s: None, count: 0 }
    }

    /// The time of the `k`-th (from 0) of `n` unstamped messages that arrived by `arrival_s`.
    pub fn time(&mut self, arrival_s: f64, k: usize, n: usize) -> f64 {
        self.measure(arrival_s);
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

    /// The sender's period from its arrivals, every [`Self::MEASURE_S`]: laid out at the
    /// configured period, an IMU 20 % slower than configured left a gap every few samples,
    /// and not one window in 25 completed.
    fn measure(&mut self, arrival_s: f64) {
        let since = *self.since_s.get_or_insert(arrival_s);
        self.count += 1;
        let span = arrival_s - since;
        if span >= Self::MEASURE_S && self.count > 1 {
            self.period_s = span / (self.count - 1) as f64;
            (self.since_s, self.count) = (Some(arrival_s), 1);
        }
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
        m.map(100.0, 0.0);
        for k in 1..1000 {
            assert!(m.map(100.0, k as f64 * 0.02).is_nan(), "message {k}");
        }
        // A small step back is not new either.
        assert!(m.map(99.5, 20.0).is_nan());
    }

    #[test]
    fn two_cached_messages_replayed_in_turn_never_look_new() {
        // A driver replaying two cached messages, stamps 2 s apart, alternating at 50 Hz: once
        // the later one is taken, neither is ever new again.
        let mut m = StampMapper::default();
        m.map(100.0, 0.0);
        m.map(102.0, 0.02);
        for k in 2..2000 {
            let stamp = if k % 2 == 0 { 100.0 } else { 102.0 };
            assert!(m.map(stamp, k as f64 * 0.02).is_nan(), "message {k}");
        }
        // The same pair replayed after later messages (a stream that moved on to 104 s): each
        // step from the older to the newer is 2 s, which once passed the reset's probation.
        let mut m = StampMapper::default();
        m.map(104.0, 0.0);
        for k in 1..2000 {
            let stamp = if k % 2 == 0 { 100.0 } else { 102.0 };
            assert!(m.map(stamp, k as f64 * 0.02).is_nan(), "message {k}");
        }
    }

    #[test]
    fn a_sender_clock_reset_is_believed_after_its_stamps_advance_for_two_seconds() {
        let mut m = StampMapper::default();
        for k in 0..100 {
            m.map(1000.0 + k as f64 * 0.01, k as f64 * 0.01);
        }
        // The driver restarts: its stamps begin again at 5 s, at 100 Hz.
        let mut believed = None;
        for k in 0..400 {
            let (stamp, arrival) = (5.0 + k as f64 * 0.01, 1.0 + k as f64 * 0.01);
            let t = m.map(stamp, arrival);
            if !t.is_nan() && believed.is_none() {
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
    fn an_unstamped_sender_off_its_configured_rate_is_laid_out_at_its_own() {
        // 80 Hz and 120 Hz senders, configured 100 Hz, read by a 100 Hz node: after the first
        // measurement, no step between two samples is a gap (1.5 configured periods).
        for rate_hz in [80.0, 120.0] {
            let mut u = Unstamped::new(100.0);
            let mut times = Vec::new();
            let mut sent = 0u64;
            for step in 1..1000u64 {
                let now = step as f64 * 0.01;
                let due = (now * rate_hz).floor() as u64;
                let n = (due - sent) as usize;
                for k in 0..n {
                    times.push((now, u.time(now, k, n)));
                }
                sent = due;
            }
            let settled: Vec<f64> = times.iter().filter(|(now, _)| *now > 3.0).map(|(_, t)| *t).collect();
            for w in settled.windows(2) {
                assert!(w[1] > w[0] && w[1] - w[0] < 0.015, "{rate_hz} Hz: {w:?}");
            }
            let mean = (settled[settled.len() - 1] - settled[0]) / (settled.len() - 1) as f64;
            assert!((mean * rate_hz - 1.0).abs() < 0.02, "{rate_hz} Hz: mean spacing {mean}");
        }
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
