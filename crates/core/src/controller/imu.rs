//! The IMU's side of the controller: each sample screened and put in the ratio window, and a
//! window that ends judged (gravity, a stuck sensor, saturation) before the regulator learns
//! from it.

use super::window_check::{self, SATURATED_RATIO, Verdict, WindowMean};
use super::{GravityFault, LqriController};
use crate::config::{Gravity, Mode, STANDARD_GRAVITY_MPS2};
use crate::ratio::WindowEnd;

impl LqriController {
    /// One IMU sample: body-frame linear acceleration `[a_x, a_y, a_z]`, m/s², as the driver
    /// publishes it (gravity included or not, as `imu.gravity` says), stamped `t_s`.
    /// Returns what became of a window this sample completed.
    ///
    /// A non-finite value is rejected and counted and its window discarded; a stamp that is not
    /// after the previous one is rejected and counted; a gap longer than 1.5 sample periods
    /// drops the partial window (counted) and starts a new one with this sample.
    pub fn push_imu(&mut self, t_s: f64, accel_mps2: [f64; 3]) -> Option<WindowEnd> {
        if !t_s.is_finite() || self.last_imu_stamp_s.is_some_and(|last| t_s <= last) {
            self.rejected_imu += 1;
            return None;
        }
        if self.last_imu_stamp_s.is_some_and(|last| t_s - last > self.imu_gap_s) {
            self.imu_gaps += 1;
            self.meter.restart();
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
            self.window_z.push(accel[2]);
        } else {
            self.rejected_imu += 1;
        }
        let end = self.meter.push(values);
        if end.is_some() {
            let gravity_ok = self.check_gravity();
            let used_speed = self.window_speed.take();
            let saturated = std::mem::take(&mut self.window_saturated);
            if let Some(WindowEnd::Ratio(r)) = end {
                self.last_ratio = Some(r);
                // A saturated window's r is a bound from below: taken as far above r0, so the
                // limit comes down at once (the fast way down of the scale-free law).
                let r = if saturated { r.max(SATURATED_RATIO * self.regulator.config().r0) } else { r };
                if self.mode == Mode::ClosedLoop && gravity_ok {
                    self.regulator.update(r, used_speed);
                }
            }
        }
        end
    }

    /// The gravity and stuck-sensor check of a window that just ended: true when it lets the
    /// regulator learn from the window.
    fn check_gravity(&mut self) -> bool {
        match std::mem::take(&mut self.window_z).judge(self.gravity) {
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

    /// Why the last window's vertical acceleration contradicts `imu.gravity`, if it does;
    /// while it does, the closed loop is stopped ([`StopReason::ImuGravity`]).
    pub fn gravity_fault(&self) -> Option<GravityFault> {
        self.gravity_fault
    }
}
