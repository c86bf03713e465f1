//! The paper's experiments (§5) on the simulator: the runs, the oracle speed of each surface,
//! the claims C1–C7 checked with their numbers, figures (drawn by `lqri-plot`), CSV
//! series and a Markdown report; the benchmark against the oracle ([`benchmark`]), and the
//! same on real recorded ground ([`replay`], on `lqri-replay`'s plant).

pub mod benchmark;
pub mod claims;
pub mod definitions;
pub mod metrics;
mod oracle;
pub mod output;
pub mod quality;
pub mod replay;

use std::collections::BTreeMap;

use lqri_core::Mode;
use lqri_fit::curve::{constant_speed_ratios, oracle_speed_on};
use lqri_sim::constant::CurveSettings;
use lqri_sim::scenario::{SurfaceRef, VehicleRef};
use lqri_sim::{RunResult, Scenario, SimError, simulate};
use rayon::prelude::*;

pub use claims::{Claim, Setting};
pub use definitions::{Experiment, RunId, RunSpec};
pub use metrics::{RunMetrics, metrics};

pub use lqri_fit::curve::curve_speeds;

/// The best constant speed on one surface and how it does on the paper's path.
#[derive(Debug, Clone, PartialEq)]
pub struct Oracle {
    /// The surface.
    pub terrain: String,
    /// Constant speed at which the median `r` equals `r0`, m/s (`V_lim` if it never does).
    pub speed_mps: f64,
    /// The open-loop run at that speed.
    pub run: RunResult,
    /// Its metrics.
    pub metrics: RunMetrics,
    /// Share of windows with `r > 1.2·r0` at the oracle speed over `ORACLE_SHARE_S` on the
    /// path's ground, looped: the oracle's own scatter, measured with far more windows than
    /// one pass of the 15 m path has.
    pub exceed_fraction: f64,
}

/// Simulated time per speed of the oracle's curve, s: long enough that the median of its
/// windows, and so the oracle speed, does not hang on a handful of them.
pub const ORACLE_CURVE_S: f64 = 180.0;

/// Length of the constant-speed run that measures the oracle's exceedance share, s.
pub const ORACLE_SHARE_S: f64 = 300.0;

/// A run with its metrics.
#[derive(Debug, Clone, PartialEq)]
pub struct RunOutcome {
    /// What was run.
    pub spec: RunSpec,
    /// The time series.
    pub result: RunResult,
    /// Its summary.
    pub metrics: RunMetrics,
    /// Wall time the simulation took on its thread, s (not part of any output file, which
    /// must not depend on the machine).
    pub compute_s: f64,
}

/// Everything an experiment produced.
#[derive(Debug, Clone, PartialEq)]
pub struct Outcome {
    /// Which experiment.
    pub experiment: Experiment,
    /// Its seed.
    pub seed: u64,
    /// Set point and speeds.
    pub setting: Setting,
    /// The runs, in definition order.
    pub runs: Vec<RunOutcome>,
    /// The oracle of each single surface.
    pub oracles: Vec<Oracle>,
    /// The claims the runs allow checking.
    pub claims: Vec<Claim>,
    /// Simulated time of the path runs, s.
    pub simulated_s: f64,
    /// Processor time those runs took, summed over threads, s.
    pub compute_s: f64,
}

/// Runs `experiment` with `seed`, on all cores; `progress` is called after each run finishes
/// with the number done and the total.
pub fn run(
    experiment: Experiment,
    seed: u64,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<Outcome, SimError> {
    let mut specs = experiment.runs(seed);
    if experiment == Experiment::ConcreteMulch {
        // C5 compares with concrete alone.
        specs.extend(
            Experiment::Concrete
                .runs(seed)
                .into_iter()
                .filter(|s| s.scenario.controller.mode == Mode::ClosedLoop),
        );
    }
    let terrains = experiment.oracle_terrains();
    let total = specs.len() + terrains.len();
    let done = std::sync::atomic::AtomicUsize::new(0);
    let tick = || progress(done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1, total);
    let runs: Vec<RunOutcome> = specs
        .par_iter()
        .map(|spec| {
            let start = std::time::Instant::now();
            let result = simulate(&spec.scenario.resolve()?)?;
            let compute_s = start.elapsed().as_secs_f64();
            let metrics = metrics(&result, spec.scenario.controller.regulator.r0);
            tick();
            Ok(RunOutcome { spec: spec.clone(), result, metrics, compute_s })
        })
        .collect::<Result<_, SimError>>()?;
    let oracles = terrains
        .par_iter()
        .map(|terrain| {
            let o = oracle(terrain, seed);
            tick();
            o
        })
        .collect::<Result<Vec<_>, SimError>>()?;
    let base = specs.first().map(|s| s.scenario.controller.regulator).unwrap_or_default();
    let setting = Setting { r0: base.r0, v0_mps: base.v0_mps, v_lim_mps: base.v_lim_mps };
    let by_id: BTreeMap<RunId, RunResult> = runs.iter().map(|r| (r.spec.id, r.result.clone())).collect();
    let claims = claims::evaluate(&by_id, setting);
    let simulated_s = runs.iter().filter_map(|r| r.result.rows.last()).map(|row| row.t_s).sum();
    let compute_s = runs.iter().map(|r| r.compute_s).sum();
    Ok(Outcome { experiment, seed, setting, runs, oracles, claims, simulated_s, compute_s })
}

/// The oracle of `terrain` for the paper's path with `seed`: the curve on that path's ground
/// (looped), the crossing speed, and an open-loop run at it.
pub fn oracle(terrain: &str, seed: u64) -> Result<Oracle, SimError> {
    let paper = Scenario::paper("oracle", &[(0.0, terrain)], Mode::OpenLoop, 4.0, seed);
    let v_lim = paper.controller.regulator.v_lim_mps;
    let (vehicle, surface) = (VehicleRef::Preset("jackal".into()), SurfaceRef::Preset(terrain.into()));
    // The oracle drives the very ground of the paper's path (looped), so that it is compared
    // with the closed loop on the same terrain rather than on another random stretch of it.
    let ground = lqri_sim::run::path_profile_length_m(&paper.resolve()?);
    let settings = CurveSettings {
        seed,
        duration_s: ORACLE_CURVE_S,
        profile_length_m: Some(ground),
        ..CurveSettings::default()
    };
    let r0 = paper.controller.regulator.r0;
    let speed = oracle_speed_on(&vehicle, &surface, &curve_speeds(v_lim), &settings, r0)?.unwrap_or(v_lim);
    let long = CurveSettings { duration_s: ORACLE_SHARE_S, ..settings };
    let ratios = constant_speed_ratios(&vehicle, &surface, speed, &long)?;
    let exceed_fraction = metrics::share(&ratios, |r| *r > metrics::EXCEED_FACTOR * r0);
    let mut scenario = Scenario { name: format!("{terrain}-oracle"), ..paper };
    scenario.controller.regulator.v0_mps = speed;
    let run = simulate(&scenario.resolve()?)?;
    let metrics = metrics(&run, scenario.controller.regulator.r0);
    Ok(Oracle { terrain: terrain.into(), speed_mps: speed, run, metrics, exceed_fraction })
}
