//! A simulated run in the style of the paper's figures 4–9: the ratio per window with the `r0`
//! line above; commanded speed, measured speed and `V_max` below; a dashed red line at each
//! surface transition.

use std::path::Path;

use lqri_sim::RunResult;
use plotters::coord::Shift;
use plotters::prelude::*;

use crate::{FigureError, finish, panel, write_figure};

/// Writes `stem.svg` and `stem.png` for `run`, with set point `r0` and limit `v_lim_mps`.
pub fn write_run_figure(stem: &Path, run: &RunResult, r0: f64, v_lim_mps: f64) -> Result<(), FigureError> {
    for ext in ["svg", "png"] {
        let path = lqri_logs::files::with_ext(stem, ext);
        write_figure(
            &path,
            (1000, 640),
            |root| draw(root, run, r0, v_lim_mps),
            |root| draw(root, run, r0, v_lim_mps),
        )?;
    }
    Ok(())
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
    r0: f64,
    v_lim_mps: f64,
) -> Result<(), Box<dyn std::error::Error>>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE)?;
    let t_end = run.rows.last().map_or(1.0, |r| r.t_s).max(1.0);
    let title = format!(
        "{} — {}{}",
        run.name,
        run.mode.as_str(),
        if run.mode == lqri_core::Mode::ClosedLoop { format!(", K_i = {}", run.ki) } else { String::new() }
    );
    let root = root.titled(&title, ("sans-serif", 22))?;
    let (top, bottom) = root.split_vertically(290);
    let transitions = transition_times(run);

    let r_max = run.windows.iter().map(|w| w.r).fold(2.0 * r0, f64::max) * 1.1;
    let mut chart = panel(&top, 0.0, t_end, r_max, "ratio r_k")?;
    chart
        .draw_series(LineSeries::new(run.windows.iter().map(|w| (w.t_s, w.r)), BLUE.stroke_width(2)))?
        .label("r_k (1 s windows)")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLUE.stroke_width(2)));
    chart.draw_series(run.windows.iter().map(|w| Circle::new((w.t_s, w.r), 3, BLUE.filled())))?;
    chart
        .draw_series(DashedLineSeries::new(vec![(0.0, r0), (t_end, r0)], 8, 5, BLACK.stroke_width(1)))?
        .label(format!("r0 = {r0}"))
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLACK));
    finish(&mut chart, &transitions, r_max)?;

    let v_top =
        v_lim_mps.max(run.rows.iter().map(|r| r.speed_mps.max(r.cmd_speed_mps)).fold(0.0, f64::max)) * 1.1;
    let mut chart = panel(&bottom, 0.0, t_end, v_top, "speed (m/s)")?;
    let green = RGBColor(0, 140, 60);
    let orange = RGBColor(230, 120, 0);
    chart
        .draw_series(LineSeries::new(run.rows.iter().map(|r| (r.t_s, r.v_max_mps)), orange.stroke_width(2)))?
        .label("V_max")
        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], orange.stroke_width(2)));
    chart
        .draw_series(LineSeries::new(
            run.rows.iter().map(|r| (r.t_s, r.cmd_speed_mps)),
            BLUE.stroke_width(1),
        ))?
        .label("commanded ẋ_cmd")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLUE));
    chart
        .draw_series(LineSeries::new(run.rows.iter().map(|r| (r.t_s, r.speed_mps)), green.stroke_width(2)))?
        .label("measured ẋ")
        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], green.stroke_width(2)));
    finish(&mut chart, &transitions, v_top)?;
    Ok(())
}
