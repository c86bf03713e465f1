//! The search: the surface whose simulated groups match the measured ones.
//!
//! Two parameters, searched in decades: the ISO 8608 roughness level `G_d(n₀)` (waviness 2)
//! and the lug relief. The cost is the squared log error of the median `r` of each measured
//! group plus a tenth (`LOW_WEIGHT`) of that of its median low-frequency share (which tells
//! roughness, felt below 5 Hz, from lug relief, felt above), each group weighted by
//! `n/(n+10)` for its `n` windows.
//! Every evaluation uses the same seed, so the cost is a smooth function of the parameters
//! (common random numbers). A grid over the whole range finds the basin; Nelder–Mead refines.

use lqri_sim::scenario::VehicleRef;
use lqri_sim::terrain::{Roughness, Surface};
use rayon::prelude::*;

use crate::error::FitError;
use crate::model::{ModelSettings, simulated_group};
use crate::observe::SpeedGroup;

/// Range of `log10 G_d(n₀)` (m³) searched.
pub const LOG_ROUGHNESS_RANGE: (f64, f64) = (-8.0, -2.0);
/// Range of `log10 lug_relief_m` searched.
pub const LOG_RELIEF_RANGE: (f64, f64) = (-6.0, -2.0);
/// Weight of the low-frequency share's error relative to that of `r`.
const LOW_WEIGHT: f64 = 0.1;

/// Settings of a fit.
#[derive(Debug, Clone, PartialEq)]
pub struct FitSettings {
    /// Name of the fitted surface.
    pub name: String,
    /// How each speed is simulated.
    pub model: ModelSettings,
}

/// A measured group and its fitted counterpart.
#[derive(Debug, Clone, PartialEq)]
pub struct GroupFit {
    /// The run it comes from.
    pub run: String,
    /// Measured.
    pub measured: SpeedGroup,
    /// Simulated with the fitted surface.
    pub fitted: SpeedGroup,
}

/// The fitted surface and how well it fits.
#[derive(Debug, Clone, PartialEq)]
pub struct FitResult {
    /// The surface, usable in any scenario.
    pub surface: Surface,
    /// Every group, measured and fitted.
    pub groups: Vec<GroupFit>,
    /// The final cost.
    pub cost: f64,
    /// Cost evaluations made.
    pub evaluations: usize,
}

/// The surface from `[log10 G_d(n₀), log10 relief]`.
pub fn surface_at(name: &str, x: [f64; 2]) -> Surface {
    Surface {
        name: name.to_owned(),
        roughness: Roughness::level(10f64.powf(x[0])),
        features: Vec::new(),
        lug_relief_m: 10f64.powf(x[1]),
    }
}

/// Fits a surface on `vehicle` to the groups of `runs` (name, groups).
pub fn fit_surface(
    vehicle: &VehicleRef,
    runs: &[(String, Vec<SpeedGroup>)],
    settings: &FitSettings,
) -> Result<FitResult, FitError> {
    fit_surface_tracked(vehicle, runs, settings, &|_, _| {})
}

/// Most cost evaluations of a fit: the grid's, then the refinement's at most.
const MAX_EVALUATIONS: usize = 13 * 11 + REFINE_EVALUATIONS;
const REFINE_EVALUATIONS: usize = 80;

/// [`fit_surface`], telling `progress(done, most)` after each cost evaluation (a fit takes
/// seconds to minutes; the refinement usually stops before `most`).
pub fn fit_surface_tracked(
    vehicle: &VehicleRef,
    runs: &[(String, Vec<SpeedGroup>)],
    settings: &FitSettings,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<FitResult, FitError> {
    let measured: Vec<(&str, &SpeedGroup)> =
        runs.iter().flat_map(|(name, gs)| gs.iter().map(move |g| (name.as_str(), g))).collect();
    if measured.is_empty() {
        let detail = runs.iter().map(|(n, _)| format!("{n}: no group")).collect::<Vec<_>>().join("; ");
        return Err(FitError::NothingToFit { detail });
    }
    // Groups at (nearly) the same speed share a simulation.
    let mut speeds: Vec<f64> = measured.iter().map(|(_, g)| (g.speed_mps * 100.0).round() / 100.0).collect();
    speeds.sort_by(f64::total_cmp);
    speeds.dedup();
    let speed_index = |v: f64| speeds.iter().position(|s| *s == (v * 100.0).round() / 100.0).unwrap_or(0);
    let simulate = |x: [f64; 2]| -> Result<Vec<SpeedGroup>, FitError> {
        let surface = surface_at(&settings.name, x);
        speeds.iter().map(|&v| simulated_group(vehicle, &surface, v, &settings.model)).collect()
    };
    let cost_of = |sim: &[SpeedGroup]| -> f64 {
        measured
            .iter()
            .map(|(_, g)| {
                let Some(s) = sim.get(speed_index(g.speed_mps)) else { return f64::INFINITY };
                let w = g.windows as f64 / (g.windows as f64 + 10.0);
                w * (log_error(s.r_median, g.r_median).powi(2)
                    + LOW_WEIGHT * log_error(s.r_low_median, g.r_low_median).powi(2))
            })
            .sum()
    };
    let done = std::sync::atomic::AtomicUsize::new(0);
    let cost = |x: [f64; 2]| {
        let c = simulate(x).map(|sim| cost_of(&sim));
        progress(done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1, MAX_EVALUATIONS);
        c
    };

    let grid: Vec<[f64; 2]> = steps(LOG_ROUGHNESS_RANGE, 13)
        .flat_map(|a| steps(LOG_RELIEF_RANGE, 11).map(move |b| [a, b]))
        .collect();
    let costs: Vec<f64> = grid.par_iter().map(|&x| cost(x)).collect::<Result<_, _>>()?;
    let (best, _) = grid
        .iter()
        .zip(&costs)
        .min_by(|a, b| a.1.total_cmp(b.1))
        .map(|(x, c)| (*x, *c))
        .unwrap_or(([-5.0, -4.0], f64::INFINITY));
    let (x, c, refine_evals) = nelder_mead(&cost, best, [0.25, 0.2], REFINE_EVALUATIONS)?;
    let fitted = simulate(x)?;
    let groups = measured
        .iter()
        .filter_map(|(run, g)| {
            Some(GroupFit {
                run: (*run).to_owned(),
                measured: (*g).clone(),
                fitted: fitted.get(speed_index(g.speed_mps))?.clone(),
            })
        })
        .collect();
    Ok(FitResult {
        surface: surface_at(&settings.name, x),
        groups,
        cost: c,
        evaluations: grid.len() + refine_evals,
    })
}

fn log_error(model: f64, measured: f64) -> f64 {
    model.max(1e-12).ln() - measured.max(1e-12).ln()
}

fn steps((lo, hi): (f64, f64), n: usize) -> impl Iterator<Item = f64> + Clone {
    (0..n).map(move |i| lo + (hi - lo) * i as f64 / (n - 1) as f64)
}

fn clamp(x: [f64; 2]) -> [f64; 2] {
    [
        x[0].clamp(LOG_ROUGHNESS_RANGE.0, LOG_ROUGHNESS_RANGE.1),
        x[1].clamp(LOG_RELIEF_RANGE.0, LOG_RELIEF_RANGE.1),
    ]
}

/// Nelder–Mead in two dimensions within the search box; returns the best point, its cost and
/// the evaluations made.
fn nelder_mead(
    f: &(dyn Fn([f64; 2]) -> Result<f64, FitError> + Sync),
    start: [f64; 2],
    step: [f64; 2],
    max_evals: usize,
) -> Result<([f64; 2], f64, usize), FitError> {
    let evals = std::cell::Cell::new(0);
    let eval = |x: [f64; 2]| {
        evals.set(evals.get() + 1);
        let x = clamp(x);
        f(x).map(|c| (x, c))
    };
    let mut simplex =
        [eval(start)?, eval([start[0] + step[0], start[1]])?, eval([start[0], start[1] + step[1]])?];
    let along = |a: [f64; 2], b: [f64; 2], t: f64| [a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])];
    while evals.get() < max_evals {
        simplex.sort_by(|a, b| a.1.total_cmp(&b.1));
        let [(best, _), others @ ..] = &simplex;
        let size = others.iter().map(|(p, _)| (p[0] - best[0]).hypot(p[1] - best[1])).fold(0.0, f64::max);
        if size < 0.005 {
            break;
        }
        let centroid = along(simplex[0].0, simplex[1].0, 0.5);
        let worst = simplex[2];
        let reflected = eval(along(centroid, worst.0, -1.0))?;
        if reflected.1 < simplex[0].1 {
            let expanded = eval(along(centroid, worst.0, -2.0))?;
            simplex[2] = if expanded.1 < reflected.1 { expanded } else { reflected };
        } else if reflected.1 < simplex[1].1 {
            simplex[2] = reflected;
        } else {
            let contracted = eval(along(centroid, worst.0, 0.5))?;
            if contracted.1 < worst.1 {
                simplex[2] = contracted;
            } else {
                let best = simplex[0].0;
                for vertex in simplex.iter_mut().skip(1) {
                    *vertex = eval(along(best, vertex.0, 0.5))?;
                }
            }
        }
    }
    simplex.sort_by(|a, b| a.1.total_cmp(&b.1));
    Ok((simplex[0].0, simplex[0].1, evals.get()))
}
