//! `lqri simulate`: one scenario on the simulator, its time series and a figure.

use std::path::PathBuf;

use anyhow::Context;
use clap::Args;
use lqri_core::Mode;
use lqri_experiments::metrics::metrics;
use lqri_experiments::output::series_csv;
use lqri_plot::write_run_figure;
use lqri_sim::{Resolved, RunResult, Scenario, simulate};

use crate::failure::{Classify, Failure, usage_error};

/// Flags of `lqri simulate`.
#[derive(Debug, Args)]
pub struct SimulateArgs {
    /// Scenario (TOML) [default: the paper's closed-loop run on concrete].
    #[arg(long)]
    scenario: Option<PathBuf>,
    /// Folder for the CSV series and the figure [default: out/simulate].
    #[arg(long)]
    out: Option<PathBuf>,
    /// Print the default scenario as commented TOML and stop.
    #[arg(long)]
    print_scenario: bool,
    /// Override the scenario's seed.
    #[arg(long)]
    seed: Option<u64>,
    /// Also write the run as a ROS 2 MCAP file (/imu/data, /odom, /cmd_vel, /lqri/status).
    #[arg(long, value_name = "FILE")]
    mcap: Option<PathBuf>,
}

/// The paper's concrete run in closed loop, K_i = 4.
pub fn default_scenario() -> Scenario {
    Scenario::paper("concrete-closed-loop", &[(0.0, "concrete")], Mode::ClosedLoop, 4.0, 1)
}

/// Reads and parses a scenario file. A surface or vehicle named by a file (`surface =
/// "ice.toml"`, as `lqri terrain fit --out` writes one) is read from beside the scenario.
pub fn load_scenario(path: &std::path::Path) -> Result<Scenario, Failure> {
    let mut scenario: Scenario = crate::config_file::parse_file(path)?;
    let beside = |name: &str| path.parent().unwrap_or(std::path::Path::new("")).join(name);
    for segment in &mut scenario.terrain {
        if let lqri_sim::scenario::SurfaceRef::Preset(name) = &segment.surface
            && name.ends_with(".toml")
        {
            let file = beside(name);
            segment.surface = super::terrain::surface_ref(&file.display().to_string())?;
        }
    }
    if let lqri_sim::scenario::VehicleRef::Preset(name) = &scenario.vehicle
        && name.ends_with(".toml")
    {
        scenario.vehicle = super::terrain::vehicle_ref(&beside(name).display().to_string())?.0;
    }
    Ok(scenario)
}

/// Runs `lqri simulate`.
pub fn run(args: &SimulateArgs) -> Result<String, Failure> {
    let mut out = String::new();
    if args.print_scenario {
        // A template: its name left empty, so a copy edited to another robot or ground is
        // named after what it runs.
        let template = Scenario { name: String::new(), ..default_scenario() };
        out.push_str(&template.to_commented_toml().data()?);
        return Ok(out);
    }
    let (resolved, label) = resolved_scenario(args)?;
    let default_dir = PathBuf::from("out").join("simulate");
    let dir = args.out.as_ref().unwrap_or(&default_dir);
    crate::failure::require_out_folder(dir)?;
    // The scenario's name is free text: the files take a safe stem of it, inside --out.
    let stem = dir.join(lqri_files::safe_stem(&resolved.scenario.name, "scenario"));
    let csv = lqri_files::with_ext(&stem, "csv");
    let inputs: Vec<&std::path::Path> = args.scenario.iter().map(|p| p.as_path()).collect();
    for (output, flag) in [
        (csv.clone(), "--out"),
        (lqri_files::with_ext(&stem, "svg"), "--out"),
        (lqri_files::with_ext(&stem, "png"), "--out"),
    ]
    .into_iter()
    .chain(args.mcap.iter().map(|p| (p.clone(), "--mcap")))
    {
        crate::failure::refuse_overwrite(&output, flag, &inputs)?;
    }
    if let Some(mcap) = &args.mcap {
        crate::failure::require_mcap_name(mcap, dir)?;
    }
    let run = simulate(&resolved).with_context(|| label.clone()).usage()?;
    std::fs::create_dir_all(dir).with_context(|| format!("{}: cannot create", dir.display())).data()?;
    lqri_files::write_text(&csv, &series_csv(&run))
        .with_context(|| format!("{}: cannot write", csv.display()))
        .data()?;
    let reg = &resolved.scenario.controller.regulator;
    let labels = lqri_plot::RunLabels {
        r0: reg.r0,
        v0_mps: reg.v0_mps,
        v_lim_mps: reg.v_lim_mps,
        oracle_mps: [None, None],
    };
    write_run_figure(&stem, &run, &labels).data()?;
    if let Some(path) = &args.mcap {
        let about = std::collections::BTreeMap::from([
            ("command".to_owned(), "lqri simulate".to_owned()),
            ("scenario".to_owned(), toml::to_string(&resolved.scenario).unwrap_or_default()),
        ]);
        lqri_sim_robot::mcap_run::write_file(path, &[&run], about).data()?;
    }
    out.push_str(&summary(&run, &resolved));
    let mut written =
        vec![csv.display().to_string(), format!("{}.svg", stem.display()), format!("{}.png", stem.display())];
    written.extend(args.mcap.iter().map(|p| p.display().to_string()));
    crate::failure::note(&format!("wrote {}", written.join(", ")));
    Ok(out)
}

/// The scenario asked for (a file, or the default), its seed set, resolved and checked; and
/// how errors name it.
fn resolved_scenario(args: &SimulateArgs) -> Result<(Resolved, String), Failure> {
    let mut scenario = match &args.scenario {
        Some(path) => load_scenario(path)?,
        None => default_scenario(),
    };
    if let Some(seed) = args.seed {
        scenario.seed = seed;
    }
    let label = args.scenario.as_ref().map_or("the default scenario".to_owned(), |p| p.display().to_string());
    let resolved = scenario.resolve().with_context(|| label.clone()).usage()?;
    if resolved.scenario.controller.tracking.waypoints.is_empty() {
        return Err(usage_error(format!(
            "{label}: controller.tracking.waypoints is empty: a simulation needs a waypoint to drive to"
        )));
    }
    Ok((resolved, label))
}

/// What a run did, in three lines.
fn summary(run: &RunResult, resolved: &Resolved) -> String {
    let mut out = String::new();
    let m = metrics(run, resolved.scenario.controller.regulator.r0);
    outln!(
        out,
        "{}: {} on {}, seed {}",
        run.name,
        run.mode.as_str(),
        run.surfaces.join(" → "),
        resolved.scenario.seed
    );
    match m.time_s {
        Some(t) => {
            outln!(out, "reached the last waypoint at {t:.2} s; mean speed {:.3} m/s", m.mean_speed_mps)
        }
        None => outln!(out, "did NOT reach the last waypoint within {} s", resolved.scenario.time_limit_s),
    }
    outln!(
        out,
        "{} windows; {:.0} % above 1.2·r0 after 5 s; max speed {:.3} m/s",
        run.windows.len(),
        100.0 * m.exceed_fraction,
        m.max_speed_mps
    );
    out
}
