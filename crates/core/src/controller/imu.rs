//! The IMU's side of the controller: each sample screened and put in the ratio window, and a
//! window that ends judged (gravity, a stuck sensor, saturation) before the regulator learns
//! from it.

use super::window_check::{self, SATURATED_RATIO, Verdict, WindowMean};
use super::{GravityFault, LqriController, StopReason};
use crate::config::{Gravity, Mode, STANDARD_GRAVITY_MPS2};
use crate::grid::GridStep;
use crate::ratio::WindowEnd;

/// Windows in a row without a ratio that stop the closed loop: the regulator cannot see the
/// ground, and its limit would stand at whatever it was (an IMU with one bad sample in 25
/// dropped every window, and `V_max` stayed at 1.0 m/s). One dropped window (a real gap) or
/// two are a hold; the third stops the robot until a window gives a ratio again.
pub const MAX_DROPPED_IN_ROW: u32 = 3;

impl LqriController {
    /// One IMU sample: body-frame linear acceleration `[a_x, a_y, a_z]`, m/s², as the driver
    /// publishes it (gravity included or not, as `imu.gravity` says), stamped `t_s`.
    /// Returns what became of a window this sample completed: with `ratio.measure =
    /// "iso2631"`, [`WindowEnd::Ratio`] carries the window's `a_w` (m/s²) rather than its `r`,
    /// as the regulator reads it.
    ///
    /// The samples are laid on the window's time grid ([`crate::grid`]): late and lost samples
    /// are bridged up to its limits, a longer gap drops the window it falls in (counted) and
    /// starts the grid again at this sample. A non-finite value is rejected and counted and
    /// its window discarded; a stamp that is not after the previous one is rejected and
    /// counted.
    pub fn push_imu(&mut self, t_s: f64, accel_mps2: [f64; 3]) -> Option<WindowEnd> {
        if !t_s.is_finite() || self.last_imu_stamp_s.is_some_and(|last| t_s <= last) {
            self.rejected_imu += 1;
            return None;
        }
        if self.last_imu_stamp_s.is_some_and(|last| t_s - last > self.grid.longest_gap_s()) {
            // The grid breaks here (below, counted there): the window's own checks start over.
            self.window_z = WindowMean::default();
            self.window_saturated = false;
        }
        self.last_imu_stamp_s = Some(t_s);
        let (mut accel, saturated) = window_check::screen(accel_mps2, self.imu_range_mps2);
        self.window_saturated |= saturated;
        if self.gravity == Gravity::Removed {
            accel[2] += STANDARD_GRAVITY_MPS2;
        }
        let mut values = [0.0; 3];
        let mut used = 0;
        for (v, s) in values.iter_mut().zip(&self.signals) {
            *v = s.axis.of(accel);
            used += 1;
        }
        let values = values.get(..used).unwrap_or(&[]);
        if values.iter().chain(&[accel[2]]).all(|v| v.is_finite()) {
            self.last_good_imu_s = Some(t_s);
            let meter = self.grid.meter();
            self.window_z.push(accel, 2 * meter.filled() < meter.window_samples());
        } else {
            self.rejected_imu += 1;
        }
        let end = match self.grid.push(t_s, values) {
            GridStep::Open => None,
            GridStep::Broken { dropped } => {
                self.measure.break_here();
                // A break between windows drops none, and shows no ratio either.
                if dropped {
                    self.note_window(true);
                }
                None
            }
            GridStep::Ended(WindowEnd::Ratio(r)) => {
                let meter = self.grid.meter();
                Some(
                    self.measure
                        .of(r, |i| meter.last_window(i))
                        .map_or(WindowEnd::Discarded, WindowEnd::Ratio),
                )
            }
            GridStep::Ended(WindowEnd::Discarded) => {
                self.measure.break_here();
                Some(WindowEnd::Discarded)
            }
        };
        if let Some(end) = end {
            self.note_window(end == WindowEnd::Discarded);
            let gravity_ok = self.check_gravity();
            self.measure.judged(gravity_ok);
            let used_speed = self.window_speed.take();
            let saturated = std::mem::take(&mut self.window_saturated);
            if let WindowEnd::Ratio(r) = end {
                self.last_ratio = Some(r);
                // A saturated window's measure is a bound from below: taken as far above r0, so
                // the limit comes down at once (the fast way down of the scale-free law).
                let r = if saturated { r.max(SATURATED_RATIO * self.regulator.config().r0) } else { r };
                if self.mode == Mode::ClosedLoop && gravity_ok {
                    self.regulator.update(r, used_speed);
                }
            }
        }
        end
    }

    /// Counts a window that ended with a ratio or was dropped (`dropped`).
    fn note_window(&mut self, dropped: bool) {
        self.dropped_in_row = if dropped { self.dropped_in_row.saturating_add(1) } else { 0 };
    }

    /// Why the IMU stops the closed loop at `t_s`, if it does: silent, contradicting
    /// `imu.gravity`, stuck, or no window with a ratio for [`MAX_DROPPED_IN_ROW`] windows.
    pub(super) fn imu_fault(&self, t_s: f64) -> Option<StopReason> {
        if self.mode != Mode::ClosedLoop {
            None
        } else if !self.imu_fresh(t_s) {
            Some(StopReason::ImuStale)
        } else if self.gravity_fault.is_some() {
            Some(StopReason::ImuGravity)
        } else if self.frozen {
            Some(StopReason::ImuFrozen)
        } else if self.dropped_in_row >= MAX_DROPPED_IN_ROW {
            Some(StopReason::ImuUnusable)
        } else {
            None
        }
    }

    /// The gravity and stuck-sensor check of a window that just ended: true when it lets the
    /// regulator learn from the window.
    fn check_gravity(&mut self) -> bool {
        // A half of under a quarter of a window's samples (most of it lost) is not judged.
        let min_half = u32::try_from(self.grid.meter().window_samples() / 4).unwrap_or(u32::MAX);
        match std::mem::take(&mut self.window_z).judge(self.gravity, min_half) {
            Verdict::Empty => self.gravity_fault.is_none() && !self.frozen,
            Verdict::Frozen => {
                self.frozen = true;
                false
            }
            Verdict::Fits => {
                (self.frozen, self.gravity_fault) = (false, None);
                true
            }
            Verdict::Contradicts(fault) => {
                (self.frozen, self.gravity_fault) = (false, Some(fault));
                false
            }
        }
    }

    /// Why the last window's acceleration contradicts `imu.gravity` (or puts gravity on x or
    /// y), if it does; while it does, the closed loop is stopped ([`StopReason::ImuGravity`]).
    pub fn gravity_fault(&self) -> Option<GravityFault> {
        self.gravity_fault
    }
}
