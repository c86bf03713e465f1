//! A simulated run in the style of the paper's figures 4–9: the ratio per window with the `r0`
//! line above; measured speed, `V_max` and the command below (the command drawn last, so it
//! shows where it rides at `V_max`); a dashed red line at each surface transition. The
//! legends sit in a strip above the data, so they cover none of it.

use std::path::Path;

use lqri_sim::RunResult;
use plotters::coord::Shift;
use plotters::prelude::*;

use crate::{FigureError, dashed_swatch, finish, panel, write_figure};

/// What a run's figure says beyond the run itself.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunLabels {
    /// Set point `r0`.
    pub r0: f64,
    /// Nominal speed `V0`, m/s.
    pub v0_mps: f64,
    /// Speed limit `V_lim`, m/s.
    pub v_lim_mps: f64,
    /// The oracle speed of each surface, m/s, when known (in the run's surface order).
    pub oracle_mps: [Option<f64>; 2],
}

/// Writes `stem.svg` and `stem.png` for `run`.
pub fn write_run_figure(stem: &Path, run: &RunResult, labels: &RunLabels) -> Result<(), FigureError> {
    for ext in ["svg", "png"] {
        let path = lqri_files::with_ext(stem, ext);
        write_figure(&path, (1000, 640), |root| draw(root, run, labels), |root| draw(root, run, labels))?;
    }
    Ok(())
}

/// The title: the ground, the mode, the gains and the oracle.
pub fn run_title(run: &RunResult, labels: &RunLabels) -> String {
    let ground = run.surfaces.join(" → ");
    // Three decimals at most, trailing zeros dropped: an oracle's speed printed 16 digits
    // (`0.5288138911402885 m/s`).
    let speed = |v: f64| {
        let text = format!("{v:.3}");
        text.trim_end_matches('0').trim_end_matches('.').to_owned()
    };
    let mode = match run.mode {
        lqri_core::Mode::ClosedLoop => {
            format!(
                "closed loop, V0 = {} m/s, K_i = {}",
                speed(labels.v0_mps),
                lqri_core::error::short(run.ki)
            )
        }
        lqri_core::Mode::OpenLoop => format!("open loop at V0 = {} m/s", speed(labels.v0_mps)),
    };
    let oracles: Vec<String> = labels.oracle_mps.iter().flatten().map(|v| format!("{v:.2}")).collect();
    let oracle =
        if oracles.is_empty() { String::new() } else { format!("; oracle {} m/s", oracles.join(" / ")) };
    format!("{ground}: {mode}{oracle}")
}

/// Times at which the distance travelled crosses each surface start after the first.
fn transition_times(run: &RunResult) -> Vec<f64> {
    run.surface_starts_m
        .iter()
        .skip(1)
        .filter_map(|start| run.rows.iter().find(|r| r.distance_m >= *start).map(|r| r.t_s))
        .collect()
}

fn draw<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    run: &RunResult,
    labels: &RunLabels,
) -> Result<(), Box<dyn std::error::Error>>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE)?;
    let t_end = run.rows.last().map_or(1.0, |r| r.t_s).max(1.0);
    let root = root.titled(&run_title(run, labels), ("sans-serif", 20))?;
    let (top, bottom) = root.split_vertically(290);
    let transitions = transition_times(run);
    let r0 = labels.r0;
    let legend_rows = if transitions.is_empty() { 2 } else { 3 };

    let r_data = run.windows.iter().map(|w| w.r).fold(1.5 * r0, f64::max);
    let (mut chart, r_max) = panel(&top, 0.0, t_end, r_data, "ratio r_k", legend_rows)?;
    chart
        .draw_series(LineSeries::new(run.windows.iter().map(|w| (w.t_s, w.r)), BLUE.stroke_width(2)))?
        .label("r_k (1 s windows, at their end)")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLUE.stroke_width(2)));
    chart.draw_series(run.windows.iter().map(|w| Circle::new((w.t_s, w.r), 3, BLUE.filled())))?;
    chart
        .draw_series(DashedLineSeries::new(vec![(0.0, r0), (t_end, r0)], 8, 5, BLACK.stroke_width(1)))?
        .label(format!("r0 = {r0}"))
        .legend(|(x, y)| dashed_swatch!(x, y, BLACK.stroke_width(1)));
    finish(&mut chart, &transitions, r_max)?;

    let v_data =
        labels.v_lim_mps.max(run.rows.iter().map(|r| r.speed_mps.max(r.cmd_speed_mps)).fold(0.0, f64::max));
    let (mut chart, v_top) = panel(&bottom, 0.0, t_end, v_data, "speed (m/s)", legend_rows + 1)?;
    let green = RGBColor(0, 140, 60);
    let orange = RGBColor(230, 120, 0);
    chart
        .draw_series(LineSeries::new(run.rows.iter().map(|r| (r.t_s, r.speed_mps)), green.stroke_width(2)))?
        .label("measured ẋ")
        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], green.stroke_width(2)));
    chart
        .draw_series(LineSeries::new(run.rows.iter().map(|r| (r.t_s, r.v_max_mps)), orange.stroke_width(3)))?
        .label("V_max")
        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], orange.stroke_width(3)));
    chart
        .draw_series(LineSeries::new(
            run.rows.iter().map(|r| (r.t_s, r.cmd_speed_mps)),
            BLUE.stroke_width(1),
        ))?
        .label("command ẋ_cmd")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLUE));
    finish(&mut chart, &transitions, v_top)?;
    Ok(())
}
