//! Figures, in one home for the paper's experiments, `lqri simulate` and `lqri analyze`: SVG
//! and PNG with a bundled font (DejaVu Sans, `assets/`), so no system font library is needed.
//!
//! - [`run`]: a simulated run in the style of the paper's figures 4–9;
//! - [`log`]: a log's ratio (and speed) per window;
//! - [`scatter`]: `r` against speed with its fits (`lqri tune`), and the benchmark's runs
//!   against the oracle.

use std::sync::Once;

use plotters::coord::Shift;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use plotters::style::FontStyle;

pub mod log;
pub mod run;
pub mod scatter;

pub use log::{Quantity, write_log_figure};
pub use run::{RunLabels, run_title, write_run_figure};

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
    lqri_files::write_atomic(
        path,
        |partial| {
            if svg {
                let root = SVGBackend::new(partial, size).into_drawing_area();
                svg_draw(&root).map_err(fail)?;
                root.present().map_err(|e| fail(Box::new(e)))
            } else {
                // Drawn into memory and encoded there, then written: a full disk is an
                // io::Error in its own words ("No space left on device"), not the bitmap
                // backend's debug dump of one.
                let mut pixels = vec![0u8; size.0 as usize * size.1 as usize * 3];
                {
                    let root = BitMapBackend::with_buffer(&mut pixels, size).into_drawing_area();
                    png_draw(&root).map_err(fail)?;
                    root.present().map_err(|e| fail(Box::new(e)))?;
                }
                let mut png = Vec::new();
                image::ImageEncoder::write_image(
                    image::codecs::png::PngEncoder::new(&mut png),
                    &pixels,
                    size.0,
                    size.1,
                    image::ColorType::Rgb8,
                )
                .map_err(|e| fail(Box::new(e)))?;
                std::fs::write(partial, png).map_err(|e| fail(Box::new(e)))
            }
        },
        |e| fail(Box::new(e)),
    )
}

pub(crate) type Chart<'a, DB> = ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// Pixels a legend row takes (14 px text and its spacing), and the legend box's padding.
const LEGEND_ROW_PX: f64 = 20.0;
const LEGEND_PAD_PX: f64 = 22.0;
/// Pixels of a panel that are not its plotting area: the x labels and the margins.
const PANEL_FRAME_PX: f64 = 35.0 + 20.0;

/// One panel over time: axes, grid and labels. Its y axis reaches above `data_max` far
/// enough that a legend of `legend_rows` rows in the upper right covers no data; returns the
/// chart and the top of its y axis.
pub(crate) fn panel<'a, DB: DrawingBackend>(
    area: &'a DrawingArea<DB, Shift>,
    t_start: f64,
    t_end: f64,
    data_max: f64,
    y_desc: &str,
    legend_rows: usize,
) -> Result<(Chart<'a, DB>, f64), Box<dyn std::error::Error>>
where
    DB::ErrorType: 'static,
{
    let plot_px = (f64::from(area.dim_in_pixel().1) - PANEL_FRAME_PX).max(50.0);
    let legend_px = legend_rows as f64 * LEGEND_ROW_PX + LEGEND_PAD_PX;
    let data_share = ((plot_px - legend_px) / plot_px).clamp(0.3, 0.95);
    let y_max = data_max.max(1e-9) / data_share;
    let mut chart = ChartBuilder::on(area)
        .margin(10)
        .x_label_area_size(35)
        .y_label_area_size(70)
        .build_cartesian_2d(t_start..t_end, 0.0..y_max)?;
    chart.configure_mesh().x_desc("time (s)").y_desc(y_desc).label_style(("sans-serif", 14)).draw()?;
    Ok((chart, y_max))
}

/// A legend swatch at `(x, y)` dashed like its line (a macro: the composed element's type
/// is the backend's, which only the legend's closure knows).
macro_rules! dashed_swatch {
    ($x:expr, $y:expr, $style:expr) => {{
        let style: ShapeStyle = $style.into();
        EmptyElement::at(($x, $y))
            + PathElement::new(vec![(0, 0), (6, 0)], style)
            + PathElement::new(vec![(9, 0), (14, 0)], style)
            + PathElement::new(vec![(17, 0), (20, 0)], style)
    }};
}
pub(crate) use dashed_swatch;

/// The surface transitions as dashed red lines (in the legend once), then the legend.
pub(crate) fn finish<'a, DB: DrawingBackend + 'a>(
    chart: &mut Chart<'a, DB>,
    transitions: &[f64],
    y_max: f64,
) -> Result<(), Box<dyn std::error::Error>>
where
    DB::ErrorType: 'static,
{
    for (k, &t) in transitions.iter().enumerate() {
        let red = RED.stroke_width(2);
        let series = chart.draw_series(DashedLineSeries::new(vec![(t, 0.0), (t, y_max)], 6, 4, red))?;
        if k == 0 {
            series.label("surface changes").legend(move |(x, y)| dashed_swatch!(x, y, red));
        }
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .background_style(WHITE.mix(0.9))
        .border_style(BLACK)
        .label_font(("sans-serif", 14))
        .draw()?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The columns of a white bitmap that `text`, drawn in black at 100 px from x = 10,
    /// inked: at that size a side bearing is several pixels.
    fn inked_columns(text: &str) -> Vec<usize> {
        register_font();
        let (w, h) = (300u32, 160u32);
        let mut pixels = vec![255u8; (w * h * 3) as usize];
        {
            let root = BitMapBackend::with_buffer(&mut pixels, (w, h)).into_drawing_area();
            let style = TextStyle::from(("sans-serif", 100).into_font()).color(&BLACK);
            root.draw_text(text, &style, (10, 10)).unwrap();
            root.present().unwrap();
        }
        (0..w as usize).filter(|&x| (0..h as usize).any(|y| pixels[(y * w as usize + x) * 3] < 128)).collect()
    }

    #[test]
    fn glyphs_keep_their_side_bearings() {
        // DejaVu Sans's "l" has a left side bearing of 193/2048 em, 9.4 px at 100 px: its ink
        // starts that far right of the pen. Drawn at the pen without it, "c" and "l" touched at
        // label sizes and "oracle's" read "orade's" (vendor/plotters/PATCHED.md).
        let l = inked_columns("l");
        assert!((18..=21).contains(&l[0]), "{l:?}");
        // The gap in "cl" is the c's right bearing and the l's left one (about 15 px).
        let cl = inked_columns("cl");
        let gap = cl.windows(2).map(|w| w[1] - w[0] - 1).max().unwrap();
        assert!(gap >= 12, "{gap} px between c and l: {cl:?}");
    }
}
