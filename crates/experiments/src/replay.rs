//! `lqri experiment replay`: the regulator on real recorded ground. For each terrain and each
//! speed asked for, the set point is the median measure the replay plant gives at that speed (so
//! the oracle is that speed), and 50 m runs with the Husky's robot defaults are judged against
//! it seed by seed, as `experiment benchmark` judges them on the simulator.

use lqri_core::regulator::RegulatorLaw;
use lqri_core::{ControllerConfig, Measure, Mode};
use lqri_fit::curve::{CurvePoint, oracle_speed};
use lqri_replay::validate::{played, slope_beyond, windows_to_play};
use lqri_replay::{RecordedGround, ReplayError, ReplayPlant, Validation, closed_loop, leave_one_out};
use lqri_sim::vehicle::VehicleParams;
use rayon::prelude::*;
use serde::Serialize;

use crate::benchmark::{AW_SLOPE, BenchMeasure, BenchRun, HUSKY_TARGET_MPS, PATH_M};
use crate::metrics::{self, EXCEED_FACTOR};

/// One run on real ground and its oracle.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ReplayRun {
    /// The run, in `experiment benchmark`'s terms (`oracle_speed_mps` is `at_speed_mps`).
    #[serde(flatten)]
    pub run: BenchRun,
    /// The speed the set point was chosen for, m/s.
    pub at_speed_mps: f64,
}

/// A terrain's set point at one speed.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SetPoint {
    /// The terrain.
    pub terrain: String,
    /// The speed, m/s.
    pub at_speed_mps: f64,
    /// The plant's median measure at that speed (`r`, or `a_w` in m/s²): the set point.
    pub r0: f64,
    /// Share of those windows above 1.2·r0: the oracle's.
    pub oracle_exceed_fraction: f64,
    /// Windows it was measured over.
    pub windows: usize,
    /// The speed lies between two recorded speeds (or on one); else the plant extrapolates.
    pub inside: bool,
    /// The slope the plant goes beyond its recorded speeds with.
    pub slope_beyond: f64,
    /// The oracle's windows' median over the set point: 1 where the set point is met, far
    /// from it where no speed the robot drives meets it (the oracle is then the slowest or the
    /// fastest speed tried, and its runs test little).
    pub median_over_set_point: f64,
}

/// How far a set point's oracle may have its median from it and still meet it: beyond, the
/// command warns (a set point of 0.01 m/s² put every oracle at the floor, its median ×4–26).
pub const MET_WITHIN: f64 = 1.1;

impl SetPoint {
    /// Whether the oracle meets the set point (its median within ×/÷ [`MET_WITHIN`]).
    pub fn met(&self) -> bool {
        (1.0 / MET_WITHIN..=MET_WITHIN).contains(&self.median_over_set_point)
    }
}

/// A terrain's recorded speeds, as the plant holds them.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TerrainSpeed {
    /// The terrain.
    pub terrain: String,
    /// Median speed, m/s.
    pub speed_mps: f64,
    /// Straight, steady windows.
    pub windows: usize,
    /// Their median `r`.
    pub r_median: f64,
    /// Standard deviation of their `ln r`.
    pub ln_r_sd: f64,
    /// Their median `a_w` (ISO 2631-1, Wk), m/s², from the same samples.
    pub aw_median_mps2: f64,
}

/// Everything a replay produced.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Replay {
    /// The regulator's law.
    pub regulator: RegulatorLaw,
    /// The measure regulated (the set points are in its unit).
    pub measure: Measure,
    /// The one set point of every terrain, if one was given (else one per speed, the plant's
    /// median there).
    pub set_point: Option<f64>,
    /// The start speed `V0` of every run, m/s.
    pub v0_mps: f64,
    /// The recorded speeds of every terrain.
    pub speeds: Vec<TerrainSpeed>,
    /// The plant's leave-one-out check.
    pub validation: Validation,
    /// With the vector sum: its factors `[k_x, k_y, k_z]` (each window's `a_w` the total);
    /// left out of the JSON without it, as in the benchmark's.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub aw_factors: Option<[f64; 3]>,
    /// The set points.
    pub set_points: Vec<SetPoint>,
    /// Every run.
    pub runs: Vec<ReplayRun>,
}

/// What to run.
#[derive(Debug, Clone, Copy)]
pub struct ReplaySettings<'a> {
    /// Speeds to choose set points for, m/s (empty: each terrain's recorded speeds within
    /// `speed_range_mps`).
    pub at_speeds_mps: &'a [f64],
    /// The speeds a set point can be chosen at, m/s: the robot's floor to its top speed. A
    /// recorded speed beyond them is one neither the law nor the oracle can drive.
    pub speed_range_mps: (f64, f64),
    /// The regulator's law.
    pub law: RegulatorLaw,
    /// The measure regulated (over three axes if the grounds were read for the vector sum);
    /// with a set point given, that set point on every terrain (the
    /// oracle then the speed the plant gives it at), else one per speed.
    pub measure: BenchMeasure,
    /// Seeds: each picks where in the recordings a run starts.
    pub seeds: &'a [u64],
}

/// The Husky's controller for a replay: the robot defaults with `law` and `measure` (with
/// `a_w`, the benchmark's slope for it), its track and top speed, `r0`, the benchmark's start
/// speed, the plant's IMU rate and a 50 m path.
pub fn controller(
    law: RegulatorLaw,
    measure: Measure,
    r0: f64,
    fs_hz: f64,
    vehicle: &VehicleParams,
) -> ControllerConfig {
    let mut c = ControllerConfig::default();
    c.regulator.law = law;
    c.ratio.measure = measure;
    if measure == Measure::Iso2631 {
        c.regulator.slope = AW_SLOPE;
    }
    c.regulator.r0 = r0;
    c.vehicle.track_width_m = vehicle.track_width_m;
    c.regulator.v_lim_mps = vehicle.max_speed_mps;
    c.regulator.v0_mps = HUSKY_TARGET_MPS.clamp(c.regulator.v_min_mps, vehicle.max_speed_mps);
    c.ratio.fs_hz = fs_hz;
    c.tracking.waypoints = vec![[PATH_M, 0.0]];
    c
}

/// Runs the replay over `grounds`; `progress` hears each finished run.
pub fn run(
    grounds: &[RecordedGround],
    settings: &ReplaySettings<'_>,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<Replay, ReplayError> {
    let vehicle = VehicleParams::preset("husky")
        .map_err(|e| ReplayError::Setting(lqri_core::ConfigError::new("vehicle", "husky", e.to_string())))?;
    let validation = leave_one_out(grounds, settings.measure.measure)?;
    let mut set_points = Vec::new();
    let mut slopes = Vec::new();
    for (g, ground) in grounds.iter().enumerate() {
        let others: Vec<&RecordedGround> =
            grounds.iter().enumerate().filter(|(j, _)| *j != g).map(|(_, x)| x).collect();
        let measure = settings.measure.measure;
        let slope = slope_beyond(ground, &others, measure)?;
        slopes.push(slope);
        if let Some(a) = settings.measure.set_point {
            set_points.push((ground, slope, set_point_of(ground, slope, a, measure)?));
            continue;
        }
        let (low, high) = settings.speed_range_mps;
        let speeds: Vec<f64> = if settings.at_speeds_mps.is_empty() {
            ground.speeds.iter().map(|s| s.speed_mps).filter(|v| (low..=high).contains(v)).collect()
        } else {
            settings.at_speeds_mps.to_vec()
        };
        for v in speeds {
            set_points.push((ground, slope, set_point(ground, slope, v, measure)?));
        }
    }
    let cases: Vec<(&RecordedGround, f64, &SetPoint, u64)> = set_points
        .iter()
        .flat_map(|(g, slope, sp)| settings.seeds.iter().map(move |&s| (*g, *slope, sp, s)))
        .collect();
    let done = std::sync::atomic::AtomicUsize::new(0);
    let runs = cases
        .par_iter()
        .map(|&(ground, slope, sp, seed)| {
            let out = one(ground, slope, sp, seed, (settings.law, settings.measure.measure), &vehicle);
            progress(done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1, cases.len());
            out
        })
        .collect::<Result<Vec<_>, ReplayError>>()?;
    let speeds = grounds
        .iter()
        .flat_map(|g| {
            g.speeds.iter().map(|s| TerrainSpeed {
                terrain: g.label.clone(),
                speed_mps: s.speed_mps,
                windows: s.windows(),
                r_median: s.r_median(),
                ln_r_sd: s.ln_r_sd(),
                aw_median_mps2: lqri_core::stats::median(s.aw_mps2.iter().copied()),
            })
        })
        .collect();
    Ok(Replay {
        regulator: settings.law,
        measure: settings.measure.measure,
        set_point: settings.measure.set_point,
        v0_mps: HUSKY_TARGET_MPS,
        speeds,
        validation,
        aw_factors: grounds
            .first()
            .and_then(|g| g.aw_factors)
            .filter(|_| settings.measure.measure == Measure::Iso2631),
        set_points: set_points.into_iter().map(|(_, _, sp)| sp).collect(),
        runs,
    })
}

/// The set point at `v`: the plant's median `measure` over a constant-speed play of the loop
/// there.
fn set_point(ground: &RecordedGround, slope: f64, v: f64, measure: Measure) -> Result<SetPoint, ReplayError> {
    let ratios = played_at(ground, slope, v, measure)?;
    let r0 = lqri_core::stats::median(ratios.iter().copied());
    if !measure.admits_set_point(r0) {
        let (low, high) = measure.set_point_range();
        return Err(ReplayError::SetPointRange {
            terrain: ground.label.clone(),
            speed_mps: v,
            symbol: measure.symbol(),
            unit: if measure.unit().is_empty() { String::new() } else { format!(" {}", measure.unit()) },
            value: r0,
            low,
            high,
        });
    }
    Ok(set_point_with(ground, (measure, slope), v, r0, &ratios))
}

/// The windows of a constant-speed play at `v` of the loop there, in `measure`.
fn played_at(ground: &RecordedGround, slope: f64, v: f64, measure: Measure) -> Result<Vec<f64>, ReplayError> {
    let mut plant = ReplayPlant::new(ground, measure, slope, 0)?;
    let n = windows_to_play(plant.loop_samples(plant.nearest(v)), ground.window_samples);
    played(&mut plant, v, n)
}

/// The set point `a` on `ground`: the oracle is the speed at which the plant's median
/// `measure` is `a`, between the speeds 0.1–1 m/s tried every 0.05 m/s and interpolated, by the
/// benchmark's rule (`lqri_fit::curve::oracle_speed`: the fastest such speed through humps up
/// to 1.2·`a`); the slowest if it is rougher there and does not rise through `a` again, the
/// fastest tried if it is smoother still there.
fn set_point_of(
    ground: &RecordedGround,
    slope: f64,
    a: f64,
    measure: Measure,
) -> Result<SetPoint, ReplayError> {
    let speeds = lqri_fit::curve::curve_speeds(1.0);
    let mut points = Vec::with_capacity(speeds.len());
    for &v in &speeds {
        let m = lqri_core::stats::median(played_at(ground, slope, v, measure)?.iter().copied());
        points.push(CurvePoint { speed_mps: v, r_median: m, r_p10: m, r_p90: m, windows: 0 });
        if m > lqri_fit::curve::HUMP_FACTOR * a {
            break;
        }
    }
    let oracle = oracle_speed(&points, a).unwrap_or_else(|| speeds.last().copied().unwrap_or(1.0));
    let windows = played_at(ground, slope, oracle, measure)?;
    Ok(set_point_with(ground, (measure, slope), oracle, a, &windows))
}

/// The set point `r0` at `v` with the oracle's windows `ratios` there.
fn set_point_with(
    ground: &RecordedGround,
    (measure, slope): (Measure, f64),
    v: f64,
    r0: f64,
    ratios: &[f64],
) -> SetPoint {
    let curve = lqri_replay::curve::MedianCurve::of(ground, measure, slope);
    let above = ratios.iter().filter(|r| **r > EXCEED_FACTOR * r0).count();
    SetPoint {
        terrain: ground.label.clone(),
        at_speed_mps: v,
        r0,
        oracle_exceed_fraction: above as f64 / ratios.len().max(1) as f64,
        windows: ratios.len(),
        inside: curve.inside(v),
        slope_beyond: slope,
        median_over_set_point: lqri_core::stats::median(ratios.iter().copied()) / r0,
    }
}

/// One seed at one set point: the closed loop, and the oracle's constant speed on the same
/// plant from the same place in the recordings.
fn one(
    ground: &RecordedGround,
    slope: f64,
    sp: &SetPoint,
    seed: u64,
    (law, measure): (RegulatorLaw, Measure),
    vehicle: &VehicleParams,
) -> Result<ReplayRun, ReplayError> {
    let mut c = controller(law, measure, sp.r0, ground.fs_hz, vehicle);
    if let Some(k) = ground.aw_factors.filter(|_| measure == Measure::Iso2631) {
        lqri_core::comfort::axes::sum_over_axes(&mut c, k);
    }
    let limit_s = 2.0 * PATH_M / c.regulator.v_min_mps.max(0.05);
    let name = format!("{}-{:.2}-{seed}", ground.label, sp.at_speed_mps);
    // The law and the oracle on the same plant, from the same place in the recordings.
    let on_the_plant = |config: &ControllerConfig| {
        closed_loop::drive(
            &name,
            &mut ReplayPlant::new(ground, measure, slope, seed)?,
            config,
            vehicle,
            limit_s,
        )
    };
    let closed = on_the_plant(&c)?;
    let mut open = c.clone();
    open.mode = Mode::OpenLoop;
    open.regulator.v0_mps = sp.at_speed_mps;
    open.regulator.v_lim_mps = open.regulator.v_lim_mps.max(sp.at_speed_mps);
    open.regulator.v_min_mps = open.regulator.v_min_mps.min(sp.at_speed_mps);
    let oracle = on_the_plant(&open)?;
    Ok(ReplayRun {
        run: BenchRun {
            terrain: ground.label.clone(),
            seed,
            time_s: closed.reached_at_s,
            oracle_time_s: oracle.reached_at_s,
            oracle_speed_mps: sp.at_speed_mps,
            exceed_fraction: metrics::exceed_fraction(&closed, sp.r0),
            oracle_exceed_fraction: sp.oracle_exceed_fraction,
            reached: closed.reached_at_s.is_some(),
            median_over_set_point: metrics::median_over_set_point(&closed, sp.r0),
            oracle_median_over_set_point: metrics::median_over_set_point(&oracle, sp.r0),
        },
        at_speed_mps: sp.at_speed_mps,
    })
}
