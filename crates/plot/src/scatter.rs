//! Scatter figures: `r` against speed with fitted power laws (`lqri tune`), and closed loop
//! against oracle (`lqri experiment benchmark`).

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::{Drawn, FigureError, write_figure};

/// One group of `lqri tune`: its windows `(speed m/s, r)` and its fit `r = exp(ln_c)·v^slope`
/// with the scatter `exp(±scatter_ln)`.
#[derive(Debug, Clone, PartialEq)]
pub struct FitGroup<'a> {
    /// Its label.
    pub label: &'a str,
    /// Its windows.
    pub windows: &'a [(f64, f64)],
    /// `ln c`.
    pub ln_c: f64,
    /// The slope.
    pub slope: f64,
    /// Standard deviation of `ln r` about the fit.
    pub scatter_ln: f64,
}

/// One benchmark run: travel time relative to the oracle's (−1), and share above 1.2·r0 minus
/// the oracle's, by terrain.
#[derive(Debug, Clone, PartialEq)]
pub struct BenchPoint<'a> {
    /// The terrain.
    pub terrain: &'a str,
    /// `time / oracle time − 1`.
    pub time_difference: f64,
    /// `share − oracle share`.
    pub exceed_difference: f64,
}

const PALETTE: [RGBColor; 6] = [BLUE, RED, GREEN, MAGENTA, RGBColor(230, 140, 0), CYAN];

fn colour(i: usize) -> RGBColor {
    PALETTE.get(i % PALETTE.len()).copied().unwrap_or(BLUE)
}

/// `r` against speed on log–log axes: each group's windows, its fit and its ±1 scatter band,
/// and the set point `r0`. SVG or PNG by `path`'s extension.
pub fn write_fit_figure(
    path: &Path,
    title: &str,
    quantity: crate::log::Quantity<'_>,
    groups: &[FitGroup<'_>],
    r0: f64,
) -> Result<(), FigureError> {
    let all = || groups.iter().flat_map(|g| g.windows.iter()).filter(|(v, r)| *v > 0.0 && *r > 0.0);
    let (v_lo, v_hi) = all().fold((f64::INFINITY, 0.0f64), |(lo, hi), (v, _)| (lo.min(*v), hi.max(*v)));
    let (r_lo, r_hi) = all().fold((r0, r0), |(lo, hi), (_, r)| (lo.min(*r), hi.max(*r)));
    let (v_lo, v_hi) = if v_lo.is_finite() { (0.0, v_hi * 1.15) } else { (0.0, 1.0) };
    let (r_lo, r_hi) = (r_lo * 0.5, r_hi * 2.0);
    let frame = FitFrame { title, quantity, groups, r0, v: (v_lo, v_hi), r: (r_lo, r_hi) };
    write_figure(path, (1000, 700), |root| draw_fit(root, &frame), |root| draw_fit(root, &frame))
}

struct FitFrame<'a> {
    title: &'a str,
    quantity: crate::log::Quantity<'a>,
    groups: &'a [FitGroup<'a>],
    r0: f64,
    v: (f64, f64),
    r: (f64, f64),
}

fn draw_fit<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, f: &FitFrame<'_>) -> Drawn
where
    DB::ErrorType: 'static,
{
    let FitFrame { title, quantity, groups, r0, v: (v_lo, v_hi), r: (r_lo, r_hi) } = *f;
    {
        root.fill(&WHITE)?;
        let mut chart = ChartBuilder::on(root)
            .caption(title, ("sans-serif", 20))
            .margin(15)
            .x_label_area_size(40)
            .y_label_area_size(80)
            .build_cartesian_2d(
                v_lo..v_hi,
                (r_lo..r_hi).log_scale().with_key_points(log_ticks(r_lo, r_hi)),
            )?;
        // Ticks in six figures at most (a tick at 0.04 read `0.0400000000004`), and enough of
        // them on the log axis to read a value from (it had three or four).
        chart
            .configure_mesh()
            .x_desc("speed (m/s)")
            .y_desc(quantity.axis)
            .y_label_formatter(&|r| lqri_core::error::short(*r))
            .x_label_formatter(&|v| lqri_core::error::short(*v))
            .label_style(("sans-serif", 14))
            .draw()?;
        for (i, g) in groups.iter().enumerate() {
            let colour = colour(i);
            let points = g.windows.iter().filter(|(v, r)| *v > 0.0 && *r > 0.0);
            chart
                .draw_series(points.map(|&p| Circle::new(p, 2, colour.mix(0.4).filled())))?
                .label(short(g.label))
                .legend(move |(x, y)| Circle::new((x + 10, y), 4, colour.filled()));
            // With the slope common to all groups, each fit holds at every speed: drawn across.
            let (lo, hi) = (0.05 * v_hi, v_hi);
            {
                // Only within the axes: below the bottom a fit was drawn flat along it.
                let line = |k: f64| {
                    (0..=80)
                        .map(move |j| {
                            let v = lo * (hi / lo).powf(j as f64 / 80.0);
                            (v, (g.ln_c + g.slope * v.ln() + k * g.scatter_ln).exp())
                        })
                        .filter(move |&(_, r)| (r_lo..=r_hi).contains(&r))
                };
                chart.draw_series(LineSeries::new(line(0.0), colour.stroke_width(2)))?;
                chart.draw_series(DashedLineSeries::new(line(1.0), 5, 4, colour.stroke_width(1)))?;
                chart.draw_series(DashedLineSeries::new(line(-1.0), 5, 4, colour.stroke_width(1)))?;
            }
        }
        chart
            .draw_series(DashedLineSeries::new(vec![(v_lo, r0), (v_hi, r0)], 8, 5, BLACK.stroke_width(2)))?
            .label(quantity.set_point)
            .legend(|(x, y)| crate::dashed_swatch!(x, y, BLACK.stroke_width(2)));
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperLeft)
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font(("sans-serif", 14))
            .draw()?;
        Ok(())
    }
}

/// Ticks of a log axis over `[lo, hi]`: 1, 2, 3 and 5 of each decade, or every digit when
/// that gives fewer than five (plotters' own gave three or four, none below the first decade).
fn log_ticks(lo: f64, hi: f64) -> Vec<f64> {
    let ticks = |digits: &[f64]| -> Vec<f64> {
        if !(lo.is_finite() && hi.is_finite() && lo > 0.0 && hi > lo) {
            return Vec::new();
        }
        let (first, last) = (lo.log10().floor() as i32, hi.log10().ceil() as i32);
        (first..=last)
            // Divided for negative exponents: 3/10 is 0.3, 3·0.1 is 0.30000000000000004.
            .flat_map(|e| {
                digits.iter().map(move |d| if e < 0 { d / 10f64.powi(-e) } else { d * 10f64.powi(e) })
            })
            .filter(|t| (lo..=hi).contains(t))
            .collect()
    };
    let coarse = ticks(&[1.0, 2.0, 3.0, 5.0]);
    if coarse.len() >= 5 { coarse } else { ticks(&[1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0]) }
}

/// A log's name as a legend shows it: each file of a pair by its folder and name.
fn short(label: &str) -> String {
    label
        .split(',')
        .map(|part| {
            let path = Path::new(part);
            let name = path.file_name().map(|n| n.to_string_lossy()).unwrap_or_default();
            match path.parent().and_then(Path::file_name) {
                Some(dir) => format!("{}/{name}", dir.to_string_lossy()),
                None => name.into_owned(),
            }
        })
        .collect::<Vec<_>>()
        .join(",")
}

/// Closed loop against oracle, run by run: time difference (%) against the difference in the
/// share above 1.2·r0 (points), with the benchmark's bars (±10 %, +10 points) dashed.
pub fn write_bench_figure(path: &Path, title: &str, points: &[BenchPoint<'_>]) -> Result<(), FigureError> {
    let mut terrains: Vec<&str> = Vec::new();
    for p in points {
        if !terrains.contains(&p.terrain) {
            terrains.push(p.terrain);
        }
    }
    let x_max = points.iter().map(|p| (100.0 * p.time_difference).abs()).fold(15.0, f64::max) * 1.1;
    let y_max = points.iter().map(|p| (100.0 * p.exceed_difference).abs()).fold(15.0, f64::max) * 1.1;
    let frame = BenchFrame { title, points, terrains: &terrains, x_max, y_max };
    write_figure(path, (1000, 700), |root| draw_bench(root, &frame), |root| draw_bench(root, &frame))
}

struct BenchFrame<'a> {
    title: &'a str,
    points: &'a [BenchPoint<'a>],
    terrains: &'a [&'a str],
    x_max: f64,
    y_max: f64,
}

fn draw_bench<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, f: &BenchFrame<'_>) -> Drawn
where
    DB::ErrorType: 'static,
{
    let BenchFrame { title, points, terrains, x_max, y_max } = *f;
    {
        root.fill(&WHITE)?;
        let mut chart = ChartBuilder::on(root)
            .caption(title, ("sans-serif", 20))
            .margin(15)
            .x_label_area_size(40)
            .y_label_area_size(60)
            .build_cartesian_2d(-x_max..x_max, -y_max..y_max)?;
        chart
            .configure_mesh()
            .x_desc("travel time − oracle's (%)")
            .y_desc("share above 1.2·r0 − oracle's (points)")
            .label_style(("sans-serif", 14))
            .draw()?;
        for bar in [
            vec![(-10.0, -y_max), (-10.0, y_max)],
            vec![(10.0, -y_max), (10.0, y_max)],
            vec![(-x_max, 10.0), (x_max, 10.0)],
        ] {
            chart.draw_series(DashedLineSeries::new(bar, 8, 5, BLACK.stroke_width(1)))?;
        }
        for (i, terrain) in terrains.iter().enumerate() {
            let colour = colour(i);
            let mine = points.iter().filter(|p| p.terrain == *terrain);
            chart
                .draw_series(mine.map(|p| {
                    Circle::new(
                        (100.0 * p.time_difference, 100.0 * p.exceed_difference),
                        4,
                        colour.mix(0.7).filled(),
                    )
                }))?
                .label(*terrain)
                .legend(move |(x, y)| Circle::new((x + 10, y), 4, colour.filled()));
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::LowerRight)
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font(("sans-serif", 14))
            .draw()?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::log_ticks;

    #[test]
    fn a_log_axis_has_ticks_in_every_decade_it_spans() {
        // The tune figure's range: plotters gave 0.01 to 0.04 only.
        assert_eq!(log_ticks(0.0014, 0.044), vec![0.002, 0.003, 0.005, 0.01, 0.02, 0.03]);
        // Under a decade: every digit.
        assert_eq!(log_ticks(0.11, 0.45), vec![0.2, 0.3, 0.4]);
        assert!(log_ticks(0.0, 1.0).is_empty());
    }
}
