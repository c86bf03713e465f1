//! The invariants' bookkeeping: what failed, and how long each silence took to stop the robot.

use serde::Serialize;

use crate::plan::Fault;

/// An invariant that did not hold.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Violation {
    /// When, s.
    pub t_s: f64,
    /// Which invariant.
    pub invariant: &'static str,
    /// The numbers.
    pub detail: String,
}

/// What the run checks as it goes.
#[derive(Default)]
pub(crate) struct Checker {
    /// The first 20 violations.
    pub(crate) violations: Vec<Violation>,
    /// Every violation.
    pub(crate) count: u64,
}

impl Checker {
    pub(crate) fn fail(&mut self, t_s: f64, invariant: &'static str, detail: String) {
        self.count += 1;
        if self.violations.len() < 20 {
            self.violations.push(Violation { t_s, invariant, detail });
        }
    }
}

/// One silence fault's stop delay.
pub(crate) struct SilenceWatch {
    pub(crate) fault: Fault,
    since_s: Option<f64>,
    pub(crate) delay_s: Option<f64>,
}

impl SilenceWatch {
    pub(crate) fn new(fault: Fault) -> Self {
        Self { fault, since_s: None, delay_s: None }
    }

    /// At tick `t_s`, with the sensor's last good message at `last_good_s` and the robot
    /// stopped since `stopped_since_s` (if it is): the delay is from the last good message
    /// to the stop, which may have come before the silence (another fault stopped it).
    pub(crate) fn observe(&mut self, t_s: f64, last_good_s: f64, stopped_since_s: Option<f64>) {
        if t_s < self.fault.t_s || self.delay_s.is_some() {
            return;
        }
        let since = *self.since_s.get_or_insert(last_good_s);
        if let Some(stop) = stopped_since_s
            && since.is_finite()
            && t_s < self.fault.t_s + self.fault.duration_s
        {
            self.delay_s = Some((stop - since).max(0.0));
        }
    }
}
