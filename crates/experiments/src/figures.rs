//! Figures in the style of the paper's figures 4–9: the ratio per window with the `r0` line
//! above; commanded speed, measured speed and `V_max` below; a dashed red line at each surface
//! transition. SVG and PNG, with a bundled font (no system font library needed).

use std::path::Path;
use std::sync::Once;

use lqri_sim::RunResult;
use plotters::coord::Shift;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use plotters::style::FontStyle;

static FONT: &[u8] = include_bytes!("../assets/DejaVuSans.ttf");
static REGISTER: Once = Once::new();

fn register_font() {
    REGISTER.call_once(|| {
        // The bundled font is valid; a failure would only mean text is not drawn.
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, FONT);
    });
}

/// An error drawing or writing a figure.
#[derive(Debug, thiserror::Error)]
#[error("figure {path}: {message}")]
pub struct FigureError {
    /// The file.
    pub path: String,
    /// What went wrong.
    pub message: String,
}

/// Writes `stem.svg` and `stem.png` for `run`, with set point `r0` and limit `v_lim_mps`.
pub fn write_run_figure(stem: &Path, run: &RunResult, r0: f64, v_lim_mps: f64) -> Result<(), FigureError> {
    register_font();
    let svg = lqri_logs::files::with_ext(stem, "svg");
    let png = lqri_logs::files::with_ext(stem, "png");
    let err = |p: &Path| {
        let path = p.display().to_string();
        move |e: Box<dyn std::error::Error>| FigureError { path: path.clone(), message: e.to_string() }
    };
    lqri_logs::files::write_atomic(
        &svg,
        |partial| {
            let root = SVGBackend::new(partial, (1000, 640)).into_drawing_area();
            draw(&root, run, r0, v_lim_mps).map_err(err(&svg))?;
            root.present().map_err(|e| err(&svg)(Box::new(e)))
        },
        |e| err(&svg)(Box::new(e)),
    )?;
    lqri_logs::files::write_atomic(
        &png,
        |partial| {
            let root = BitMapBackend::new(partial, (1000, 640)).into_drawing_area();
            draw(&root, run, r0, v_lim_mps).map_err(err(&png))?;
            root.present().map_err(|e| err(&png)(Box::new(e)))
        },
        |e| err(&png)(Box::new(e)),
    )
}

/// Times at which the distance travelled crosses each surface start after the first.
fn transition_times(run: &RunResult) -> Vec<f64> {
    run.surface_starts_m
        .iter()
        .skip(1)
        .filter_map(|start| run.rows.iter().find(|r| r.distance_m >= *start).map(|r| r.t_s))
        .collect()
}

type Chart<'a, DB> = ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// One panel over time: axes, grid and labels.
fn panel<'a, DB: DrawingBackend>(
    area: &'a DrawingArea<DB, Shift>,
    t_start: f64,
    t_end: f64,
    y_max: f64,
    y_desc: &str,
) -> Result<Chart<'a, DB>, Box<dyn std::error::Error>>
where
    DB::ErrorType: 'static,
{
    let mut chart = ChartBuilder::on(area)
        .margin(10)
        .x_label_area_size(35)
        .y_label_area_size(70)
        .build_cartesian_2d(t_start..t_end, 0.0..y_max)?;
    chart.configure_mesh().x_desc("time (s)").y_desc(y_desc).label_style(("sans-serif", 14)).draw()?;
    Ok(chart)
}

/// The surface transitions as dashed red lines, then the legend.
fn finish<'a, DB: DrawingBackend + 'a>(
    chart: &mut Chart<'a, DB>,
    transitions: &[f64],
    y_max: f64,
) -> Result<(), Box<dyn std::error::Error>>
where
    DB::ErrorType: 'static,
{
    for &t in transitions {
        chart.draw_series(DashedLineSeries::new(vec![(t, 0.0), (t, y_max)], 6, 4, RED.stroke_width(2)))?;
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .label_font(("sans-serif", 14))
        .draw()?;
    Ok(())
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

/// A figure of a log's analysis: `r` per window (at window starts, s) and, if given, the mean
/// speed per window, m/s. SVG or PNG by `path`'s extension.
pub fn write_log_figure(
    path: &Path,
    title: &str,
    ratios: &[(f64, f64)],
    speeds: Option<&[(f64, f64)]>,
) -> Result<(), FigureError> {
    register_font();
    let fail = |e: Box<dyn std::error::Error>| FigureError {
        path: path.display().to_string(),
        message: e.to_string(),
    };
    let svg = path.extension().is_some_and(|e| e.eq_ignore_ascii_case("svg"));
    lqri_logs::files::write_atomic(
        path,
        |partial| {
            if svg {
                let root = SVGBackend::new(partial, (1000, 640)).into_drawing_area();
                draw_log(&root, title, ratios, speeds).map_err(fail)?;
                root.present().map_err(|e| fail(Box::new(e)))
            } else {
                let root = BitMapBackend::new(partial, (1000, 640)).into_drawing_area();
                draw_log(&root, title, ratios, speeds).map_err(fail)?;
                root.present().map_err(|e| fail(Box::new(e)))
            }
        },
        |e| fail(Box::new(e)),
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
    let mut chart = panel(&areas[0], t0, t_end, r_max, "ratio r_k")?;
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
