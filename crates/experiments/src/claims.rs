//! The paper's claims C1–C7 (SPEC §9), each checked on the runs with stated thresholds. A
//! claim whose runs are not part of the experiment is not evaluated.

use std::collections::BTreeMap;

use lqri_core::Mode;
use lqri_sim::RunResult;
use serde::Serialize;

use crate::RunId;
use crate::metrics::{
    APPROACH_M, START_UP_S, cruise_windows, dominant_frequency_hz, mean_speed_mps, median, share, stop_count,
};

/// Length of the paper's path, m.
pub const PATH_M: f64 = 15.0;

/// A claim's verdict with the numbers behind it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Claim {
    /// `C1` … `C7`.
    pub id: &'static str,
    /// What the paper claims.
    #[serde(skip)]
    pub statement: &'static str,
    /// Whether the runs show it.
    pub pass: bool,
    /// The measured numbers and the thresholds.
    pub detail: String,
}

/// The set point and limits the claims refer to.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Setting {
    /// Set point `r0`.
    pub r0: f64,
    /// Nominal speed `V0`, m/s.
    pub v0_mps: f64,
    /// Speed limit `V_lim`, m/s.
    pub v_lim_mps: f64,
}

struct Check {
    pass: bool,
    parts: Vec<String>,
}

impl Check {
    fn new() -> Self {
        Self { pass: true, parts: vec![] }
    }

    fn require(&mut self, ok: bool, text: String) {
        self.pass &= ok;
        self.parts.push(format!("{}{text}", if ok { "" } else { "NOT " }));
    }

    fn done(self, id: &'static str, statement: &'static str) -> Claim {
        Claim { id, statement, pass: self.pass, detail: self.parts.join("; ") }
    }
}

/// Every claim that the runs (by their identities) allow evaluating.
pub fn evaluate(runs: &BTreeMap<RunId, RunResult>, s: Setting) -> Vec<Claim> {
    [c1(runs, s), c2(runs, s), c3(runs, s), c4(runs, s), c5(runs, s), c6(runs, s), c7(runs)]
        .into_iter()
        .flatten()
        .collect()
}

fn cruise_median_r(run: &RunResult) -> f64 {
    median(cruise_windows(run, PATH_M).iter().map(|w| w.r))
}

fn c1(runs: &BTreeMap<RunId, RunResult>, s: Setting) -> Option<Claim> {
    let open = runs.get(&RunId::Single { surface: "concrete", mode: Mode::OpenLoop })?;
    let mut c = Check::new();
    let cruise = cruise_windows(open, PATH_M);
    let speed = median(cruise.iter().map(|w| w.speed_mps));
    c.require(
        (speed - s.v0_mps).abs() <= 0.05 * s.v0_mps,
        format!("open loop on concrete cruises at {speed:.3} m/s (V0 = {} ± 5 %)", s.v0_mps),
    );
    let above = share(&cruise, |w| w.r > s.r0);
    c.require(
        above >= 0.85,
        format!("r > r0 in {:.0} % of its {} cruise windows (≥ 85 %)", 100.0 * above, cruise.len()),
    );
    let concrete = cruise_median_r(open);
    for other in ["grass", "mulch"] {
        if let Some(run) = runs.get(&RunId::Single { surface: other, mode: Mode::OpenLoop }) {
            let m = cruise_median_r(run);
            c.require(
                m >= 1.25 * concrete,
                format!("median r on {other} {m:.3} vs concrete {concrete:.3} (≥ 1.25×)"),
            );
        }
    }
    Some(c.done("C1", "Open loop follows V0; r above r0 in nearly every window on concrete; grass and mulch clearly rougher"))
}

fn c2(runs: &BTreeMap<RunId, RunResult>, s: Setting) -> Option<Claim> {
    let run = runs.get(&RunId::Single { surface: "concrete", mode: Mode::ClosedLoop })?;
    let mut c = Check::new();
    // The first window holds the start from rest, whose low mean speed says nothing of the
    // regulator: look from the end of the start-up on.
    let first_below = run.windows.iter().find(|w| w.t_s > START_UP_S && w.r < s.r0).map(|w| w.t_s);
    c.require(
        first_below.is_some_and(|t| t <= 7.0),
        format!(
            "r first below r0 at {} (≤ 7 s: \"about 5 s\")",
            first_below.map_or("never".into(), |t| format!("{t:.1} s"))
        ),
    );
    let after: Vec<_> =
        cruise_windows(run, PATH_M).into_iter().filter(|w| first_below.is_some_and(|t| w.t_s > t)).collect();
    let m = median(after.iter().map(|w| w.r));
    let above = share(&after, |w| w.r > s.r0);
    c.require(
        (0.6 * s.r0..=1.4 * s.r0).contains(&m) && (0.15..=0.85).contains(&above),
        format!(
            "then median r {m:.3} (within ±40 % of r0) with {:.0} % of {} windows above r0 (15–85 %: oscillates about it)",
            100.0 * above,
            after.len()
        ),
    );
    Some(c.done(
        "C2",
        "Closed loop on concrete (K_i = 4): r below r0 within about 5 s, then oscillates about r0",
    ))
}

fn closed_single(runs: &BTreeMap<RunId, RunResult>) -> Vec<(&'static str, &RunResult)> {
    ["concrete", "grass", "mulch"]
        .into_iter()
        .filter_map(|s| runs.get(&RunId::Single { surface: s, mode: Mode::ClosedLoop }).map(|r| (s, r)))
        .collect()
}

fn c3(runs: &BTreeMap<RunId, RunResult>, _s: Setting) -> Option<Claim> {
    let closed = closed_single(runs);
    if closed.is_empty() {
        return None;
    }
    let mut c = Check::new();
    for (surface, run) in closed {
        let end = run.reached_at_s.unwrap_or(f64::INFINITY);
        let cruise: Vec<_> = run
            .rows
            .iter()
            .filter(|r| r.t_s > START_UP_S && r.t_s <= end && r.distance_m < PATH_M - APPROACH_M)
            .collect();
        let err = cruise.iter().map(|r| (r.speed_mps - r.cmd_speed_mps).abs()).sum::<f64>()
            / cruise.len().max(1) as f64;
        let at_limit = share(&cruise, |r| r.cmd_speed_mps >= 0.98 * r.v_max_mps);
        c.require(
            err <= 0.08 && at_limit >= 0.95,
            format!(
                "{surface}: mean |measured − commanded| {err:.3} m/s (≤ 0.08), command at V_max in {:.0} % of cruise ticks (≥ 95 %)",
                100.0 * at_limit
            ),
        );
    }
    Some(c.done("C3", "Measured speed follows the command, which rides at V_max while far from the waypoint"))
}

fn c4(runs: &BTreeMap<RunId, RunResult>, s: Setting) -> Option<Claim> {
    let closed = closed_single(runs);
    if closed.is_empty() {
        return None;
    }
    let mut c = Check::new();
    for (surface, run) in closed {
        let Some(arrival) = run.reached_at_s else {
            c.require(false, format!("{surface}: the waypoint was not reached"));
            continue;
        };
        let cruise_speed = median(cruise_windows(run, PATH_M).iter().map(|w| w.speed_mps));
        let at_arrival =
            run.rows.iter().take_while(|r| r.t_s <= arrival).last().map_or(f64::NAN, |r| r.speed_mps);
        let last_r = run.windows.last().map_or(f64::NAN, |w| w.r);
        let v_max_end = run.rows.last().map_or(0.0, |r| r.v_max_mps);
        c.require(
            at_arrival < 0.5 * cruise_speed && last_r < 0.2 * s.r0 && v_max_end >= 0.99 * s.v_lim_mps,
            format!(
                "{surface}: speed at arrival {at_arrival:.2} m/s vs cruise {cruise_speed:.2} (< 50 %), \
                 last r {last_r:.4} (< 0.2·r0), final V_max {v_max_end:.2} m/s (V_lim {})",
                s.v_lim_mps
            ),
        );
    }
    Some(c.done("C4", "Near the waypoint the robot slows, r drops towards 0 and V_max climbs to V_lim"))
}

fn c5(runs: &BTreeMap<RunId, RunResult>, s: Setting) -> Option<Claim> {
    let open = runs.get(&RunId::ConcreteMulch { mode: Mode::OpenLoop })?;
    let closed = runs.get(&RunId::ConcreteMulch { mode: Mode::ClosedLoop })?;
    let mut c = Check::new();
    let cruise = cruise_windows(open, PATH_M);
    let below = cruise.iter().filter(|w| w.r < s.r0).count();
    c.require(
        below == 0,
        format!("open loop: {below} of {} cruise windows with r < r0 (none)", cruise.len()),
    );
    for (index, name) in closed.surfaces.iter().enumerate() {
        let w: Vec<_> = cruise_windows(closed, PATH_M).into_iter().filter(|w| w.surface == index).collect();
        let m = median(w.iter().map(|w| w.r));
        c.require(
            (0.5 * s.r0..=1.6 * s.r0).contains(&m),
            format!("closed loop on {name}: median r {m:.3} over {} windows (0.5–1.6·r0)", w.len()),
        );
    }
    if let Some(concrete) = runs.get(&RunId::Single { surface: "concrete", mode: Mode::ClosedLoop }) {
        let (mixed, alone) = (mean_speed_mps(closed), mean_speed_mps(concrete));
        c.require(mixed < alone, format!("mean speed {mixed:.3} m/s, below concrete alone {alone:.3} m/s"));
    }
    Some(c.done("C5", "Concrete→mulch (K_i = 2): open loop never below r0; closed loop keeps r near r0 on both, slower than on concrete"))
}

fn c6(runs: &BTreeMap<RunId, RunResult>, s: Setting) -> Option<Claim> {
    let high = runs.get(&RunId::KiSweep { ki: 32 })?;
    let low = runs.get(&RunId::KiSweep { ki: 2 })?;
    let mut c = Check::new();
    let speeds = |run: &RunResult| -> Vec<f64> {
        let end = run.reached_at_s.unwrap_or(f64::INFINITY);
        run.rows
            .iter()
            .filter(|r| r.t_s > START_UP_S && r.t_s <= end && r.distance_m < PATH_M - APPROACH_M)
            .step_by(10)
            .map(|r| r.speed_mps)
            .collect()
    };
    let (v_high, v_low) = (speeds(high), speeds(low));
    let f = dominant_frequency_hz(&v_high, 10.0, 0.1, 2.0);
    let stops_high = stop_count(&v_high, 0.3 * s.v0_mps, 0.1 * s.v0_mps);
    let stops_low = stop_count(&v_low, 0.3 * s.v0_mps, 0.1 * s.v0_mps);
    c.require(
        f.is_some_and(|f| (0.4..=0.6).contains(&f)),
        format!(
            "K_i = 32: dominant speed oscillation at {} (0.5 ± 0.1 Hz = 1/(2Δt_win))",
            f.map_or("—".into(), |f| format!("{f:.2} Hz"))
        ),
    );
    c.require(
        stops_high >= 3 && stops_low <= 1,
        format!(
            "start/stop cycles while cruising: {stops_high} at K_i = 32 (≥ 3), {stops_low} at K_i = 2 (≤ 1)"
        ),
    );
    Some(c.done("C6", "A large K_i produces start/stop oscillation at 1/(2Δt_win) = 0.5 Hz"))
}

fn c7(runs: &BTreeMap<RunId, RunResult>) -> Option<Claim> {
    if runs.is_empty() {
        return None;
    }
    let mut missed: Vec<String> =
        runs.iter().filter(|(_, r)| r.reached_at_s.is_none()).map(|(id, _)| id.name()).collect();
    missed.sort();
    let detail = if missed.is_empty() {
        format!("all {} runs reach the waypoint", runs.len())
    } else {
        format!("NOT reached by {}", missed.join(", "))
    };
    Some(Claim {
        id: "C7",
        statement: "Both controllers reach the waypoint",
        pass: missed.is_empty(),
        detail,
    })
}
