//! A log's sorted samples fed through the core's time grid ([`lqri_core::grid`], the rule the
//! online controller follows too), with the windows numbered from the log's first stamp.

use lqri_core::grid::{GridMeter, GridStep};
use lqri_core::ratio::WindowEnd;

use crate::analyze::{TimingReport, WindowRatio};
use crate::comfort_pass::ComfortPass;
use crate::csv_log::CsvColumns;

/// The value of `column` at the `k`-th sample in time order. Every column is as long as the
/// stamps and `order` indexes them, so the NaN (a missing value) never shows in practice.
fn in_order(column: &[f64], order: &[usize], k: usize) -> f64 {
    order.get(k).and_then(|&i| column.get(i)).copied().unwrap_or(f64::NAN)
}

/// Feeds the samples in `order` (sorted, stamps distinct) to `grid`; returns the windows with
/// a ratio, counting breaks, and windows dropped or skipped, in `timing`.
///
/// A window's number is its place on the grid from the first stamp, `t₀`: after a break the
/// grid starts at the sample after it, whose window is numbered by its time from `t₀` (at
/// least one more than the window the break dropped), so that windows lost to gaps leave a
/// hole in the numbering instead of renumbering the rest. Every number skipped that way is a
/// skipped window: the one the gap fell in, and any wholly inside it.
pub(crate) fn lay(
    columns: &CsvColumns,
    order: &[usize],
    grid: &mut GridMeter,
    timing: &mut TimingReport,
    mut comfort: Option<&mut ComfortPass>,
) -> Vec<WindowRatio> {
    let t0 = in_order(&columns.time_s, order, 0);
    let window_s = grid.meter().window_samples() as f64 / grid.meter().config().fs_hz;
    let mut sample = vec![0.0; columns.signals.len()];
    let mut windows = Vec::new();
    // The number of the segment's first window, and how many of its windows have ended.
    let (mut base, mut ended) = (0u64, 0u64);
    for k in 0..order.len() {
        let t = in_order(&columns.time_s, order, k);
        for (s, column) in sample.iter_mut().zip(&columns.signals) {
            *s = in_order(column, order, k);
        }
        match grid.push(t, &sample) {
            GridStep::Open => {}
            GridStep::Ended(end) => {
                if let WindowEnd::Ratio(r) = end {
                    // The comfort measure reads the window the ratio has just been computed on.
                    let index = base + ended;
                    let meter = grid.meter();
                    let aw_mps2 =
                        comfort.as_deref_mut().and_then(|c| c.window(index, |i| meter.last_window(i)));
                    windows.push(WindowRatio { index, t_start_s: grid.ended_start_s(), r, aw_mps2 });
                }
                ended += 1;
            }
            GridStep::Broken { dropped } => {
                let open = base.saturating_add(ended);
                let by_time = ((t - t0) / window_s).floor();
                // `as` saturates: a stamp 10³⁰⁰ s on is the last number there is.
                let next = (by_time as u64).max(open.saturating_add(u64::from(dropped)));
                timing.skipped_windows = timing.skipped_windows.saturating_add(next - open);
                (base, ended) = (next, 0);
            }
        }
    }
    let counts = grid.counts();
    timing.gaps = counts.breaks;
    timing.short_windows = counts.short_windows;
    timing.resampled_windows = counts.resampled_windows;
    timing.surplus_samples = counts.surplus_samples;
    windows
}
