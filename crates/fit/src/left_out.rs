//! Windows left out of a fit, counted by reason.

use serde::Serialize;

use crate::observe::LeftOutReason;

/// Windows left out of a fit, by reason.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
pub struct LeftOut {
    /// Turning faster than [`MAX_YAW_RATE_RADPS`](crate::observe::MAX_YAW_RATE_RADPS) (in
    /// place too: a skid-steer robot turning scrubs its tyres, a vibration of its own).
    pub turning: usize,
    /// Starting, stopping, reversing, or a spread of speeds over
    /// [`MAX_SPEED_SPREAD_MPS`](crate::observe::MAX_SPEED_SPREAD_MPS).
    pub speed_changing: usize,
    /// Never faster than [`MIN_SPEED_MPS`](crate::observe::MIN_SPEED_MPS).
    pub standing: usize,
    /// No speed sample in the window (do the IMU's and the speed's stamps overlap?).
    pub no_speed: usize,
    /// Steady driving with no power above the threshold (`r = 0`): no vibration to fit.
    pub no_vibration: usize,
    /// Lost on the log's time grid: a gap, or too many samples missing.
    pub gaps: usize,
    /// Discarded for a non-finite IMU value (NaN or infinite), or one beyond the IMU's range
    /// (see [`LogWindows::beyond_range_samples`](crate::tune::LogWindows::beyond_range_samples)).
    pub non_finite_imu: usize,
}

impl LeftOut {
    /// The reasons that count, in words: "12 turning, 3 changing speed".
    pub fn describe(&self) -> String {
        let all = [
            (self.turning, "turning"),
            (self.speed_changing, "changing speed"),
            (self.standing, "standing"),
            (self.no_speed, "without a speed"),
            (self.no_vibration, "without vibration"),
            (self.gaps, "lost to gaps"),
            (self.non_finite_imu, "with non-finite or out-of-range IMU values"),
        ];
        let said: Vec<String> =
            all.iter().filter(|(n, _)| *n > 0).map(|(n, what)| format!("{n} {what}")).collect();
        if said.is_empty() { "none left out".to_owned() } else { said.join(", ") }
    }

    /// Every window left out.
    pub fn total(&self) -> usize {
        self.turning
            + self.speed_changing
            + self.standing
            + self.no_speed
            + self.no_vibration
            + self.gaps
            + self.non_finite_imu
    }

    pub(crate) fn count(&mut self, why: LeftOutReason) {
        match why {
            LeftOutReason::NoSpeed => self.no_speed += 1,
            LeftOutReason::Turning => self.turning += 1,
            LeftOutReason::Standing => self.standing += 1,
            LeftOutReason::SpeedChanging => self.speed_changing += 1,
        }
    }

    pub(crate) fn add(self, other: LeftOut) -> LeftOut {
        LeftOut {
            turning: self.turning + other.turning,
            speed_changing: self.speed_changing + other.speed_changing,
            standing: self.standing + other.standing,
            no_speed: self.no_speed + other.no_speed,
            no_vibration: self.no_vibration + other.no_vibration,
            gaps: self.gaps + other.gaps,
            non_finite_imu: self.non_finite_imu + other.non_finite_imu,
        }
    }
}
