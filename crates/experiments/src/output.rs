//! What an experiment writes: CSV series, figures, `report.md`, the text table and the JSON.

use std::fmt::Write as _;
use std::path::Path;

use lqri_core::Mode;
use lqri_sim::RunResult;
use serde::Serialize;

use crate::{Outcome, RunOutcome};
use lqri_plot::{RunLabels, write_run_figure};

pub use crate::quality::{
    CheckCount, ORACLE_EXCEED_MARGIN, ORACLE_TIME_TOLERANCE, OracleComparison, OracleMean, Robustness,
    oracle_comparisons,
};

/// The time series of a run as CSV, one row per controller tick.
pub fn series_csv(run: &RunResult) -> String {
    let mut s = String::from(
        "t_s,x_m,y_m,theta_rad,cmd_speed_mps,speed_mps,v_max_mps,az_mps2,r,distance_m,surface\n",
    );
    for row in &run.rows {
        let r = row.r.map_or(String::new(), |r| format!("{r}"));
        let surface = run.surfaces.get(row.surface).map_or("", String::as_str);
        let _ = writeln!(
            s,
            "{:.2},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6},{r},{:.6},{surface}",
            row.t_s,
            row.pose.x_m,
            row.pose.y_m,
            row.pose.theta_rad,
            row.cmd_speed_mps,
            row.speed_mps,
            row.v_max_mps,
            row.az_mps2,
            row.distance_m
        );
    }
    s
}

/// An error writing outputs.
#[derive(Debug, thiserror::Error)]
pub enum OutputError {
    /// A file could not be written.
    #[error("{path}: {error}")]
    Io {
        /// The file.
        path: String,
        /// What the system said.
        error: std::io::Error,
    },
    /// A figure could not be drawn.
    #[error(transparent)]
    Figure(#[from] lqri_plot::FigureError),
}

fn write(path: &Path, text: &str) -> Result<(), OutputError> {
    lqri_files::write_text(path, text)
        .map_err(|error| OutputError::Io { path: path.display().to_string(), error })
}

/// Writes every run's CSV and figure, and `report.md`, into `dir`.
pub fn write_all(outcome: &Outcome, dir: &Path) -> Result<(), OutputError> {
    std::fs::create_dir_all(dir)
        .map_err(|error| OutputError::Io { path: dir.display().to_string(), error })?;
    let s = outcome.setting;
    let oracle_of = |surface: Option<&String>| {
        surface.and_then(|t| outcome.oracles.iter().find(|o| o.terrain == *t)).map(|o| o.speed_mps)
    };
    let labels = |run: &lqri_sim::RunResult, v0_mps: f64| RunLabels {
        r0: s.r0,
        v0_mps,
        v_lim_mps: s.v_lim_mps,
        oracle_mps: [oracle_of(run.surfaces.first()), oracle_of(run.surfaces.get(1))],
    };
    for run in outcome.runs.iter().map(|r| &r.result) {
        write(&dir.join(format!("{}.csv", run.name)), &series_csv(run))?;
        write_run_figure(&dir.join(&run.name), run, &labels(run, s.v0_mps))?;
    }
    // An oracle's run is open loop at the oracle speed.
    for o in &outcome.oracles {
        write(&dir.join(format!("{}.csv", o.run.name)), &series_csv(&o.run))?;
        write_run_figure(&dir.join(&o.run.name), &o.run, &labels(&o.run, o.speed_mps))?;
    }
    write(&dir.join("report.md"), &report_markdown(outcome))
}

fn mode_ki(run: &RunOutcome) -> String {
    match run.result.mode {
        Mode::OpenLoop => "open loop".into(),
        Mode::ClosedLoop => format!("closed loop, K_i = {}", run.result.ki),
    }
}

/// The claims as a plain text table (stdout).
pub fn claims_table(outcome: &Outcome) -> String {
    let mut s = format!(
        "experiment {} (seed {}, r0 = {}): {} of {} claims pass\n",
        outcome.experiment.name(),
        outcome.seed,
        outcome.setting.r0,
        outcome.claims.iter().filter(|c| c.pass).count(),
        outcome.claims.len()
    );
    for c in &outcome.claims {
        let _ = writeln!(
            s,
            "{:<3} {:<4}  {}\n          {}",
            c.id,
            if c.pass { "PASS" } else { "FAIL" },
            c.statement,
            c.detail
        );
    }
    for o in oracle_comparisons(outcome) {
        let _ = writeln!(
            s,
            "oracle {:<9} {:.3} m/s: time {:.1} s vs closed loop {:.1} s ({:+.1} %, {}); windows above 1.2·r0 {:.0} % vs {:.0} % ({})",
            o.terrain,
            o.oracle_speed_mps,
            o.oracle_time_s,
            o.closed_time_s,
            100.0 * o.time_difference(),
            if o.time_ok() { "within 10 %" } else { "OUTSIDE 10 %" },
            100.0 * o.oracle_exceed,
            100.0 * o.closed_exceed,
            if o.exceed_ok() { "within +10 points" } else { "OVER +10 points" },
        );
    }
    s
}

/// `report.md`.
pub fn report_markdown(outcome: &Outcome) -> String {
    let s = outcome.setting;
    let mut md = format!(
        "# Experiment `{}`\n\nSeed {}; set point r0 = {}, V0 = {} m/s, V_lim = {} m/s; Clearpath Jackal preset on the \
         built-in simulator, 15 m straight to one waypoint. Regenerate with \
         `lqri experiment {} --seed {}`.\n\n## Claims\n\n| claim | result | what the paper claims | measured |\n|---|---|---|---|\n",
        outcome.experiment.name(),
        outcome.seed,
        s.r0,
        s.v0_mps,
        s.v_lim_mps,
        outcome.experiment.name(),
        outcome.seed
    );
    for c in &outcome.claims {
        let _ = writeln!(
            md,
            "| {} | **{}** | {} | {} |",
            c.id,
            if c.pass { "PASS" } else { "FAIL" },
            c.statement,
            c.detail
        );
    }
    let comparisons = oracle_comparisons(outcome);
    if !comparisons.is_empty() {
        md += "\n## Closed loop against the oracle\n\nThe oracle drives at the constant speed whose median r equals r0, \
               found as `lqri terrain curve` does (180 s at each speed) but on the run's own ground, looped, so \
               that both drive the same terrain. The closed loop should take within 10 % of its time, with a \
               share of windows above 1.2·r0 (after the first 5 s, until arrival) at most 10 points above the \
               oracle's. The oracle's share is measured over 300 s at its speed on that ground, so that it is \
               not itself a handful of windows.\n\n\
               | terrain | oracle speed | oracle time | closed-loop time | difference | oracle above 1.2·r0 | closed loop above 1.2·r0 |\n\
               |---|---|---|---|---|---|---|\n";
        for o in &comparisons {
            let _ = writeln!(
                md,
                "| {} | {:.3} m/s | {:.1} s | {:.1} s | {:+.1} % {} | {:.0} % | {:.0} % {} |",
                o.terrain,
                o.oracle_speed_mps,
                o.oracle_time_s,
                o.closed_time_s,
                100.0 * o.time_difference(),
                if o.time_ok() { "✓" } else { "✗" },
                100.0 * o.oracle_exceed,
                100.0 * o.closed_exceed,
                if o.exceed_ok() { "✓" } else { "✗" },
            );
        }
    }
    md += "\n## Runs\n\n| run | controller | reached | time | mean speed | max speed | windows above 1.2·r0 |\n|---|---|---|---|---|---|---|\n";
    for r in &outcome.runs {
        let m = &r.metrics;
        let _ = writeln!(
            md,
            "| {} | {} | {} | {} | {:.3} m/s | {:.3} m/s | {:.0} % |",
            r.spec.name,
            mode_ki(r),
            if m.reached { "yes" } else { "no" },
            m.time_s.map_or("—".into(), |t| format!("{t:.1} s")),
            m.mean_speed_mps,
            m.max_speed_mps,
            100.0 * m.exceed_fraction
        );
    }
    md += "\n## Figures\n\nTop: r_k of each 1 s window with the r0 line. Bottom: commanded speed, measured speed \
           and V_max. A dashed red line marks a change of surface.\n\n";
    for r in &outcome.runs {
        let _ = writeln!(md, "### {}\n\n![{}]({}.png)\n", r.spec.name, r.spec.name, r.spec.name);
    }
    md
}

#[derive(Serialize)]
struct WindowJson<'a> {
    t_s: f64,
    r: f64,
    v_max_mps: f64,
    speed_mps: f64,
    x_m: f64,
    surface: &'a str,
}

#[derive(Serialize)]
struct RunJson<'a> {
    name: &'a str,
    mode: &'static str,
    ki: f64,
    reached: bool,
    time_s: Option<f64>,
    mean_speed_mps: f64,
    max_speed_mps: f64,
    exceed_fraction: f64,
    windows: Vec<WindowJson<'a>>,
}

#[derive(Serialize)]
struct OracleJson<'a> {
    terrain: &'a str,
    speed_mps: f64,
    time_s: Option<f64>,
}

#[derive(Serialize)]
struct OutcomeJson<'a> {
    experiment: &'static str,
    seed: u64,
    r0: f64,
    runs: Vec<RunJson<'a>>,
    oracle: Vec<OracleJson<'a>>,
    claims: &'a [crate::Claim],
}

/// The outcome as the JSON object of `lqri experiment --json`.
pub fn to_json(outcome: &Outcome) -> Result<String, serde_json::Error> {
    let runs = outcome
        .runs
        .iter()
        .map(|r| RunJson {
            name: &r.spec.name,
            mode: r.result.mode.as_str(),
            ki: r.result.ki,
            reached: r.metrics.reached,
            time_s: r.metrics.time_s,
            mean_speed_mps: r.metrics.mean_speed_mps,
            max_speed_mps: r.metrics.max_speed_mps,
            exceed_fraction: r.metrics.exceed_fraction,
            windows: r
                .result
                .windows
                .iter()
                .map(|w| WindowJson {
                    t_s: w.t_s,
                    r: w.r,
                    v_max_mps: w.v_max_mps,
                    speed_mps: w.speed_mps,
                    x_m: w.distance_m,
                    surface: r.result.surfaces.get(w.surface).map_or("", String::as_str),
                })
                .collect(),
        })
        .collect();
    let oracle = outcome
        .oracles
        .iter()
        .map(|o| OracleJson { terrain: &o.terrain, speed_mps: o.speed_mps, time_s: o.metrics.time_s })
        .collect();
    serde_json::to_string(&OutcomeJson {
        experiment: outcome.experiment.name(),
        seed: outcome.seed,
        r0: outcome.setting.r0,
        runs,
        oracle,
        claims: &outcome.claims,
    })
}
