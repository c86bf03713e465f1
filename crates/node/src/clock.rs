//! The node's clock, injected: a monotonic time for the controller, a wall-clock stamp for
//! messages, and a way to wait (so a mock clock can make the wait instant).

use std::time::{Duration, Instant, SystemTime, UNIX_EPOCH};

use lqri_msgs::Time;

/// What the node asks of a clock.
pub trait Clock {
    /// Monotonic seconds since an arbitrary start: the controller's time.
    fn now_s(&self) -> f64;
    /// Wall-clock stamp for message headers (ROS time).
    fn stamp(&self) -> Time;
    /// Waits until `deadline_s` on [`Clock::now_s`] and returns the next deadline to aim
    /// for: `deadline_s`, or now when the caller fell more than ten periods behind (the
    /// machine was suspended: do not race to catch up).
    fn sleep_until(&self, deadline_s: f64, period_s: f64) -> f64;
    /// True while the clock has stood longer than its stall limit in wall time (simulated
    /// time paused): the tick that [`Clock::sleep_until`] gave then is to stop the robot.
    fn stalled(&self) -> bool {
        false
    }
}

/// The machine's clocks.
#[derive(Debug, Clone, Copy)]
pub struct SystemClock {
    start: Instant,
}

impl SystemClock {
    /// Starts counting now.
    pub fn new() -> Self {
        Self { start: Instant::now() }
    }
}

impl Default for SystemClock {
    fn default() -> Self {
        Self::new()
    }
}

impl Clock for SystemClock {
    fn now_s(&self) -> f64 {
        self.start.elapsed().as_secs_f64()
    }

    fn stamp(&self) -> Time {
        let since = SystemTime::now().duration_since(UNIX_EPOCH).unwrap_or_default();
        Time::from_seconds(since.as_secs_f64())
    }

    fn sleep_until(&self, deadline_s: f64, period_s: f64) -> f64 {
        let wait = deadline_s - self.now_s();
        if wait > 0.0 {
            std::thread::sleep(Duration::from_secs_f64(wait));
        } else if wait < -10.0 * period_s {
            return self.now_s();
        }
        deadline_s
    }
}
