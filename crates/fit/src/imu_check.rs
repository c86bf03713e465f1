//! What a log's IMU must be for the fit to stand for what the node will measure: readings
//! within the range the node keeps, and for the vector sum, horizontal axes that are there and
//! horizontal.

use lqri_core::Gravity;
use lqri_core::config::{DEFAULT_IMU_RANGE_MPS2, STANDARD_GRAVITY_MPS2};

/// A reading the node takes for no measurement: not finite, or beyond the default range ±16 g.
pub fn unread(v: f64) -> bool {
    !v.is_finite() || v.abs() > DEFAULT_IMU_RANGE_MPS2
}

/// Sets every reading beyond the default range ±16 g to NaN (so its window is dropped, as the
/// node drops it) and returns how many there were.
pub fn mask_beyond_range(signals: &mut [Vec<f64>]) -> u64 {
    let mut beyond = 0u64;
    for v in signals.iter_mut().flatten().filter(|v| v.abs() > DEFAULT_IMU_RANGE_MPS2) {
        *v = f64::NAN;
        beyond += 1;
    }
    beyond
}

/// The finite samples within the IMU's range (a spike must not move a mean), or all the finite
/// ones if none is (a log in other units must be said as it is).
pub fn in_range(column: &[f64]) -> Vec<f64> {
    let finite = || column.iter().copied().filter(|v| v.is_finite());
    let kept: Vec<f64> = finite().filter(|v| v.abs() <= DEFAULT_IMU_RANGE_MPS2).collect();
    if kept.is_empty() { finite().collect() } else { kept }
}

/// A log's columns fit for the vector sum, or why not: x, y and z, in that order, with x and y
/// each passing [`horizontal_check`].
pub fn vector_sum_axes(imu: &lqri_logs::CsvColumns) -> Result<(), String> {
    if imu.signals.len() != 3 {
        return Err("the vector sum needs the x, y and z accelerations".into());
    }
    for (column, name) in imu.signals.iter().zip(&imu.signal_names).take(2) {
        horizontal_check(column, name)?;
    }
    Ok(())
}

/// A horizontal axis's column fit for the vector sum, or why not: one that never changes is a
/// driver that does not publish it (the total would be the vertical's alone), and one whose mean
/// is most of `g` is vertical (REP 103: z up), which Wk, not Wd, must weight.
pub fn horizontal_check(column: &[f64], name: &str) -> Result<(), String> {
    let kept = in_range(column);
    let (lo, hi) =
        kept.iter().copied().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| (lo.min(v), hi.max(v)));
    let n = kept.len();
    if n == 0 {
        return Err(format!("`{name}` has no finite sample: the vector sum needs it"));
    }
    if lo == hi {
        return Err(format!(
            "`{name}` is {} in every sample: does the IMU publish it? The vector sum would be the vertical's alone",
            lqri_core::error::measured(lo, 3)
        ));
    }
    mean_not_vertical(&kept, name)
}

/// A horizontal axis's column whose mean is not most of `g`: one that is, is vertical (REP 103:
/// z up), and z then is not (a mounting on its side, or the axes out of order).
pub fn not_vertical(column: &[f64], name: &str) -> Result<(), String> {
    mean_not_vertical(&in_range(column), name)
}

/// [`not_vertical`] of samples already kept by [`in_range`].
fn mean_not_vertical(kept: &[f64], name: &str) -> Result<(), String> {
    let mean = kept.iter().sum::<f64>() / kept.len().max(1) as f64;
    if mean.abs() > 0.75 * STANDARD_GRAVITY_MPS2 {
        return Err(format!(
            "mean `{name}` acceleration {} m/s²: gravity is on a horizontal axis; z must be up (REP 103), \
             and the axes in the order x, y, z",
            lqri_core::error::measured(mean, 3)
        ));
    }
    Ok(())
}

/// A gravity-removed IMU's mean vertical acceleration is within this of 0, m/s²: an axis in
/// g (mean about 1) is not.
pub const REMOVED_WITHIN_MPS2: f64 = 0.5;

/// Gravity included reads about +g (within a quarter of it: slopes up to about 40°); removed,
/// about 0; anything else is neither.
pub fn gravity_of(mean_az_mps2: f64) -> Option<Gravity> {
    if (mean_az_mps2 - STANDARD_GRAVITY_MPS2).abs() < 0.25 * STANDARD_GRAVITY_MPS2 {
        Some(Gravity::Included)
    } else if mean_az_mps2.abs() < REMOVED_WITHIN_MPS2 {
        Some(Gravity::Removed)
    } else {
        None
    }
}

/// A log's IMU readings as the node takes them in: what its vertical says of gravity, and how
/// many readings were beyond the range.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AsRead {
    /// Whether the driver left gravity in.
    pub gravity: Gravity,
    /// The vertical's mean over its readings within the range, m/s², as recorded.
    pub mean_az_mps2: f64,
    /// Readings beyond ±16 g, on any axis, now NaN.
    pub beyond_range_samples: u64,
}

/// `signals` (the vertical last) as the node takes them in: a raw reading beyond the IMU's range
/// on any axis is no measurement (NaN here, so its window is dropped), then a removed gravity is
/// put back on z (`imu.gravity = "removed"`). A vertical whose mean is neither about +g nor about
/// 0 (an axis in g, or pointing down) is refused, its message naming the mean.
pub fn as_the_node_reads(signals: &mut [Vec<f64>]) -> Result<AsRead, String> {
    let kept = in_range(signals.last().map_or(&[][..], Vec::as_slice));
    let mean_az_mps2 = kept.iter().sum::<f64>() / kept.len().max(1) as f64;
    let gravity = gravity_of(mean_az_mps2).ok_or_else(|| {
        format!(
            "mean vertical acceleration {} m/s²: expected about +{STANDARD_GRAVITY_MPS2} (gravity included, \
             REP 145) or about 0 (removed); an axis in g or pointing down is not read",
            lqri_core::error::measured(mean_az_mps2, 3)
        )
    })?;
    let beyond_range_samples = mask_beyond_range(signals);
    if gravity == Gravity::Removed
        && let Some(z) = signals.last_mut()
    {
        z.iter_mut().for_each(|a| *a += STANDARD_GRAVITY_MPS2);
    }
    Ok(AsRead { gravity, mean_az_mps2, beyond_range_samples })
}
