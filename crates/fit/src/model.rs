//! The simulated counterpart of a measured group: the simulator driving straight at the
//! group's speed, its IMU reduced by [`crate::observe`] exactly as a real log is.

use lqri_logs::{CsvColumns, SpeedTrack};
use lqri_sim::constant::{CurveSettings, constant_speed_run, settle_s};
use lqri_sim::scenario::{SurfaceRef, VehicleRef};
use lqri_sim::terrain::Surface;

use crate::error::FitError;
use crate::observe::{SpeedGroup, group_of, observe};

/// Simulated time per speed, s, and the seed of terrain and IMU.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ModelSettings {
    /// Simulated time at speed, s (the spin-up is added).
    pub duration_s: f64,
    /// Seed of the terrain and the IMU.
    pub seed: u64,
}

impl Default for ModelSettings {
    fn default() -> Self {
        Self { duration_s: 90.0, seed: 1 }
    }
}

/// The group the simulator gives on `surface` at `speed_mps`, windows at speed only: what
/// `lqri terrain predict` prints, and what a fit matches.
pub fn simulated_group(
    vehicle: &VehicleRef,
    surface: &Surface,
    speed_mps: f64,
    settings: &ModelSettings,
) -> Result<SpeedGroup, FitError> {
    if !(speed_mps.is_finite() && speed_mps > 0.0 && speed_mps <= 50.0) {
        return Err(FitError::Range(lqri_core::ConfigError::new(
            "speed",
            speed_mps,
            "(0, 50] m/s (and at most the vehicle's top speed)",
        )));
    }
    let params = vehicle.params()?;
    // Long enough for the spin-up, one window more, and then `duration_s` at speed.
    let spin_up_s = settle_s(&params, speed_mps) + 1.0;
    let curve = CurveSettings {
        duration_s: spin_up_s + settings.duration_s,
        seed: settings.seed,
        ..CurveSettings::default()
    };
    let (run, settled_s) =
        constant_speed_run(vehicle, &SurfaceRef::Inline(surface.clone()), speed_mps, &curve)?;
    let az = CsvColumns {
        source: "simulation".into(),
        time_s: run.imu.iter().map(|s| s.t_s).collect(),
        signals: vec![run.imu.iter().map(|s| s.accel_mps2[2]).collect()],
        signal_names: vec!["az".into()],
    };
    let column = |f: fn(&lqri_sim::run::Row) -> f64| run.rows.iter().map(f).collect::<Vec<f64>>();
    let track = SpeedTrack::new(&column(|r| r.t_s), &column(|r| r.speed_mps), &column(|r| r.yaw_rate_radps));
    let windows: Vec<(f64, f64, f64)> = observe(&az, &track, None)?
        .into_iter()
        .filter(|w| w.t_start_s >= settled_s)
        .map(|w| (w.speed_mps.unwrap_or(speed_mps).abs(), w.r, w.r_low))
        .collect();
    Ok(group_of(&windows))
}
