//! A log's analysis: the ratio per window and, if given, the mean speed per window, each at
//! its window's end as in the simulation's figures, with the set point dashed when known.

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::{FigureError, dashed_swatch, finish, panel, write_figure};

/// What the windows' series is: its axis label and its legend.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Quantity<'a> {
    /// The axis label, with the unit.
    pub axis: &'a str,
    /// The legend.
    pub legend: &'a str,
    /// The set point's name in the legend (`r0`).
    pub set_point: &'a str,
}

impl Quantity<'_> {
    /// The paper's ratio.
    pub const RATIO: Self =
        Quantity { axis: "ratio r_k", legend: "r_k (at each window's end)", set_point: "r0" };
    /// ISO 2631-1's weighted acceleration.
    pub const AW: Self = Quantity {
        axis: "a_w (m/s², ISO 2631-1 Wk)",
        legend: "a_w of each window (at its end)",
        set_point: "set point",
    };
    /// ISO 2631-1's total over three axes.
    pub const AW_VECTOR_SUM: Self = Quantity {
        axis: "a_w (m/s², ISO 2631-1 vector sum: Wd on x, y; Wk on z)",
        legend: "a_w over three axes of each window (at its end)",
        set_point: "set point",
    };
}

/// A figure of a log's analysis: `quantity` per window (at window ends, s: `r`, or `a_w`), the
/// set point if given, and the mean speed per window, m/s, if given. SVG or PNG by `path`'s
/// extension.
pub fn write_log_figure(
    path: &Path,
    title: &str,
    (quantity, ratios): (Quantity<'_>, &[(f64, f64)]),
    speeds: Option<&[(f64, f64)]>,
    r0: Option<f64>,
) -> Result<(), FigureError> {
    write_figure(
        path,
        (1000, 640),
        |root| draw_log(root, title, (quantity, ratios), speeds, r0),
        |root| draw_log(root, title, (quantity, ratios), speeds, r0),
    )
}

fn draw_log<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    title: &str,
    (quantity, ratios): (Quantity<'_>, &[(f64, f64)]),
    speeds: Option<&[(f64, f64)]>,
    r0: Option<f64>,
) -> Result<(), Box<dyn std::error::Error>>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE)?;
    let root = root.titled(title, ("sans-serif", 20))?;
    let t0 = ratios.first().map_or(0.0, |w| w.0 - 1.0).max(0.0);
    // Half a window of room on the right, so the last point is not cut by the frame.
    let t_end = ratios.last().map_or(1.0, |w| w.0 + 0.5).max(t0 + 1.0);
    let areas: Vec<_> = if speeds.is_some() { root.split_evenly((2, 1)) } else { vec![root.clone()] };
    let r_data = ratios.iter().map(|w| w.1).fold(r0.unwrap_or(0.0), f64::max).max(1e-6);
    let Some(top) = areas.first() else { return Ok(()) };
    let (mut chart, _) = panel(top, t0, t_end, r_data, quantity.axis, 1 + usize::from(r0.is_some()))?;
    chart
        .draw_series(LineSeries::new(ratios.iter().copied(), BLUE.stroke_width(2)))?
        .label(quantity.legend)
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLUE.stroke_width(2)));
    chart.draw_series(ratios.iter().map(|&p| Circle::new(p, 3, BLUE.filled())))?;
    if let Some(r0) = r0 {
        chart
            .draw_series(DashedLineSeries::new(vec![(t0, r0), (t_end, r0)], 8, 5, BLACK.stroke_width(1)))?
            .label(format!("{} = {r0}", quantity.set_point))
            .legend(|(x, y)| dashed_swatch!(x, y, BLACK.stroke_width(1)));
    }
    finish(&mut chart, &[], 0.0)?;
    if let (Some(speeds), Some(area)) = (speeds, areas.get(1)) {
        let v_data = speeds.iter().map(|s| s.1.abs()).fold(0.0, f64::max).max(0.1);
        let (mut chart, _) = panel(area, t0, t_end, v_data, "mean speed (m/s)", 1)?;
        let green = RGBColor(0, 140, 60);
        chart
            .draw_series(LineSeries::new(speeds.iter().map(|s| (s.0, s.1.abs())), green.stroke_width(2)))?
            .label("mean speed over the window")
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], green.stroke_width(2)));
        finish(&mut chart, &[], 0.0)?;
    }
    Ok(())
}
