//! The quality bars beside the claims: the closed loop against the oracle on each single
//! surface (travel time, exceedance share), and how often each claim and bar holds over many
//! seeds.

use std::fmt::Write as _;

use serde::Serialize;

use lqri_core::Mode;

use crate::{Outcome, RunId};

/// Allowed relative difference of the closed loop's travel time from the oracle's.
pub const ORACLE_TIME_TOLERANCE: f64 = 0.10;
/// Allowed excess of the closed loop's exceedance share over the oracle's.
pub const ORACLE_EXCEED_MARGIN: f64 = 0.10;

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
            let closed = outcome.runs.iter().find(|r| {
                matches!(r.spec.id, RunId::Single { surface, mode: Mode::ClosedLoop } if surface == o.terrain)
            })?;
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
            let new = || CheckCount { id: id.clone(), passed: 0, failed_seeds: vec![] };
            if let Some(check) = entry(&mut checks, |c| c.id == id, new) {
                if pass {
                    check.passed += 1;
                } else {
                    check.failed_seeds.push(seed);
                }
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
            let new =
                || OracleMean { terrain: c.terrain.clone(), time_difference: 0.0, exceed_difference: 0.0 };
            if let Some(mean) = entry(&mut oracle_means, |m| m.terrain == c.terrain, new) {
                let n = outcomes.len() as f64;
                mean.time_difference += c.time_difference() / n;
                mean.exceed_difference += (c.closed_exceed - c.oracle_exceed) / n;
            }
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

/// The first item of `items` that `matches`, made and appended if there is none (always
/// `Some`).
fn entry<T>(items: &mut Vec<T>, matches: impl Fn(&T) -> bool, make: impl FnOnce() -> T) -> Option<&mut T> {
    match items.iter().position(matches) {
        Some(at) => items.get_mut(at),
        None => {
            items.push(make());
            items.last_mut()
        }
    }
}
