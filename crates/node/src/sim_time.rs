//! The clock of a node with `use_sim_time`: the latest `/clock` message, as rclcpp's
//! TimeSource keeps it. The node ticks as simulated time passes its deadlines and waits
//! (in wall time, a millisecond at a time) while simulated time stands still: a paused
//! Gazebo or `ros2 bag play` pauses the node, as it pauses every ROS 2 node.

use std::cell::Cell;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

use lqri_msgs::Time;

use crate::clock::Clock;

/// Where the clock's messages come from: the DDS subscription, or a test's list.
pub trait ClockSource {
    /// The newest `/clock` time waiting, if any arrived since the last call.
    fn latest(&self) -> Option<Time>;
}

/// Simulated time from a [`ClockSource`].
pub struct SimClock<'a, S: ClockSource> {
    source: S,
    now: Cell<Option<Time>>,
    /// The latest time seen, s: a reading below it is the clock going back.
    high_s: Cell<f64>,
    shutdown: &'a AtomicBool,
}

impl<'a, S: ClockSource> SimClock<'a, S> {
    /// A clock on `source`; a wait ends early when `shutdown` is set.
    pub fn new(source: S, shutdown: &'a AtomicBool) -> Self {
        Self { source, now: Cell::new(None), high_s: Cell::new(f64::NEG_INFINITY), shutdown }
    }

    fn poll(&self) -> Option<Time> {
        if let Some(t) = self.source.latest() {
            self.now.set(Some(t));
        }
        self.now.get()
    }

    /// Waits for the first `/clock` message (or shutdown); true when one came.
    pub fn wait_for_first(&self) -> bool {
        while self.poll().is_none() {
            if self.shutdown.load(Ordering::Relaxed) {
                return false;
            }
            std::thread::sleep(Duration::from_millis(1));
        }
        true
    }
}

impl<S: ClockSource> Clock for SimClock<'_, S> {
    fn now_s(&self) -> f64 {
        self.poll().map_or(0.0, Time::seconds)
    }

    /// The time [`Clock::now_s`] last read: a tick's stamps are its own time, not a later
    /// message's.
    fn stamp(&self) -> Time {
        self.now.get().unwrap_or_default()
    }

    fn sleep_until(&self, deadline_s: f64, period_s: f64) -> f64 {
        loop {
            let now = self.now_s();
            if self.shutdown.load(Ordering::Relaxed) {
                return deadline_s;
            }
            // Simulated time went back, by any amount (a simulation reset, a bag played
            // again): tick now, so that the task sees it and starts over, rather than wait for
            // the old time while stale poses look fresh.
            if now < self.high_s.get() - 1e-6 {
                self.high_s.set(now);
                return now;
            }
            self.high_s.set(self.high_s.get().max(now));
            // Simulated time ran ahead by more than ten periods (a simulation faster than
            // real time, or a jump forward): aim from now.
            if now > deadline_s + 10.0 * period_s {
                return now;
            }
            if now >= deadline_s {
                return deadline_s;
            }
            std::thread::sleep(Duration::from_millis(1));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::cell::RefCell;

    struct Script(RefCell<Vec<Time>>);

    impl ClockSource for Script {
        fn latest(&self) -> Option<Time> {
            let mut list = self.0.borrow_mut();
            (!list.is_empty()).then(|| list.remove(0))
        }
    }

    #[test]
    fn simulated_time_is_the_latest_clock_message() {
        let stop = AtomicBool::new(false);
        let times = [1000.0, 1000.005, 1000.01, 1000.02].map(Time::from_seconds).to_vec();
        let clock = SimClock::new(Script(RefCell::new(times)), &stop);
        assert!(clock.wait_for_first());
        // A stamp is the time read last; each reading takes the newest message waiting.
        assert_eq!(clock.stamp(), Time::from_seconds(1000.0));
        assert!((clock.now_s() - 1000.005).abs() < 1e-6);
        assert_eq!(clock.stamp(), Time::from_seconds(1000.005));
        // Waits until the clock reaches the deadline, then aims at it.
        assert_eq!(clock.sleep_until(1000.01, 0.01), 1000.01);
        assert!(clock.now_s() > 1000.009);
        // A clock that jumped back, even by 0.2 s: aim from now, do not wait for the old time.
        let times = [999.0, 998.8].map(Time::from_seconds).to_vec();
        let clock = SimClock::new(Script(RefCell::new(times)), &stop);
        assert!((clock.sleep_until(999.0, 0.01) - 999.0).abs() < 1e-6);
        assert!((clock.sleep_until(999.01, 0.01) - 998.8).abs() < 1e-6);
    }

    #[test]
    fn shutdown_ends_a_wait_for_a_clock_that_never_comes() {
        let stop = AtomicBool::new(true);
        let clock = SimClock::new(Script(RefCell::new(Vec::new())), &stop);
        assert!(!clock.wait_for_first());
        assert_eq!(clock.sleep_until(3.0, 0.01), 3.0);
        assert_eq!(clock.now_s(), 0.0);
    }
}
