//! The clock of a node with `use_sim_time`: the latest `/clock` message, as rclcpp's
//! TimeSource keeps it. The node ticks as simulated time passes its deadlines and waits
//! (in wall time, a millisecond at a time) while simulated time stands still: a paused
//! Gazebo or `ros2 bag play` pauses the node, as it pauses every ROS 2 node.

use std::cell::Cell;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use lqri_msgs::Time;

use crate::clock::Clock;

/// The slowest simulated time counts as moving, in simulated seconds per wall second: a
/// simulation at a hundredth of real time is slow, a clock that creeps slower (1 ns a message)
/// stands, and the watchdog, which counts in simulated time, would never fire on it.
pub const MIN_REAL_TIME_FACTOR: f64 = 0.01;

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
    /// Wall time simulated time may stand before a tick stops the robot, and when it last
    /// moved.
    stall_limit: Duration,
    moved_at: Cell<Instant>,
    /// Simulated time when it last moved, s, and how far it must go from there to move again.
    moved_from_s: Cell<f64>,
    min_move_s: f64,
    /// Since the stall tick, until the clock moves.
    stalled: Cell<bool>,
}

impl<'a, S: ClockSource> SimClock<'a, S> {
    /// A clock on `source`; a wait ends early when `shutdown` is set.
    /// A clock that stands for `stall_limit_s` of wall time gives one tick to stop the
    /// robot ([`Clock::stalled`]).
    pub fn new(source: S, shutdown: &'a AtomicBool, stall_limit_s: f64) -> Self {
        Self {
            source,
            now: Cell::new(None),
            high_s: Cell::new(f64::NEG_INFINITY),
            shutdown,
            stall_limit: Duration::from_secs_f64(stall_limit_s.max(0.0)),
            moved_at: Cell::new(Instant::now()),
            moved_from_s: Cell::new(f64::NAN),
            min_move_s: MIN_REAL_TIME_FACTOR * stall_limit_s.max(0.0),
            stalled: Cell::new(false),
        }
    }

    fn poll(&self) -> Option<Time> {
        if let Some(t) = self.source.latest() {
            // Moved: by more than a crawl since it last moved (a first reading, or one back
            // in time, moves it too).
            let from = self.moved_from_s.get();
            let crept = (t.seconds() - from).abs() < self.min_move_s;
            if self.now.get() != Some(t) && (from.is_nan() || !crept) {
                self.moved_at.set(Instant::now());
                self.moved_from_s.set(t.seconds());
                self.stalled.set(false);
            }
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
            // Simulated time stands (a paused simulation, a paused bag): once it has stood
            // longer than the watchdog allows, one tick, to stop the robot. The last command
            // (1.05 m/s) used to stand as long as the clock did.
            if !self.stalled.get() && self.moved_at.get().elapsed() >= self.stall_limit {
                self.stalled.set(true);
                return deadline_s;
            }
            std::thread::sleep(Duration::from_millis(1));
        }
    }

    fn stalled(&self) -> bool {
        self.stalled.get()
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
        let clock = SimClock::new(Script(RefCell::new(times)), &stop, 10.0);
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
        let clock = SimClock::new(Script(RefCell::new(times)), &stop, 10.0);
        assert!((clock.sleep_until(999.0, 0.01) - 999.0).abs() < 1e-6);
        assert!((clock.sleep_until(999.01, 0.01) - 998.8).abs() < 1e-6);
    }

    #[test]
    fn a_clock_that_stands_gives_one_tick_to_stop_the_robot() {
        let stop = AtomicBool::new(false);
        let clock = SimClock::new(Script(RefCell::new(vec![Time::from_seconds(50.0)])), &stop, 0.05);
        assert!(clock.wait_for_first());
        assert!(!clock.stalled());
        let waited = Instant::now();
        // Simulated time never reaches 50.01: after 50 ms of wall time, the stall tick.
        assert_eq!(clock.sleep_until(50.01, 0.01), 50.01);
        assert!(waited.elapsed() >= Duration::from_millis(50), "{:?}", waited.elapsed());
        assert!(clock.stalled());
        assert_eq!(clock.now_s(), 50.0);
        // One tick a stall: the next wait goes on until the clock moves (here, a shutdown).
        stop.store(true, Ordering::Relaxed);
        assert_eq!(clock.sleep_until(50.02, 0.01), 50.02);
        // Time that moves again clears it.
        let clock = SimClock::new(Script(RefCell::new(vec![Time::from_seconds(50.0)])), &stop, 0.0);
        clock.poll();
        clock.stalled.set(true);
        clock.source.0.borrow_mut().push(Time::from_seconds(50.5));
        clock.now_s();
        assert!(!clock.stalled());
    }

    #[test]
    fn a_clock_that_creeps_stands() {
        // 1 ns a message, a message a millisecond: 50 ns in 50 ms of wall time, below a
        // hundredth of real time (0.5 ms). The robot's last command stood 6 s and more.
        struct Creep(Cell<f64>);
        impl ClockSource for Creep {
            fn latest(&self) -> Option<Time> {
                self.0.set(self.0.get() + 1e-9);
                Some(Time::from_seconds(self.0.get()))
            }
        }
        let stop = AtomicBool::new(false);
        let clock = SimClock::new(Creep(Cell::new(50.0)), &stop, 0.05);
        assert!(clock.wait_for_first());
        let waited = Instant::now();
        assert_eq!(clock.sleep_until(50.01, 0.01), 50.01);
        assert!(waited.elapsed() >= Duration::from_millis(50), "{:?}", waited.elapsed());
        assert!(clock.stalled());
        // A simulation at a fiftieth of real time moves.
        struct Slow(Instant);
        impl ClockSource for Slow {
            fn latest(&self) -> Option<Time> {
                Some(Time::from_seconds(50.0 + 0.02 * self.0.elapsed().as_secs_f64()))
            }
        }
        let clock = SimClock::new(Slow(Instant::now()), &stop, 0.05);
        assert!(clock.wait_for_first());
        assert_eq!(clock.sleep_until(50.004, 0.001), 50.004);
        assert!(!clock.stalled());
    }

    #[test]
    fn shutdown_ends_a_wait_for_a_clock_that_never_comes() {
        let stop = AtomicBool::new(true);
        let clock = SimClock::new(Script(RefCell::new(Vec::new())), &stop, 10.0);
        assert!(!clock.wait_for_first());
        assert_eq!(clock.sleep_until(3.0, 0.01), 3.0);
        assert_eq!(clock.now_s(), 0.0);
    }
}
