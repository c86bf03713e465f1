//! A straight run at one constant speed on one surface, open loop: what a surface's curve of
//! `r` against speed (in `lqri-fit`) is measured from.

use lqri_core::MeasureMeter;
use lqri_core::{ControllerConfig, Mode};

use crate::error::SimError;
use crate::run::{ConstantSpeed, RunResult, run_with};
use crate::scenario::{Scenario, SurfaceRef, TerrainSegment, VehicleRef};
use crate::vehicle::VehicleParams;

/// Settings of a constant-speed run, and so of a curve.
#[derive(Debug, Clone, PartialEq)]
pub struct CurveSettings {
    /// Simulated time per speed, s (the first windows, before the speed is reached, are dropped).
    pub duration_s: f64,
    /// Seed of the terrain and the IMU.
    pub seed: u64,
    /// Ratio settings (`fs_hz` is the vehicle's IMU rate).
    pub controller: ControllerConfig,
    /// Terrain length, m, beyond which it repeats (`None`: a fresh stretch for the whole run).
    pub profile_length_m: Option<f64>,
}

impl Default for CurveSettings {
    fn default() -> Self {
        Self { duration_s: 60.0, seed: 1, controller: ControllerConfig::default(), profile_length_m: None }
    }
}

/// A straight run at `speed_mps` on `surface` for `settings.duration_s`, open loop, and the
/// time by which the wheels have spun up, s (windows ending before it are not at speed).
pub fn constant_speed_run(
    vehicle: &VehicleRef,
    surface: &SurfaceRef,
    speed_mps: f64,
    settings: &CurveSettings,
) -> Result<(RunResult, f64), SimError> {
    let mut controller = settings.controller.clone();
    controller.mode = Mode::OpenLoop;
    let scenario = Scenario {
        name: "curve".into(),
        seed: settings.seed,
        time_limit_s: settings.duration_s,
        after_arrival_s: 0.0,
        physics_hz: 1000.0,
        vehicle: vehicle.clone(),
        terrain: vec![TerrainSegment { from_m: 0.0, surface: surface.clone() }],
        controller,
    };
    let resolved = scenario.resolve_with_imu_rate()?;
    let meter = MeasureMeter::new(&resolved.scenario.controller.ratio)?;
    let run = run_with(
        &resolved,
        &mut ConstantSpeed { speed_mps, meter, profile_length_m: settings.profile_length_m },
    )?;
    Ok((run, settle_s(&resolved.vehicle, speed_mps)))
}

/// The time by which `vehicle`'s wheels have spun up to `speed_mps` from rest and settled, s:
/// a second, the ramp at the wheels' acceleration limit, and five of their time constants.
/// A window ending before it is not at speed.
pub fn settle_s(vehicle: &VehicleParams, speed_mps: f64) -> f64 {
    1.0 + speed_mps.abs() / vehicle.wheel_accel_limit_mps2 + 5.0 * vehicle.wheel_time_constant_s
}
