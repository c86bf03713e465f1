//! The node's clock, injected: a monotonic time for the controller, a wall-clock stamp for
//! messages.

use std::time::{Instant, SystemTime, UNIX_EPOCH};

use lqri_msgs::Time;

/// What the node asks of a clock.
pub trait Clock {
    /// Monotonic seconds since an arbitrary start: the controller's time.
    fn now_s(&self) -> f64;
    /// Wall-clock stamp for message headers (ROS time).
    fn stamp(&self) -> Time;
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
}
