//! What an experiment writes: CSV series, figures, `report.md`, the text table and the JSON.

use std::fmt::Write as _;
use std::path::Path;

use lqri_core::Mode;
use lqri_sim::RunResult;
use serde::Serialize;

use crate::{Outcome, RunOutcome};
use lqri_plot::write_run_figure;

/// Allowed relative difference of the closed loop's travel time from the oracle's.
pub const ORACLE_TIME_TOLERANCE: f64 = 0.10;
/// Allowed excess of the closed loop's exceedance share over the oracle's.
pub const ORACLE_EXCEED_MARGIN: f64 = 0.10;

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
    lqri_logs::files::write_text(path, text)
        .map_err(|error| OutputError::Io { path: path.display().to_string(), error })
}

/// Writes every run's CSV and figure, and `report.md`, into `dir`.
pub fn write_all(outcome: &Outcome, dir: &Path) -> Result<(), OutputError> {
    std::fs::create_dir_all(dir)
        .map_err(|error| OutputError::Io { path: dir.display().to_string(), error })?;
    let s = outcome.setting;
    for run in outcome.runs.iter().map(|r| &r.result).chain(outcome.oracles.iter().map(|o| &o.run)) {
        write(&dir.join(format!("{}.csv", run.name)), &series_csv(run))?;
        write_run_figure(&dir.join(&run.name), run, s.r0, s.v_lim_mps)?;
    }
    write(&dir.join("report.md"), &report_markdown(outcome))
}

/// A closed-loop single-surface run against its oracle.
#[derive(Debug, Clone, PartialEq)]
pub struct OracleComparison {
    /// The surface.
    pub terrain: String,
    /// Oracle speed, m/s.
    pub oracle_speed_mps: f64,
    /// Oracle travel time, s.
    pub oracle_time_s: f64,
    /// Closed-loop travel time, s.
    pub closed_time_s: f64,
    /// Oracle's exceedance share.
    pub oracle_exceed: f64,
    /// Closed loop's exceedance share.
    pub closed_exceed: f64,
}

impl OracleComparison {
    /// Closed-loop time relative to the oracle's: `closed / oracle − 1`.
    pub fn time_difference(&self) -> f64 {
        self.closed_time_s / self.oracle_time_s - 1.0
    }

    /// Closed-loop time within ±10 % of the oracle's.
    pub fn time_ok(&self) -> bool {
        self.time_difference().abs() <= ORACLE_TIME_TOLERANCE
    }

    /// Closed loop's exceedance share at most the oracle's plus 10 points.
    pub fn exceed_ok(&self) -> bool {
        self.closed_exceed <= self.oracle_exceed + ORACLE_EXCEED_MARGIN
    }
}

/// The closed-loop runs on single surfaces against their oracles.
pub fn oracle_comparisons(outcome: &Outcome) -> Vec<OracleComparison> {
    outcome
        .oracles
        .iter()
        .filter_map(|o| {
            let closed = outcome.runs.iter().find(|r| r.spec.name == format!("{}-closed-loop", o.terrain))?;
            Some(OracleComparison {
                terrain: o.terrain.clone(),
                oracle_speed_mps: o.speed_mps,
                oracle_time_s: o.metrics.time_s.unwrap_or(f64::NAN),
                closed_time_s: closed.metrics.time_s.unwrap_or(f64::NAN),
                oracle_exceed: o.exceed_fraction,
                closed_exceed: closed.metrics.exceed_fraction,
            })
        })
        .collect()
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

/// How often each claim and quality bar holds over several seeds.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Robustness {
    /// The experiment.
    pub experiment: &'static str,
    /// The seeds run.
    pub seeds: Vec<u64>,
    /// Per claim (or quality bar): how many seeds it held for, and the seeds it failed.
    pub checks: Vec<CheckCount>,
    /// Per surface: the closed loop against its oracle, averaged over the seeds.
    pub oracle_means: Vec<OracleMean>,
}

/// A closed loop against its oracle, averaged over seeds.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct OracleMean {
    /// The surface.
    pub terrain: String,
    /// Mean of (closed-loop time / oracle time − 1).
    pub time_difference: f64,
    /// Mean of (closed-loop share above 1.2·r0 − oracle's share).
    pub exceed_difference: f64,
}

/// One claim or quality bar over the seeds.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CheckCount {
    /// `C1` … `C7`, `time-<terrain>` or `exceed-<terrain>`.
    pub id: String,
    /// Seeds for which it held.
    pub passed: usize,
    /// Seeds for which it did not.
    pub failed_seeds: Vec<u64>,
}

impl Robustness {
    /// The counts over `outcomes` (one per seed).
    pub fn new(outcomes: &[Outcome]) -> Self {
        let mut checks: Vec<CheckCount> = Vec::new();
        let mut record = |id: String, seed: u64, pass: bool| {
            let i = checks.iter().position(|c| c.id == id).unwrap_or_else(|| {
                checks.push(CheckCount { id, passed: 0, failed_seeds: vec![] });
                checks.len() - 1
            });
            if pass {
                checks[i].passed += 1;
            } else {
                checks[i].failed_seeds.push(seed);
            }
        };
        for o in outcomes {
            for c in &o.claims {
                record(c.id.to_owned(), o.seed, c.pass);
            }
            for c in oracle_comparisons(o) {
                record(format!("time-{}", c.terrain), o.seed, c.time_ok());
                record(format!("exceed-{}", c.terrain), o.seed, c.exceed_ok());
            }
        }
        let mut oracle_means: Vec<OracleMean> = Vec::new();
        for c in outcomes.iter().flat_map(oracle_comparisons) {
            let i = oracle_means.iter().position(|m| m.terrain == c.terrain).unwrap_or_else(|| {
                oracle_means.push(OracleMean {
                    terrain: c.terrain.clone(),
                    time_difference: 0.0,
                    exceed_difference: 0.0,
                });
                oracle_means.len() - 1
            });
            let n = outcomes.len() as f64;
            oracle_means[i].time_difference += c.time_difference() / n;
            oracle_means[i].exceed_difference += (c.closed_exceed - c.oracle_exceed) / n;
        }
        Self {
            experiment: outcomes.first().map_or("", |o| o.experiment.name()),
            seeds: outcomes.iter().map(|o| o.seed).collect(),
            checks,
            oracle_means,
        }
    }

    /// A plain text table.
    pub fn table(&self) -> String {
        let mut s = format!("experiment {} over {} seeds:\n", self.experiment, self.seeds.len());
        for c in &self.checks {
            let _ = writeln!(
                s,
                "{:<16} {:>3}/{:<3} {}",
                c.id,
                c.passed,
                self.seeds.len(),
                if c.failed_seeds.is_empty() {
                    String::new()
                } else {
                    format!("failed for seeds {:?}", c.failed_seeds)
                }
            );
        }
        for m in &self.oracle_means {
            let _ = writeln!(
                s,
                "mean over seeds, {}: closed-loop time {:+.1} % of the oracle's, share above 1.2·r0 {:+.1} points",
                m.terrain,
                100.0 * m.time_difference,
                100.0 * m.exceed_difference
            );
        }
        s
    }
}
