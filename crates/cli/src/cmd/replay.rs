//! `lqri experiment replay`: the regulator against the oracle on real recorded ground.

use lqri_experiments::replay::{self, Replay, ReplayRun, ReplaySettings};
use lqri_replay::RecordedGround;
use lqri_replay::plant::MIN_DRIVING_MPS;

use super::experiment::{ExperimentArgs, progress_bar};
use crate::failure::{Classify, Failure, usage_error};

/// The fastest speed a set point may be asked for, m/s: the Husky's top speed.
const MAX_AT_SPEED_MPS: f64 = 1.0;

/// Runs `lqri experiment replay`.
pub fn run(args: &ExperimentArgs) -> Result<String, Failure> {
    if args.runs.is_some() || args.mcap.is_some() || args.vehicle.is_some() {
        return Err(usage_error(
            "experiment replay takes LOGs, --label, --at-speed-mps, --regulator, --measure, --target-aw-mps2, \
             --vector-sum, --seeds, --seed, --json and --out \
             (not --runs, --mcap or --vehicle: the robot is the recordings' Husky)",
        ));
    }
    let law = super::benchmark::law(args)?;
    let mut measure = super::benchmark::measure(args)?;
    super::benchmark::law_fits(law, measure)?;
    if !args.at_speed_mps.is_empty() {
        if args.target_aw_mps2.is_some() {
            return Err(usage_error(
                "--at-speed-mps chooses a set point per speed, --target-aw-mps2 one for every terrain: give one \
                 or the other",
            ));
        }
        // Each speed's own median a_w, as with r.
        measure.set_point = None;
    }
    // The robot defaults' floor: the limit never goes below it, so a set point under it is
    // one the controller could never drive.
    let floor = lqri_core::ControllerConfig::default().regulator.v_min_mps.max(MIN_DRIVING_MPS);
    for (i, &v) in args.at_speed_mps.iter().enumerate() {
        if !(v.is_finite() && v >= floor && v <= MAX_AT_SPEED_MPS) {
            let allowed = format!(
                "{floor} to {MAX_AT_SPEED_MPS} m/s (the robot defaults' regulator.v_min_mps to the Husky's top speed)"
            );
            return Err(lqri_core::ConfigError::new("--at-speed-mps", v, allowed)).usage();
        }
        if args.at_speed_mps.iter().take(i).any(|&w| w == v) {
            return Err(usage_error(format!("--at-speed-mps {v} is given twice")));
        }
    }
    let seeds: Vec<u64> = super::experiment::seed_range(args.seed, args.seeds.unwrap_or(1))?.collect();
    // The figure's folder, checked before the runs (with --json alone there is none).
    let figure_dir = super::experiment::output_folder(args, "replay")?;
    let factors = crate::cmd::analyze::vector_sum_for(args.vector_sum.as_deref(), measure.measure)?;
    let grounds = grounds(args, factors)?;
    band_warnings(&grounds, measure.measure);
    let speed_range_mps = (floor, MAX_AT_SPEED_MPS);
    if args.at_speed_mps.is_empty() && measure.set_point.is_none() {
        unreachable_speed_warnings(&grounds, speed_range_mps);
    }
    let bar = progress_bar("experiment replay", "runs");
    let settings =
        ReplaySettings { at_speeds_mps: &args.at_speed_mps, speed_range_mps, law, measure, seeds: &seeds };
    let result = replay::run(&grounds, &settings, &|done, total| {
        super::experiment::advance(bar.as_ref(), done, total)
    });
    if let Some(b) = &bar {
        b.finish_and_clear();
    }
    // The settings were checked above: what fails now is in the recordings, but for a speed
    // asked for whose set point the measure does not take (the flag's value to change).
    let result = match result {
        Err(e @ lqri_replay::ReplayError::SetPointRange { .. }) if !args.at_speed_mps.is_empty() => {
            return Err(e).usage();
        }
        other => other.data()?,
    };
    unmet_set_point_warnings(&result);
    if let Some(dir) = &figure_dir {
        figure(dir, &result)?;
    }
    if args.json {
        return Ok(format!("{}\n", serde_json::to_string(&result).data()?));
    }
    Ok(crate::cmd::replay_table::table(&result))
}

/// Each set point whose oracle does not meet it, said: no speed the robot drives meets it there
/// (at 0.01 m/s² every oracle was the floor, its median ×4–26, and every run "passed").
fn unmet_set_point_warnings(result: &Replay) {
    for sp in result.set_points.iter().filter(|sp| !sp.met()) {
        crate::failure::note(&format!(
            "warning: terrain {}: at {:.3} m/s, the speed the oracle was given, the plant's median {} is {:.2} times \
             the set point: no speed from 0.1 to 1 m/s meets it there, so its runs test little",
            sp.terrain,
            sp.at_speed_mps,
            result.measure.symbol(),
            sp.median_over_set_point
        ));
    }
}

/// Each recorded speed no set point is chosen at, said: beyond the robot's floor or top speed
/// (`range`), neither the law nor the oracle can drive it. (It was run, and the oracle drove
/// the top speed where its set point was at 1.5 m/s.)
fn unreachable_speed_warnings(grounds: &[RecordedGround], (low, high): (f64, f64)) {
    for g in grounds {
        for s in g.speeds.iter().filter(|s| !(low..=high).contains(&s.speed_mps)) {
            crate::failure::note(&format!(
                "warning: terrain {}: its recorded speed {:.3} m/s is beyond the {low}-{high} m/s the robot defaults \
                 drive (regulator.v_min_mps to the Husky's top speed), so no set point is chosen there (its \
                 windows still play, and the plant's check holds it out)",
                g.label, s.speed_mps
            ));
        }
    }
}

/// What each IMU rate among the grounds leaves out of `a_w`'s band, said once a rate, with the
/// terrains recorded at it (as `analyze`, `tune`, `config` and the node say it).
fn band_warnings(grounds: &[RecordedGround], measure: lqri_core::Measure) {
    // A rate estimated from stamps (100.000000000002 Hz) is one IMU's rate to the 0.01 Hz.
    let rate = |g: &RecordedGround| (g.fs_hz * 100.0).round() / 100.0;
    let mut said: Vec<f64> = Vec::new();
    for g in grounds {
        let hz = rate(g);
        if said.contains(&hz) {
            continue;
        }
        said.push(hz);
        if let Some(w) = measure.band_left_out(g.fs_hz) {
            let at: Vec<&str> = grounds.iter().filter(|o| rate(o) == hz).map(|o| o.label.as_str()).collect();
            crate::failure::note(&format!("warning: the recordings of {} at {hz} Hz: {w}", at.join(", ")));
        }
    }
}

/// The recorded grounds: the built-in ones without LOGs; else the LOGs grouped by `--label`
/// (one per LOG, or none: each LOG its own terrain), in order of first appearance.
/// With `factors`, read for the vector sum (x, y and z).
fn grounds(args: &ExperimentArgs, factors: Option<[f64; 3]>) -> Result<Vec<RecordedGround>, Failure> {
    if args.logs.is_empty() {
        if !args.label.is_empty() {
            return Err(usage_error("--label names the terrains of LOGs; none was given"));
        }
        return match factors {
            Some(k) => lqri_replay::builtin::grounds_summed(k),
            None => lqri_replay::builtin::grounds(),
        }
        .data();
    }
    crate::cmd::log_args::labels_fit(&args.label, args.logs.len())?;
    if args.logs.iter().any(|l| l.is_empty() || l.split(',').any(str::is_empty)) {
        return Err(usage_error("a LOG is empty: give a file, a folder or IMU.csv,WHEELS.csv"));
    }
    // A pair's IMU file is its first; a bag or an MCAP file is itself. Two LOGs on one IMU
    // would count its windows twice, and a speed with too few could pass the minimum.
    crate::cmd::log_args::given_once(&args.logs, "'s IMU", |l| {
        lqri_logs::inputs::resolved_files(l.split(',').next().unwrap_or(l))
    })?;
    let mut terrains: Vec<(&str, Vec<lqri_fit::RunLog>)> = Vec::new();
    let mut recordings = Vec::with_capacity(args.logs.len());
    for (i, spec) in args.logs.iter().enumerate() {
        let label = args.label.get(i).unwrap_or(spec).as_str();
        let run = match factors {
            Some(_) => lqri_fit::load_run_xyz(spec),
            None => lqri_fit::load_run(spec),
        }
        .data()?;
        // A copy would count its windows twice, and a speed with too few could pass the minimum.
        let this = crate::cmd::log_args::Recording::of(&run.az);
        crate::cmd::log_args::once_per_recording(&recordings, &run.name, &this)?;
        recordings.push((run.name.clone(), this));
        match terrains.iter_mut().find(|(l, _)| *l == label) {
            Some((_, runs)) => runs.push(run),
            None => terrains.push((label, vec![run])),
        }
    }
    // As `tune` leaves out a log with no usable window, a terrain with no speed the plant
    // can play is left out with a warning while others remain (the public BorealTC set has
    // runs of a few steady windows each).
    let mut grounds = Vec::new();
    let mut first_missing = None;
    for (label, runs) in &terrains {
        let ground = match factors {
            Some(k) => RecordedGround::from_runs_summed(label, runs, k),
            None => RecordedGround::from_runs(label, runs),
        };
        match ground {
            Ok(g) => {
                if g.beyond_range_samples > 0 {
                    crate::failure::note(&format!(
                        "warning: terrain {label}: {} IMU readings beyond ±{} m/s² (16 g): the node takes them for no measurement, so their windows are left out",
                        g.beyond_range_samples,
                        lqri_core::error::fixed(lqri_core::config::DEFAULT_IMU_RANGE_MPS2, 1)
                    ));
                }
                for log in &g.unused_logs {
                    crate::failure::note(&format!(
                        "warning: terrain {label}: {log} has no straight, steady window with vibration in it: left out"
                    ));
                }
                grounds.push(g);
            }
            Err(e @ lqri_replay::ReplayError::NoSpeed { .. }) => {
                crate::failure::note(&format!("warning: {e}: left out"));
                first_missing.get_or_insert(e);
            }
            Err(e) => return Err(e).data(),
        }
    }
    match first_missing {
        Some(e) if grounds.is_empty() => Err(e).data(),
        _ => Ok(grounds),
    }
}

/// The runs against the oracle, as `DIR/replay-LAW.svg` and `.png`.
fn figure(dir: &std::path::Path, r: &Replay) -> Result<(), Failure> {
    use anyhow::Context;
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display())).data()?;
    let names: Vec<String> = r.runs.iter().map(case_name).collect();
    let points: Vec<lqri_plot::scatter::BenchPoint<'_>> = r
        .runs
        .iter()
        .zip(&names)
        .filter_map(|(run, name)| {
            Some(lqri_plot::scatter::BenchPoint {
                terrain: name,
                time_difference: run.run.time_difference()?,
                exceed_difference: run.run.exceed_fraction - run.run.oracle_exceed_fraction,
            })
        })
        .collect();
    let summed = if r.aw_factors.is_some() { " (vector sum)" } else { "" };
    let title = format!(
        "Real ground (replayed Husky recordings), {} law on {}{summed} against the oracle: {} runs",
        r.regulator.as_str(),
        r.measure.symbol(),
        r.runs.len()
    );
    // The factors in the name: a comfort and a health run into one folder keep both figures.
    let tag = super::benchmark::file_tag(r.measure, r.aw_factors);
    let stem = dir.join(format!("replay-{}{tag}", r.regulator.as_str()));
    for ext in ["svg", "png"] {
        let path = lqri_files::with_ext(&stem, ext);
        lqri_plot::scatter::write_bench_figure(&path, &title, &points).data()?;
        crate::failure::note(&format!("wrote {}", path.display()));
    }
    Ok(())
}

/// A case's name: its terrain at its speed.
pub(crate) fn case_name(run: &ReplayRun) -> String {
    format!("{} at {:.2}", run.run.terrain, run.at_speed_mps)
}
