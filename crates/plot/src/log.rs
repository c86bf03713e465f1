//! A log's analysis: the ratio per window and, if given, the mean speed per window.

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::{FigureError, panel, write_figure};

/// A figure of a log's analysis: `r` per window (at window starts, s) and, if given, the mean
/// speed per window, m/s. SVG or PNG by `path`'s extension.
pub fn write_log_figure(
    path: &Path,
    title: &str,
    ratios: &[(f64, f64)],
    speeds: Option<&[(f64, f64)]>,
) -> Result<(), FigureError> {
    write_figure(
        path,
        (1000, 640),
        |root| draw_log(root, title, ratios, speeds),
        |root| draw_log(root, title, ratios, speeds),
    )
}

fn draw_log<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    title: &str,
    ratios: &[(f64, f64)],
    speeds: Option<&[(f64, f64)]>,
) -> Result<(), Box<dyn std::error::Error>>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE)?;
    let root = root.titled(title, ("sans-serif", 22))?;
    let t0 = ratios.first().map_or(0.0, |w| w.0);
    let t_end = ratios.last().map_or(1.0, |w| w.0 + 1.0).max(t0 + 1.0);
    let areas: Vec<_> = if speeds.is_some() { root.split_evenly((2, 1)) } else { vec![root.clone()] };
    let r_max = ratios.iter().map(|w| w.1).fold(0.0, f64::max).max(1e-6) * 1.1;
    let Some(top) = areas.first() else { return Ok(()) };
    let mut chart = panel(top, t0, t_end, r_max, "ratio r_k")?;
    chart.draw_series(LineSeries::new(ratios.iter().copied(), BLUE.stroke_width(2)))?;
    chart.draw_series(ratios.iter().map(|&p| Circle::new(p, 3, BLUE.filled())))?;
    if let (Some(speeds), Some(area)) = (speeds, areas.get(1)) {
        let v_max = speeds.iter().map(|s| s.1.abs()).fold(0.0, f64::max).max(0.1) * 1.1;
        let mut chart = ChartBuilder::on(area)
            .margin(10)
            .x_label_area_size(35)
            .y_label_area_size(70)
            .build_cartesian_2d(t0..t_end, 0.0..v_max)?;
        chart
            .configure_mesh()
            .x_desc("time (s)")
            .y_desc("mean speed (m/s)")
            .label_style(("sans-serif", 14))
            .draw()?;
        chart.draw_series(LineSeries::new(
            speeds.iter().map(|s| (s.0, s.1.abs())),
            RGBColor(0, 140, 60).stroke_width(2),
        ))?;
    }
    Ok(())
}
