//! The built-in recorded ground: the shared BorealTC runs of a Husky on five terrains, as
//! excerpts in `data/borealtc/` (CC0 1.0; its README says how they were cut), compiled into the
//! binary so that `lqri experiment replay` needs no files.

use lqri_fit::RunLog;

use crate::error::ReplayError;
use crate::ground::RecordedGround;

/// One built-in run: its terrain, its name, and its two files' text.
struct Builtin {
    terrain: &'static str,
    name: &'static str,
    imu: &'static str,
    wheels: &'static str,
}

macro_rules! run {
    ($terrain:literal, $name:literal) => {
        Builtin {
            terrain: $terrain,
            name: $name,
            imu: include_str!(concat!("../data/borealtc/", $name, "_imu.csv")),
            wheels: include_str!(concat!("../data/borealtc/", $name, "_pro.csv")),
        }
    };
}

const RUNS: [Builtin; 11] = [
    run!("asphalt", "ASPHALT_01"),
    run!("asphalt", "ASPHALT_04"),
    run!("flooring", "FLOORING_01"),
    run!("flooring", "FLOORING_03"),
    run!("ice", "ICE_03"),
    run!("ice", "ICE_12"),
    run!("sandy-loam", "SANDY_LOAM_05"),
    run!("sandy-loam", "SANDY_LOAM_06"),
    run!("snow", "SNOW_06"),
    run!("snow", "SNOW_08"),
    run!("snow", "SNOW_20"),
];

/// The built-in terrains, in order.
pub const TERRAINS: [&str; 5] = ["asphalt", "flooring", "ice", "sandy-loam", "snow"];

/// The built-in runs of `terrain` (one of [`TERRAINS`]), read as `lqri tune` reads a BorealTC
/// run given as `imu_XX.csv,pro_XX.csv`.
pub fn runs(terrain: &str) -> Result<Vec<RunLog>, ReplayError> {
    runs_of(terrain, &["az"])
}

/// [`runs`] with x, y and z, as `lqri_fit::load_run_xyz` reads them.
pub fn runs_xyz(terrain: &str) -> Result<Vec<RunLog>, ReplayError> {
    runs_of(terrain, &["ax", "ay", "az"])
}

fn runs_of(terrain: &str, axes: &[&str]) -> Result<Vec<RunLog>, ReplayError> {
    RUNS.iter()
        .filter(|r| r.terrain == terrain)
        .map(|r| {
            let name = format!("borealtc/{}", r.name);
            let az = lqri_logs::read_csv(r.imu.as_bytes(), &name, "time", axes)
                .map_err(|e| ReplayError::log(&name, e))?;
            let track = lqri_logs::read_wheels_csv(r.wheels.as_bytes(), &name)
                .map_err(|e| ReplayError::log(&name, e))?;
            Ok(RunLog { name, az, track })
        })
        .collect()
}

/// Every built-in terrain's ground.
pub fn grounds() -> Result<Vec<RecordedGround>, ReplayError> {
    TERRAINS.iter().map(|t| RecordedGround::from_runs(t, &runs(t)?)).collect()
}

/// Every built-in terrain's ground, read for the vector sum with `factors`.
pub fn grounds_summed(factors: [f64; 3]) -> Result<Vec<RecordedGround>, ReplayError> {
    TERRAINS.iter().map(|t| RecordedGround::from_runs_summed(t, &runs_xyz(t)?, factors)).collect()
}
