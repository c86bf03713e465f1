//! A fault campaign for the LQR-I node: simulated runs of the node's own task
//! ([`lqri_node::task::NodeTask`]) on the simulator's Jackal and Husky, in track mode and in
//! limit mode against a simulated Nav2, each with faults injected between the sensors and the
//! node, and the safety invariants checked on every tick:
//! - the commanded speed is within `V_max` + 1e-9, and `V_max` within `V_lim`;
//! - a sensor silent for longer than its timeout plus one tick has stopped the robot (a zero
//!   command, or the stop limit held by Nav2);
//! - every published speed limit is finite and at least `ros.stop_limit_mps` (Nav2 reads 0
//!   as no limit);
//! - nothing panics;
//! - each run reaches its goal or ends in a named stopped state.
//!
//! [`plan`] draws each run's vehicle, mode, terrain and faults from the seed; `channel` puts
//! the faults between the simulated sensors and the node; [`run`] runs one plan and checks
//! the invariants on every tick (`check` keeps what failed); [`nav2`] obeys the published
//! limit as Nav2's controllers do.

mod channel;
mod check;
pub mod error;
pub mod nav2;
pub mod plan;
pub mod run;

use std::collections::BTreeMap;
use std::path::Path;

use rayon::prelude::*;
use serde::Serialize;

pub use error::RunError;
pub use plan::{Fault, FaultKind, RunMode, RunPlan, Size, Vehicle};
pub use run::{RunOutcome, Tick, Violation};

/// A finished campaign.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Campaign {
    /// Every run, in order.
    pub runs: Vec<RunOutcome>,
    /// Ticks that broke an invariant, over all runs.
    pub violations_total: u64,
}

/// Runs `runs` runs of campaign `seed` in parallel; with `csv_dir`, each run's ticks are
/// written there as it finishes (and not kept); `done` hears each finished run.
pub fn campaign(
    runs: usize,
    seed: u64,
    csv_dir: Option<&Path>,
    done: &(dyn Fn() + Sync),
) -> std::io::Result<Campaign> {
    if let Some(dir) = csv_dir {
        std::fs::create_dir_all(dir)?;
    }
    let results: Vec<(RunOutcome, std::io::Result<()>)> = (0..runs)
        .into_par_iter()
        .map(|id| {
            let plan = RunPlan::draw(id, seed);
            let outcome = std::panic::catch_unwind(|| run::run(&plan, csv_dir.is_some()));
            let mut outcome = match outcome {
                Ok(Ok(o)) => o,
                Ok(Err(e)) => failed(plan, "set-up", e.to_string()),
                Err(_) => failed(plan, "no-panic", "the run panicked".into()),
            };
            let written = csv_dir.map_or(Ok(()), |dir| write_csv(&outcome, dir));
            outcome.ticks = Vec::new();
            done();
            (outcome, written)
        })
        .collect();
    let mut runs = Vec::with_capacity(results.len());
    for (outcome, written) in results {
        written?;
        runs.push(outcome);
    }
    let violations_total = runs.iter().map(|r| r.violation_count).sum();
    Ok(Campaign { runs, violations_total })
}

fn failed(plan: RunPlan, invariant: &'static str, detail: String) -> RunOutcome {
    RunOutcome {
        plan,
        reached: false,
        final_state: "",
        violations: vec![Violation { t_s: 0.0, invariant, detail }],
        violation_count: 1,
        max_stop_delay_s: None,
        simulated_s: 0.0,
        ticks: vec![],
    }
}

/// One row of the summary: the runs that had a fault kind.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct KindSummary {
    /// Runs with it.
    pub runs: usize,
    /// Of those, runs that reached their goal.
    pub reached: usize,
    /// Of those, runs that ended stopped, by final state.
    pub stopped: BTreeMap<&'static str, usize>,
    /// Ticks that broke an invariant.
    pub violations: u64,
    /// Longest stop delay after a silence, s.
    pub max_stop_delay_s: Option<f64>,
}

impl Campaign {
    /// Per fault kind.
    pub fn by_kind(&self) -> BTreeMap<FaultKind, KindSummary> {
        let mut out: BTreeMap<FaultKind, KindSummary> =
            FaultKind::ALL.iter().map(|k| (*k, KindSummary::default())).collect();
        for r in &self.runs {
            for f in &r.plan.faults {
                let s = out.entry(f.kind).or_default();
                s.runs += 1;
                s.reached += usize::from(r.reached);
                if !r.reached {
                    *s.stopped.entry(r.final_state).or_default() += 1;
                }
                s.violations += r.violation_count;
                if let Some(d) = r.max_stop_delay_s {
                    s.max_stop_delay_s = Some(s.max_stop_delay_s.map_or(d, |m: f64| m.max(d)));
                }
            }
        }
        out
    }

    /// The summary table.
    pub fn table(&self) -> String {
        let mut s = String::from(
            "| fault | runs | reached | ended stopped (state: runs) | violations | max stop delay |\n|---|---|---|---|---|---|\n",
        );
        for (kind, k) in self.by_kind() {
            let stopped: Vec<String> = k.stopped.iter().map(|(st, n)| format!("{st}: {n}")).collect();
            s += &format!(
                "| {} | {} | {} | {} | {} | {} |\n",
                kind.name(),
                k.runs,
                k.reached,
                if stopped.is_empty() { "-".into() } else { stopped.join(", ") },
                k.violations,
                k.max_stop_delay_s.map_or("-".into(), |d| format!("{d:.3} s")),
            );
        }
        let simulated: f64 = self.runs.iter().map(|r| r.simulated_s).sum();
        let reached = self.runs.iter().filter(|r| r.reached).count();
        s += &format!(
            "\n{} runs ({} track, {} limit; {} Jackal, {} Husky), {:.0} s simulated: {} reached their goal, {} ended stopped; {} invariant violations\n",
            self.runs.len(),
            self.runs.iter().filter(|r| r.plan.mode == RunMode::Track).count(),
            self.runs.iter().filter(|r| r.plan.mode == RunMode::Limit).count(),
            self.runs.iter().filter(|r| r.plan.vehicle == Vehicle::Jackal).count(),
            self.runs.iter().filter(|r| r.plan.vehicle == Vehicle::Husky).count(),
            simulated,
            reached,
            self.runs.len() - reached,
            self.violations_total
        );
        for r in self.runs.iter().filter(|r| r.violation_count > 0).take(10) {
            for v in &r.violations {
                s += &format!("run {} at {:.2} s: {}: {}\n", r.plan.id, v.t_s, v.invariant, v.detail);
            }
        }
        s
    }

    /// The JSON report.
    pub fn to_json(&self) -> serde_json::Value {
        let runs: Vec<serde_json::Value> = self
            .runs
            .iter()
            .map(|r| {
                serde_json::json!({
                    "id": r.plan.id,
                    "seed": r.plan.seed,
                    "vehicle": r.plan.vehicle,
                    "mode": r.plan.mode,
                    "faults": r.plan.faults.iter().map(|f| serde_json::json!({"kind": f.kind, "t_s": f.t_s, "duration_s": f.duration_s})).collect::<Vec<_>>(),
                    "terrain": r.plan.terrain,
                    "goal": r.plan.goal,
                    "reached": r.reached,
                    "final_state": r.final_state,
                    "violations": r.violations,
                    "max_stop_delay_s": r.max_stop_delay_s,
                })
            })
            .collect();
        serde_json::json!({ "runs": runs, "violations_total": self.violations_total })
    }
}

/// The run's CSV in `dir`, `run-NNNN.csv`, a row per tick: `t_s, cmd_speed_mps, v_max_mps,
/// speed_limit_mps, state, speed_mps` (`speed_limit_mps` empty in track mode).
fn write_csv(r: &RunOutcome, dir: &Path) -> std::io::Result<()> {
    {
        let mut text = String::from("t_s,cmd_speed_mps,v_max_mps,speed_limit_mps,state,speed_mps\n");
        for t in &r.ticks {
            text += &format!(
                "{:.2},{},{},{},{},{}\n",
                t.t_s,
                t.cmd_speed_mps,
                t.v_max_mps,
                t.speed_limit_mps.map_or(String::new(), |l| l.to_string()),
                t.state,
                t.speed_mps
            );
        }
        lqri_files::write_text(&dir.join(format!("run-{:04}.csv", r.plan.id)), &text)?;
    }
    Ok(())
}
