//! `lqri experiment benchmark`: the regulator against the oracle on every terrain of a robot.

use lqri_core::Measure;
use lqri_core::regulator::RegulatorLaw;
use lqri_experiments::benchmark::{self, BenchMeasure, BenchRun, BenchVehicle, Benchmark};

use super::experiment::{ExperimentArgs, progress_bar};
use crate::failure::{Classify, Failure, usage_error};

/// Runs `lqri experiment benchmark`.
pub fn run(args: &ExperimentArgs) -> Result<String, Failure> {
    if args.runs.is_some() || args.mcap.is_some() {
        return Err(usage_error(
            "experiment benchmark takes --vehicle, --regulator, --measure, --target-aw-mps2, --vector-sum, --seeds, \
             --seed, --json and --out (not --runs or --mcap)",
        ));
    }
    let vehicle = match args.vehicle.as_deref() {
        None => return Err(usage_error("experiment benchmark needs --vehicle jackal or --vehicle husky")),
        Some(name) => BenchVehicle::from_name(name)
            .ok_or_else(|| usage_error(format!("--vehicle {name}: the benchmark knows jackal and husky")))?,
    };
    let law = law(args)?;
    let mut measure = measure(args)?;
    measure.aw_factors = crate::cmd::analyze::vector_sum_for(args.vector_sum.as_deref(), measure.measure)?;
    law_fits(law, measure)?;
    let seeds: Vec<u64> = super::experiment::seed_range(args.seed, args.seeds.unwrap_or(1))?.collect();
    // The figure's folder, checked before the runs (with --json alone there is none).
    let figure_dir = super::experiment::output_folder(args, "benchmark")?;
    let bar = progress_bar(&format!("experiment benchmark {}", vehicle.name()), "runs");
    let result = benchmark::run(vehicle, law, measure, &seeds, &|done, total| {
        super::experiment::advance(bar.as_ref(), done, total)
    });
    if let Some(b) = &bar {
        b.finish_and_clear();
    }
    let result = result.usage()?;
    if let Some(dir) = &figure_dir {
        figure(dir, &result)?;
    }
    if args.json {
        return Ok(format!("{}\n", serde_json::to_string(&result).data()?));
    }
    Ok(table(&result))
}

/// The default set point of `--measure iso2631`, m/s²: ISO 2631-1 Annex C's "a little
/// uncomfortable" band (0.315–0.63 m/s²), near its middle.
pub(crate) const DEFAULT_TARGET_AW_MPS2: f64 = 0.5;

/// `--measure NAME` [default: ratio]; `r` names the ratio too, as `analyze --measure r` does.
pub(crate) fn measure_named(name: Option<&str>) -> Result<Measure, Failure> {
    match name {
        None | Some("r") => Ok(Measure::Ratio),
        Some(name) => Measure::from_name(name)
            .ok_or_else(|| usage_error(format!("--measure {name}: ratio (or r) or iso2631"))),
    }
}

/// A set point `a_w` given as a number (m/s²) or as an Annex C class it keeps the ride
/// within, checked against the measure's range.
pub(crate) fn aw_set_point(text: &str) -> Result<f64, Failure> {
    use lqri_core::comfort::classes::{CLASSES, set_point_of};
    let text = text.trim();
    let Some(a) = text.parse::<f64>().ok().or_else(|| set_point_of(text)) else {
        let known: Vec<&str> = CLASSES.iter().take(CLASSES.len() - 1).map(|c| c.key).collect();
        let last = CLASSES
            .last()
            .is_some_and(|c| c.key.eq_ignore_ascii_case(text) || c.name.eq_ignore_ascii_case(text));
        let why = if last {
            "a class with no upper end, so no set point keeps a ride within it"
        } else {
            "neither a number nor a class"
        };
        return Err(usage_error(format!(
            "--target-aw-mps2 {text}: {why}; give a number of m/s^2 or an ISO 2631-1 Annex C class: {}",
            known.join(", ")
        )));
    };
    if !Measure::Iso2631.admits_set_point(a) {
        let (low, high) = Measure::Iso2631.set_point_range();
        return Err(lqri_core::ConfigError::new("--target-aw-mps2", a, format!("[{low}, {high}] m/s²")))
            .usage();
    }
    Ok(a)
}

/// `--measure` and `--target-aw-mps2`, checked: the measure and its set point (none for `r`,
/// whose set point the benchmark tunes per robot).
pub(crate) fn measure(args: &ExperimentArgs) -> Result<BenchMeasure, Failure> {
    let measure = measure_named(args.measure.as_deref())?;
    match (measure, args.target_aw_mps2.as_deref()) {
        (Measure::Ratio, Some(_)) => {
            Err(usage_error("--target-aw-mps2 is the set point of --measure iso2631"))
        }
        (Measure::Ratio, None) => Ok(BenchMeasure::RATIO),
        (Measure::Iso2631, a) => {
            let a = a.map_or(Ok(DEFAULT_TARGET_AW_MPS2), aw_set_point)?;
            Ok(BenchMeasure::iso2631(a))
        }
    }
}

/// The paper's law integrates `K_i·(r0 − r)`: its gain is in m/s per unit of `r`, so it does
/// not regulate `a_w` (the configuration refuses it too; here the flags are named).
pub(crate) fn law_fits(law: RegulatorLaw, measure: BenchMeasure) -> Result<(), Failure> {
    if law == RegulatorLaw::Paper && measure.measure == Measure::Iso2631 {
        return Err(usage_error(
            "--regulator paper with --measure iso2631: the paper's gain K_i is in m/s per unit of r; \
             a_w takes the scale-free law",
        ));
    }
    Ok(())
}

/// `--regulator`'s law [default: scale-free].
pub(crate) fn law(args: &ExperimentArgs) -> Result<RegulatorLaw, Failure> {
    match args.regulator.as_deref() {
        None => Ok(RegulatorLaw::ScaleFree),
        Some(name) => RegulatorLaw::from_name(name)
            .ok_or_else(|| usage_error(format!("--regulator {name}: paper or scale-free"))),
    }
}

/// The runs against the oracle, as `DIR/benchmark-VEHICLE-LAW[-iso2631[-vector-sum-KX-KY-KZ]].svg`
/// and `.png`.
fn figure(dir: &std::path::Path, b: &Benchmark) -> Result<(), Failure> {
    use anyhow::Context;
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display())).data()?;
    let points: Vec<lqri_plot::scatter::BenchPoint<'_>> = b
        .runs
        .iter()
        .filter_map(|r| {
            Some(lqri_plot::scatter::BenchPoint {
                terrain: &r.terrain,
                time_difference: r.time_difference()?,
                exceed_difference: r.exceed_fraction - r.oracle_exceed_fraction,
            })
        })
        .collect();
    let title = format!(
        "{} with the {} law against the oracle: {} runs, {}",
        b.vehicle.name(),
        b.regulator.as_str(),
        b.runs.len(),
        set_point_text(b.measure, b.r0)
    ) + if b.aw_factors.is_some() { " (vector sum)" } else { "" };
    let stem = dir.join(format!(
        "benchmark-{}-{}{}",
        b.vehicle.name(),
        b.regulator.as_str(),
        file_tag(b.measure, b.aw_factors)
    ));
    for ext in ["svg", "png"] {
        let path = lqri_files::with_ext(&stem, ext);
        lqri_plot::scatter::write_bench_figure(&path, &title, &points).data()?;
        crate::failure::note(&format!("wrote {}", path.display()));
    }
    Ok(())
}

/// The set point as the measure says it: `r0 = 0.100000`, or `a_w set point 0.500 m/s²`.
pub(crate) fn set_point_text(measure: Measure, r0: f64) -> String {
    match measure {
        Measure::Ratio => format!("r0 = {}", lqri_core::error::fixed(r0, 6)),
        Measure::Iso2631 => format!("a_w set point {} m/s²", lqri_core::error::fixed(r0, 3)),
    }
}

/// What a figure's file name adds for the measure: nothing for `r`, `-iso2631` for `a_w`, and
/// `-vector-sum-KX-KY-KZ` after it for the vector sum.
pub(crate) fn file_tag(measure: Measure, aw_factors: Option<[f64; 3]>) -> String {
    let summed = aw_factors.map_or(String::new(), |[kx, ky, kz]| format!("-vector-sum-{kx}-{ky}-{kz}"));
    match measure {
        Measure::Ratio => String::new(),
        Measure::Iso2631 => format!("-{}{summed}", measure.as_str()),
    }
}

/// Whether a run's oracle is at the floor `v_min` or the top speed `V_lim`: the set point met
/// at no speed between them.
fn at_a_limit(b: &Benchmark) -> impl Fn(&BenchRun) -> bool {
    let v_min = lqri_core::ControllerConfig::default().regulator.v_min_mps;
    let v_lim =
        lqri_sim::vehicle::VehicleParams::preset(b.vehicle.name()).map_or(f64::INFINITY, |p| p.max_speed_mps);
    move |r: &BenchRun| {
        r.oracle_speed_mps <= v_min * (1.0 + 1e-9) || r.oracle_speed_mps >= v_lim * (1.0 - 1e-9)
    }
}

/// Per terrain: how many runs arrived, how many met each bar, and the median differences.
fn table(b: &Benchmark) -> String {
    let mut out = format!(
        "benchmark: {} with the {} law, {}{}, V0 = {} m/s, {} runs of {} m\n\n",
        b.vehicle.name(),
        b.regulator.as_str(),
        set_point_text(b.measure, b.r0),
        b.aw_factors.map_or(String::new(), |[kx, ky, kz]| format!(
            " (ISO 2631-1's vector sum over the IMU's x, y and z, factors {kx}, {ky}, {kz})"
        )),
        lqri_core::error::fixed(b.v0_mps, 3),
        b.runs.len(),
        benchmark::PATH_M
    );
    out += &format!(
        "{:<12} {:>5} {:>8} {:>10} {:>10} {:>14} {:>12} {:>12}\n",
        "terrain", "runs", "reached", "time ±10%", "exceed ok", "oracle m/s", "time diff", "exceed diff"
    );
    let pinned = at_a_limit(b);
    let mut any_pinned = false;
    for terrain in b.vehicle.terrains() {
        let runs: Vec<&BenchRun> = b.runs.iter().filter(|r| r.terrain == *terrain).collect();
        let mark = if runs.iter().any(|r| pinned(r)) { "*" } else { " " };
        any_pinned |= mark == "*";
        let count = |f: fn(&BenchRun) -> bool| runs.iter().filter(|r| f(r)).count();
        let median = |mut v: Vec<f64>| {
            v.sort_by(f64::total_cmp);
            lqri_core::stats::quantile_sorted(&v, 0.5)
        };
        let time = median(runs.iter().filter_map(|r| r.time_difference()).collect());
        let exceed = median(runs.iter().map(|r| r.exceed_fraction - r.oracle_exceed_fraction).collect());
        let speed = median(runs.iter().map(|r| r.oracle_speed_mps).collect());
        out += &format!(
            "{:<12} {:>5} {:>8} {:>10} {:>10} {:>14} {:>+11.1}% {:>+9.1} pt\n",
            terrain,
            runs.len(),
            count(|r| r.reached),
            count(BenchRun::time_ok),
            count(BenchRun::exceed_ok),
            format!("{}{mark}", lqri_core::error::fixed(speed, 3)),
            100.0 * time,
            100.0 * exceed
        );
    }
    out += "\ntime ±10%: travel time within 10 % of the oracle's; exceed ok: share of windows above\n\
            1.2·r0 at most the oracle's + 10 points; diffs are medians, closed loop − oracle.\n";
    if any_pinned {
        out += "* some oracles are at the floor or the top speed: no speed between meets the set point\n  \
                there, and those runs show only that the law holds the limit.\n";
    }
    if b.aw_factors.is_some() {
        out += lqri_sim::SIMULATED_HORIZONTAL_NOTE;
    }
    out
}
