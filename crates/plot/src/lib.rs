//! Figures, in one home for the paper's experiments, `lqri simulate` and `lqri analyze`: SVG
//! and PNG with a bundled font (DejaVu Sans, `assets/`), so no system font library is needed.
//!
//! - [`run`]: a simulated run in the style of the paper's figures 4–9;
//! - [`log`]: a log's ratio (and speed) per window;
//! - [`scatter`]: `r` against speed with its fits (`lqri tune`), and the benchmark's runs
//!   against the oracle.
#![forbid(unsafe_code)]
// Library code reports every failure on user data; only tests may unwrap (a panic is a bug).
#![cfg_attr(
    not(test),
    deny(clippy::unwrap_used, clippy::expect_used, clippy::panic, clippy::indexing_slicing)
)]

use std::sync::Once;

use plotters::coord::Shift;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use plotters::style::FontStyle;

pub mod log;
pub mod run;
pub mod scatter;

pub use log::write_log_figure;
pub use run::write_run_figure;

static FONT: &[u8] = include_bytes!("../assets/DejaVuSans.ttf");
static REGISTER: Once = Once::new();

pub(crate) fn register_font() {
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

/// What a drawing returns.
pub(crate) type Drawn = Result<(), Box<dyn std::error::Error>>;

/// Writes `path` (atomically) as SVG or PNG by its extension, `size` pixels, drawn by
/// `svg_draw` or `png_draw`: the same generic drawing on each backend.
pub(crate) fn write_figure(
    path: &std::path::Path,
    size: (u32, u32),
    svg_draw: impl Fn(&DrawingArea<SVGBackend, Shift>) -> Drawn,
    png_draw: impl Fn(&DrawingArea<BitMapBackend, Shift>) -> Drawn,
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
                let root = SVGBackend::new(partial, size).into_drawing_area();
                svg_draw(&root).map_err(fail)?;
                root.present().map_err(|e| fail(Box::new(e)))
            } else {
                let root = BitMapBackend::new(partial, size).into_drawing_area();
                png_draw(&root).map_err(fail)?;
                root.present().map_err(|e| fail(Box::new(e)))
            }
        },
        |e| fail(Box::new(e)),
    )
}

pub(crate) type Chart<'a, DB> = ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// One panel over time: axes, grid and labels.
pub(crate) fn panel<'a, DB: DrawingBackend>(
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
pub(crate) fn finish<'a, DB: DrawingBackend + 'a>(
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
