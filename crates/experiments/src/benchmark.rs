//! `lqri experiment benchmark`: 50 m straight runs in closed loop on every terrain preset of
//! a vehicle, each against the oracle on the same ground (the constant speed at which the
//! median measure is `r0`), seed by seed. The measure is the paper's `r` or ISO 2631-1's
//! `a_w` (one set point in m/s² for every vehicle).

use lqri_core::regulator::RegulatorLaw;
use lqri_core::{ControllerConfig, Measure, Mode};
use lqri_fit::curve::{constant_speed_ratios, oracle_speed_on};
use lqri_fit::power_law::PowerLaw;
use lqri_fit::tune::LogWindows;
use lqri_sim::constant::{CurveSettings, constant_speed_run, settle_s};
use lqri_sim::scenario::{SurfaceRef, TerrainSegment, VehicleRef};
use lqri_sim::{Scenario, SimError, simulate};
use rayon::prelude::*;
use serde::Serialize;

use crate::metrics::{self, EXCEED_FACTOR};
use crate::{ORACLE_CURVE_S, ORACLE_SHARE_S};

/// Length of every benchmark run, m.
pub const PATH_M: f64 = 50.0;
/// The Husky's set point is tuned for this speed on asphalt, m/s.
pub const HUSKY_TARGET_MPS: f64 = 0.5;
/// The slope `d ln a_w / d ln v` the scale-free law assumes with `a_w`, on every robot
/// ([`Measure::default_slope`]).
pub const AW_SLOPE: f64 = Measure::Iso2631.default_slope();
/// Speeds of the simulated logs a vehicle is tuned on, m/s.
const TUNE_SPEEDS_MPS: [f64; 6] = [0.3, 0.4, 0.5, 0.6, 0.7, 0.8];
/// Seeds of those logs: ground the benchmark's runs (seeds from 1 up) do not drive.
const TUNE_SEEDS: [u64; 3] = [1_000_001, 1_000_002, 1_000_003];
/// Length of each of those logs, s.
const TUNE_LOG_S: f64 = 60.0;

/// What the runs regulate: the measure, and with `a_w` its set point, m/s² (the same for
/// every vehicle: `V0` is then the speed the tuning logs put it at, on either robot).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct BenchMeasure {
    /// The window measure.
    pub measure: Measure,
    /// The set point in the measure's unit; `None`: tuned as for `r` (the paper's `r0` on the
    /// Jackal, the asphalt fit's at 0.5 m/s on the Husky).
    pub set_point: Option<f64>,
    /// With `a_w`: ISO 2631-1's vector sum over the IMU's x, y and z with these factors
    /// `[k_x, k_y, k_z]`; `None`: the vertical alone.
    pub aw_factors: Option<[f64; 3]>,
}

impl BenchMeasure {
    /// The paper's ratio, set points tuned per vehicle.
    pub const RATIO: Self = Self { measure: Measure::Ratio, set_point: None, aw_factors: None };

    /// ISO 2631-1's `a_w` at `set_point_mps2`, on the vertical alone.
    pub const fn iso2631(set_point_mps2: f64) -> Self {
        Self { measure: Measure::Iso2631, set_point: Some(set_point_mps2), aw_factors: None }
    }

    /// The measure's settings in `config`: its measure, and the vector sum if asked for.
    fn apply(&self, config: &mut ControllerConfig) {
        config.ratio.measure = self.measure;
        if let Some(k) = self.aw_factors.filter(|_| self.measure == Measure::Iso2631) {
            lqri_core::comfort::axes::sum_over_axes(config, k);
        }
    }
}

/// The robots the benchmark knows.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum BenchVehicle {
    /// Clearpath Jackal, the paper's robot: the paper's `r0`.
    Jackal,
    /// Clearpath Husky: `r0` tuned on simulated asphalt logs.
    Husky,
}

impl BenchVehicle {
    /// The vehicle called `name`.
    pub fn from_name(name: &str) -> Option<Self> {
        match name {
            "jackal" => Some(Self::Jackal),
            "husky" => Some(Self::Husky),
            _ => None,
        }
    }

    /// Its preset's name.
    pub fn name(self) -> &'static str {
        match self {
            Self::Jackal => "jackal",
            Self::Husky => "husky",
        }
    }

    /// Its terrain presets.
    pub fn terrains(self) -> &'static [&'static str] {
        match self {
            Self::Jackal => &lqri_sim::presets::JACKAL_SURFACES,
            Self::Husky => &lqri_sim::presets::HUSKY_SURFACES,
        }
    }

    fn preset(self) -> VehicleRef {
        VehicleRef::Preset(self.name().into())
    }
}

/// One closed-loop run and its oracle.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BenchRun {
    /// The terrain preset.
    pub terrain: String,
    /// The seed of the ground and the IMU.
    pub seed: u64,
    /// Travel time of the closed loop, s (`None`: not reached in the time limit).
    pub time_s: Option<f64>,
    /// Travel time of the oracle, s.
    pub oracle_time_s: Option<f64>,
    /// The oracle's constant speed, m/s.
    pub oracle_speed_mps: f64,
    /// Share of the closed loop's windows after the first 5 s with `r > 1.2·r0`.
    pub exceed_fraction: f64,
    /// The same share for the oracle's constant speed.
    pub oracle_exceed_fraction: f64,
    /// The closed loop reached the end of the path.
    pub reached: bool,
    /// Median `r/r0` of the closed loop's windows after the first 5 s (`None`: none).
    pub median_over_set_point: Option<f64>,
    /// Median `r/r0` of the oracle's windows, over which its share is counted: 1 where the
    /// oracle's speed puts the median at the set point.
    pub oracle_median_over_set_point: Option<f64>,
}

impl BenchRun {
    /// Travel time relative to the oracle's, minus 1 (`None` if either did not arrive).
    pub fn time_difference(&self) -> Option<f64> {
        Some(self.time_s? / self.oracle_time_s? - 1.0)
    }

    /// Within ±10 % of the oracle's time.
    pub fn time_ok(&self) -> bool {
        self.time_difference().is_some_and(|d| d.abs() <= 0.1)
    }

    /// Share above 1.2·r0 at most the oracle's + 10 points.
    pub fn exceed_ok(&self) -> bool {
        self.exceed_fraction <= self.oracle_exceed_fraction + 0.1
    }
}

/// Everything a benchmark produced.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Benchmark {
    /// The robot.
    pub vehicle: BenchVehicle,
    /// The regulator's law.
    pub regulator: RegulatorLaw,
    /// The measure the runs regulated.
    pub measure: Measure,
    /// With `a_w`, the vector sum's factors `[k_x, k_y, k_z]`; `None` (absent in JSON): the
    /// vertical alone.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub aw_factors: Option<[f64; 3]>,
    /// The set point the runs used, in the measure's unit.
    pub r0: f64,
    /// Their start speed `V0`, m/s.
    pub v0_mps: f64,
    /// The slope `d ln r / d ln v` the tuning logs gave (the law keeps its default).
    pub slope: f64,
    /// Every run, terrain by terrain, seed by seed.
    pub runs: Vec<BenchRun>,
}

/// The controller every run of `vehicle` gets: the robot defaults with `law`, the vehicle's
/// track width, its top speed as `V_lim`, and the tuned set point and start speed.
pub fn controller(
    vehicle: BenchVehicle,
    law: RegulatorLaw,
    tuned: &Tuned,
) -> Result<ControllerConfig, SimError> {
    let params = vehicle.preset().params()?;
    let mut c = ControllerConfig::default();
    tuned.bench_measure().apply(&mut c);
    if tuned.measure == Measure::Iso2631 {
        c.regulator.slope = AW_SLOPE;
    }
    c.regulator.law = law;
    c.regulator.r0 = tuned.r0;
    c.vehicle.track_width_m = params.track_width_m;
    c.regulator.v_lim_mps = params.max_speed_mps;
    c.regulator.v0_mps = tuned.v0_mps.clamp(c.regulator.v_min_mps, params.max_speed_mps);
    c.tracking.waypoints = vec![[PATH_M, 0.0]];
    Ok(c)
}

/// What tuning on simulated logs gave a vehicle.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Tuned {
    /// The measure tuned on.
    pub measure: Measure,
    /// With `a_w`, the vector sum's factors; `None`: the vertical alone.
    pub aw_factors: Option<[f64; 3]>,
    /// The set point.
    pub r0: f64,
    /// The speed the fit puts at `r0` on the tuning ground, within the robot's speeds: the
    /// start speed `V0`, m/s.
    pub v0_mps: f64,
    /// The fit.
    pub fit: PowerLaw,
}

/// Tunes `vehicle` with `lqri tune`'s code on simulated logs: straight runs at constant speeds
/// on its first terrain (on seeds the benchmark does not use), one group; then on the Jackal
/// the paper's `r0` and the oracle speed it gives on that group, on the Husky the `r0` of
/// [`HUSKY_TARGET_MPS`] and that speed. A set point given in `measure` is taken on either
/// vehicle, with the speed the fit puts it at.
pub fn tune(vehicle: BenchVehicle, measure: BenchMeasure) -> Result<Tuned, SimError> {
    let preset = vehicle.preset();
    let params = preset.params()?;
    let ground = SurfaceRef::Preset(vehicle.terrains().first().copied().unwrap_or("asphalt").into());
    let mut logs = Vec::new();
    let mut base = CurveSettings::default();
    measure.apply(&mut base.controller);
    for seed in TUNE_SEEDS {
        let settings = CurveSettings { duration_s: TUNE_LOG_S, seed, ..base.clone() };
        for v in TUNE_SPEEDS_MPS {
            let (run, _) = constant_speed_run(&preset, &ground, v, &settings)?;
            // The windows once at speed are the straight, steady ones a log of this run gives.
            let settled = settle_s(&params, v) + 1.0;
            let steady: Vec<(f64, f64)> =
                run.windows.iter().filter(|w| w.t_s > settled).map(|w| (v, w.r)).collect();
            let az: Vec<f64> = run.imu.iter().map(|s| s.accel_mps2[2]).collect();
            logs.push(LogWindows {
                name: format!("{}-{v}-{seed}", vehicle.name()),
                label: "tuning".into(),
                // The windows before it is at speed: accelerating.
                left_out: lqri_fit::tune::LeftOut {
                    speed_changing: run.windows.len() - steady.len(),
                    ..Default::default()
                },
                windows: run.windows.len(),
                set_aside_samples: 0,
                rejected_speed_samples: 0,
                reordered_stamps: 0,
                beyond_range_samples: 0,
                steady,
                fs_hz: params.imu.rate_hz,
                mean_az_mps2: az.iter().sum::<f64>() / az.len().max(1) as f64,
            });
        }
    }
    let given = measure
        .set_point
        .or_else(|| (vehicle == BenchVehicle::Jackal).then(|| ControllerConfig::paper().regulator.r0));
    let tuning = lqri_fit::tune::tune(
        &logs,
        &lqri_fit::tune::Target {
            speed_mps: HUSKY_TARGET_MPS,
            r0: given,
            group: None,
            measure: measure.measure,
        },
    )
    .map_err(|e| SimError::field("benchmark", format!("simulated logs to tune on ({e})")))?;
    let group = tuning.groups.first().ok_or_else(|| SimError::field("benchmark", "a tuning group"))?;
    let v0_mps = match (vehicle, measure.set_point) {
        (BenchVehicle::Husky, None) => HUSKY_TARGET_MPS,
        _ => group.oracle_speed_mps.unwrap_or(params.max_speed_mps),
    };
    // Within the robot's speeds, as every run takes it (a set point of 10 m/s² put the Jackal's
    // at 2.019 m/s, above its 2 m/s, and the report said so while the runs started at 2).
    let v0_mps = v0_mps.clamp(ControllerConfig::default().regulator.v_min_mps, params.max_speed_mps);
    // The factors only sum a_w (`apply` ignores them otherwise), and are reported only then.
    let aw_factors = measure.aw_factors.filter(|_| measure.measure == Measure::Iso2631);
    Ok(Tuned { measure: measure.measure, aw_factors, r0: tuning.r0, v0_mps, fit: group.fit })
}

impl Tuned {
    /// The measure it was tuned on, at its set point.
    fn bench_measure(&self) -> BenchMeasure {
        BenchMeasure { measure: self.measure, set_point: Some(self.r0), aw_factors: self.aw_factors }
    }
}

/// Runs the benchmark of `vehicle` with `law` over `seeds`, on all cores; `progress` hears
/// each finished run with the number done and the total.
pub fn run(
    vehicle: BenchVehicle,
    law: RegulatorLaw,
    measure: BenchMeasure,
    seeds: &[u64],
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<Benchmark, SimError> {
    let tuned = tune(vehicle, measure)?;
    let base = controller(vehicle, law, &tuned)?;
    let cases: Vec<(&str, u64)> =
        vehicle.terrains().iter().flat_map(|&t| seeds.iter().map(move |&s| (t, s))).collect();
    let done = std::sync::atomic::AtomicUsize::new(0);
    let runs = cases
        .par_iter()
        .map(|&(terrain, seed)| {
            let run = one(vehicle, &base, terrain, seed);
            progress(done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1, cases.len());
            run
        })
        .collect::<Result<Vec<_>, SimError>>()?;
    Ok(Benchmark {
        vehicle,
        regulator: law,
        measure: tuned.measure,
        aw_factors: tuned.aw_factors,
        r0: tuned.r0,
        v0_mps: tuned.v0_mps,
        slope: tuned.fit.slope,
        runs,
    })
}

fn one(
    vehicle: BenchVehicle,
    base: &ControllerConfig,
    terrain: &str,
    seed: u64,
) -> Result<BenchRun, SimError> {
    let r0 = base.regulator.r0;
    let v_lim = base.regulator.v_lim_mps;
    let scenario = Scenario {
        name: format!("{}-{terrain}-{seed}", vehicle.name()),
        seed,
        time_limit_s: 2.0 * PATH_M / base.regulator.v_min_mps.max(0.05),
        after_arrival_s: 0.0,
        physics_hz: 1000.0,
        vehicle: vehicle.preset(),
        terrain: vec![TerrainSegment { from_m: 0.0, surface: SurfaceRef::Preset(terrain.into()) }],
        controller: ControllerConfig { mode: Mode::ClosedLoop, ..base.clone() },
    };
    let resolved = scenario.resolve_with_imu_rate()?;
    let closed = simulate(&resolved)?;
    // The oracle drives the very ground of the run (looped).
    let ground = lqri_sim::run::path_profile_length_m(&resolved);
    let settings = CurveSettings {
        seed,
        duration_s: ORACLE_CURVE_S,
        controller: resolved.scenario.controller.clone(),
        profile_length_m: Some(ground),
    };
    let (preset, surface) = (vehicle.preset(), SurfaceRef::Preset(terrain.into()));
    let speeds = lqri_fit::curve::curve_speeds(v_lim);
    let long = CurveSettings { duration_s: ORACLE_SHARE_S, ..settings.clone() };
    let (oracle_speed_mps, ratios) = match oracle_speed_on(&preset, &surface, &speeds, &settings, r0)? {
        Some(v) => {
            crate::oracle::refined(v, v_lim, r0, |v| constant_speed_ratios(&preset, &surface, v, &long))?
        }
        None => (v_lim, constant_speed_ratios(&preset, &surface, v_lim, &long)?),
    };
    let oracle_exceed_fraction = metrics::share(&ratios, |r| *r > EXCEED_FACTOR * r0);
    let mut open = scenario.clone();
    open.controller.mode = Mode::OpenLoop;
    open.controller.regulator.v0_mps = oracle_speed_mps;
    open.controller.regulator.v_lim_mps = v_lim.max(oracle_speed_mps);
    open.controller.regulator.v_min_mps = open.controller.regulator.v_min_mps.min(oracle_speed_mps);
    let oracle = simulate(&open.resolve_with_imu_rate()?)?;
    Ok(BenchRun {
        terrain: terrain.into(),
        seed,
        time_s: closed.reached_at_s,
        oracle_time_s: oracle.reached_at_s,
        oracle_speed_mps,
        exceed_fraction: metrics::exceed_fraction(&closed, r0),
        oracle_exceed_fraction,
        reached: closed.reached_at_s.is_some(),
        median_over_set_point: metrics::median_over_set_point(&closed, r0),
        oracle_median_over_set_point: (!ratios.is_empty())
            .then(|| metrics::median(ratios.iter().map(|r| r / r0))),
    })
}
