//! The checks on each window's raw acceleration: that its mean fits the configured gravity
//! convention, with gravity on the z axis, and that the sensor is not stuck on one value.

use super::status::{GravityFault, HorizontalAxis, HorizontalGravity};
use crate::config::{Gravity, STANDARD_GRAVITY_MPS2};

/// Running sums of the current window's acceleration (z with gravity, as the check reads it;
/// x and y as published), over its first half and over all of it, and its longest run of one
/// vertical value repeated, for the gravity and stuck-sensor checks.
#[derive(Debug, Clone, Copy, Default)]
pub(super) struct WindowMean {
    first: [f64; 3],
    n_first: u32,
    sum: [f64; 3],
    n: u32,
    last: Option<f64>,
    run: u32,
    longest_run: u32,
}

/// What a window's check found.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum Verdict {
    /// The window held no good sample: nothing new was learnt.
    Empty,
    /// Half a window or more of one value repeated bit for bit: no real accelerometer does that.
    Frozen,
    /// The mean fits the configured convention.
    Fits,
    /// The mean contradicts it.
    Contradicts(GravityFault),
}

impl WindowMean {
    /// A good sample's acceleration, m/s², with gravity on z (added back if the driver removed
    /// it); `first_half`: the window's grid had not yet filled half its slots (so the halves
    /// are halves in time, whatever the IMU's rate or its lost samples).
    pub(super) fn push(&mut self, accel_mps2: [f64; 3], first_half: bool) {
        let az = accel_mps2[2];
        for (s, a) in self.sum.iter_mut().zip(accel_mps2) {
            *s += a;
        }
        if first_half {
            for (s, a) in self.first.iter_mut().zip(accel_mps2) {
                *s += a;
            }
            self.n_first += 1;
        }
        self.n += 1;
        self.run = if self.last == Some(az) { self.run + 1 } else { 1 };
        self.longest_run = self.longest_run.max(self.run);
        self.last = Some(az);
    }

    /// The window's verdict under the `gravity` convention: gravity on z, in the window and in
    /// each half of it that holds at least `min_half` samples, and its mean within g/2 of g
    /// once corrected.
    pub(super) fn judge(self, gravity: Gravity, min_half: u32) -> Verdict {
        let WindowMean { first, n_first, sum, n, longest_run, .. } = self;
        if n == 0 {
            return Verdict::Empty;
        }
        if longest_run >= 4 && 2 * longest_run >= n {
            return Verdict::Frozen;
        }
        let g = STANDARD_GRAVITY_MPS2;
        let mean = |s: [f64; 3], k: u32| s.map(|a| a / f64::from(k.max(1)));
        let second = [sum[0] - first[0], sum[1] - first[1], sum[2] - first[2]];
        // Each half on its own: a window in which the IMU turned (or its frame changed) is half
        // one and half the other, and its mean may pass for either. A turn in its first half
        // or so leaves the second turned enough to tell; a later one is told by the next
        // window. A shock on an upright robot cannot trip it: a horizontal mean 0.75 g beyond
        // z's (about g) is beyond 1.5 g in all, which is motion, not gravity. A half of a few
        // samples (a window mostly lost) says too little to stop the robot on.
        let parts = [(sum, n), (first, n_first), (second, n - n_first)];
        for (i, (part, k)) in parts.into_iter().enumerate() {
            if k == 0 || (i > 0 && k < min_half) {
                continue;
            }
            let m = mean(part, k);
            if let Some(horizontal) = horizontal_gravity(m, gravity) {
                let fault = GravityFault {
                    mean_z_mps2: published_z(m[2], gravity),
                    setting: gravity,
                    fits: None,
                    horizontal: Some(horizontal),
                };
                return Verdict::Contradicts(fault);
            }
        }
        let [x, y, mean_z] = mean(sum, n);
        if (0.5 * g..=1.5 * g).contains(&mean_z) {
            return Verdict::Fits;
        }
        let published = published_z(mean_z, gravity);
        // "Removed" only if nothing else carries gravity either: an IMU 76° from upright has
        // z near 0 and most of g on x, and no setting fits it.
        let fits = if published.abs() < 0.25 * g && x.hypot(y) < 0.25 * g {
            Some(Gravity::Removed)
        } else if (0.5 * g..=1.5 * g).contains(&published) {
            Some(Gravity::Included)
        } else {
            None
        };
        Verdict::Contradicts(GravityFault {
            mean_z_mps2: published,
            setting: gravity,
            fits,
            horizontal: None,
        })
    }
}

/// The mean z as the driver published it, from the mean with gravity on z.
fn published_z(mean_z_mps2: f64, gravity: Gravity) -> f64 {
    match gravity {
        Gravity::Included => mean_z_mps2,
        Gravity::Removed => mean_z_mps2 - STANDARD_GRAVITY_MPS2,
    }
}

/// How far beyond z's (as published) a horizontal mean must be, in g, for gravity to be on
/// it: with gravity included the z axis then more than 77° from the vertical (a 30° slope puts
/// g/2 on x; the simulator's roughest ground, ISO class H, rolls its robots past 45° for a
/// second at a time); with gravity removed, z near 0, beyond what a hard turn puts on y (a
/// spin at 4 rad/s, 0.3 m off its axis: 4.8 m/s²).
const TURNED_MARGIN_G: f64 = 0.75;

/// Gravity on x or y: the mean's magnitude within g/2 of g (else the mean is the body's own
/// motion, not gravity), and that axis's mean [`TURNED_MARGIN_G`] beyond z's.
fn horizontal_gravity(mean_mps2: [f64; 3], gravity: Gravity) -> Option<HorizontalGravity> {
    let g = STANDARD_GRAVITY_MPS2;
    let [x, y, _] = mean_mps2;
    let z = published_z(mean_mps2[2], gravity);
    if !(0.5 * g..=1.5 * g).contains(&(x * x + y * y + z * z).sqrt()) {
        return None;
    }
    [(HorizontalAxis::X, x), (HorizontalAxis::Y, y)]
        .into_iter()
        .filter(|(_, m)| m.abs() - z.abs() > TURNED_MARGIN_G * g)
        .max_by(|a, b| a.1.abs().total_cmp(&b.1.abs()))
        .map(|(axis, mean_mps2)| HorizontalGravity { axis, mean_mps2 })
}

/// A window in which the accelerometer saturated counts as at least this multiple of `r0`
/// (twice the multiple beyond which the scale-free law takes the fast way down whatever the
/// ground's scatter).
pub const SATURATED_RATIO: f64 = 16.0;

/// One reading against the accelerometer's `range_mps2`: beyond it on any axis a reading is no
/// measurement (±1e6 m/s² taken as vibration drove the robot again within a second), and
/// becomes non-finite, so its window is dropped as a NaN's is; at the range (within 1e-6), the
/// accelerometer saturated: the ground shakes harder than it can say (`true`).
pub(super) fn screen(accel_mps2: [f64; 3], range_mps2: f64) -> ([f64; 3], bool) {
    // A NaN on an axis the ratio does not use is no reading either (it passed, where an
    // infinity on the same axis was refused).
    if accel_mps2.iter().any(|a| a.is_nan() || a.abs() > range_mps2 * (1.0 + 1e-9)) {
        ([f64::NAN; 3], false)
    } else {
        (accel_mps2, accel_mps2.iter().any(|a| a.abs() >= range_mps2 * (1.0 - 1e-6)))
    }
}
