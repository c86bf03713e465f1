//! The time grid `lqri analyze` lays over a log's sorted samples: window `k` is the grid
//! `t₀ + k·Δt_win + j/f_s`; samples on it are fed as they are, others resampled onto it, and
//! a window that would need a value inside a gap is skipped.

use lqri_core::ratio::{GAP_PERIODS, RatioMeter, WindowEnd};

use crate::analyze::{TimingReport, WindowRatio};
use crate::csv_log::CsvColumns;

/// A stamp within this fraction of a period of its grid point counts as on the grid.
pub(crate) const ON_GRID: f64 = 0.01;

/// The time grid laid over a log's sorted samples, and the meter its windows are fed to.
pub(crate) struct Grid<'a> {
    pub(crate) columns: &'a CsvColumns,
    pub(crate) order: &'a [usize],
    pub(crate) n: usize,
    pub(crate) period: f64,
    pub(crate) meter: &'a mut RatioMeter,
    /// One sample of every signal, as it is fed (reused, window after window).
    pub(crate) sample: Vec<f64>,
    pub(crate) windows: Vec<WindowRatio>,
}

/// The value of `column` at the `k`-th sample in time order. Every column is as long as the
/// stamps and `order` indexes them, so the NaN (a missing value) never shows in practice.
pub(crate) fn in_order(column: &[f64], order: &[usize], k: usize) -> f64 {
    order.get(k).and_then(|&i| column.get(i)).copied().unwrap_or(f64::NAN)
}

impl Grid<'_> {
    fn stamp(&self, k: usize) -> f64 {
        in_order(&self.columns.time_s, self.order, k)
    }

    /// Lays window after window, counting resampled and skipped ones in `timing`; returns how
    /// many windows the loop examined (linear in the samples, whatever the stamps).
    pub(crate) fn lay(&mut self, timing: &mut TimingReport) -> u64 {
        let mut examined = 0u64;
        let Some(last) = self.order.len().checked_sub(1) else {
            return examined;
        };
        let (t0, t_last) = (self.stamp(0), self.stamp(last));
        let (n, period) = (self.n, self.period);
        let mut cursor = 0;
        let window_s = n as f64 * period;
        let mut k: u64 = 0;
        // The grid runs from the first sample, and starts again at the first sample after an
        // empty stretch: a measured rate is off by parts per million, which over a long
        // stretch without data (a stray stamp 0 before data stamped at 1.7·10⁹ s) would
        // misalign every window after it.
        let (mut origin_s, mut origin_k) = (t0, 0u64);
        loop {
            examined += 1;
            let this = k;
            k = k.saturating_add(1);
            let grid = |j: usize| origin_s + ((this - origin_k) as f64 * n as f64 + j as f64) * period;
            if grid(n - 1) > t_last + ON_GRID * period {
                break;
            }
            // The first sample at or after the window's first grid point, less the tolerance.
            while cursor < self.order.len() && self.stamp(cursor) < grid(0) - ON_GRID * period {
                cursor += 1;
            }
            // A window with no sample at all lies inside a gap: jump to the window of the next
            // sample in one step (a stamp far in the future must not cost a loop per window).
            if cursor < self.order.len() && self.stamp(cursor) > grid(n - 1) + ON_GRID * period {
                let next =
                    (((self.stamp(cursor) - t0) / window_s).floor() as u64).max(this.saturating_add(1));
                if next == this {
                    // Beyond 2^64 windows: nothing more can be windowed.
                    break;
                }
                timing.skipped_windows = timing.skipped_windows.saturating_add(next - this);
                k = next;
                (origin_s, origin_k) = (self.stamp(cursor), next);
                continue;
            }
            let on_grid = cursor + n <= self.order.len()
                && (0..n).all(|j| (self.stamp(cursor + j) - grid(j)).abs() <= ON_GRID * period);
            if on_grid {
                self.push_on_grid(this, cursor);
            } else if self.push_resampled(this, cursor, &grid) {
                timing.resampled_windows += 1;
            } else {
                timing.skipped_windows += 1;
            }
        }
        examined
    }

    /// Window `index`, its samples on the grid from `cursor`: fed as they are.
    fn push_on_grid(&mut self, index: u64, cursor: usize) {
        for j in 0..self.n {
            for (s, col) in self.sample.iter_mut().zip(&self.columns.signals) {
                *s = in_order(col, self.order, cursor + j);
            }
            if let Some(WindowEnd::Ratio(r)) = self.meter.push(&self.sample) {
                self.windows.push(WindowRatio { index, t_start_s: self.stamp(cursor), r });
            }
        }
    }

    /// Window `index`, off the grid: resampled onto it by linear interpolation, if every grid
    /// point has neighbours at most a gap's length apart (false, and nothing fed, if not).
    fn push_resampled(&mut self, index: u64, cursor: usize, grid: &dyn Fn(usize) -> f64) -> bool {
        let brackets: Option<Vec<(usize, f64)>> =
            (0..self.n).map(|j| bracket(self.order, self.columns, cursor, grid(j), self.period)).collect();
        let Some(brackets) = brackets else {
            return false;
        };
        let last = self.order.len().saturating_sub(1);
        for &(i, f) in &brackets {
            for (s, col) in self.sample.iter_mut().zip(&self.columns.signals) {
                let (a, b) = (in_order(col, self.order, i), in_order(col, self.order, (i + 1).min(last)));
                *s = if f == 0.0 { a } else { a + (b - a) * f };
            }
            if let Some(WindowEnd::Ratio(r)) = self.meter.push(&self.sample) {
                self.windows.push(WindowRatio { index, t_start_s: grid(0), r });
            }
        }
        true
    }
}

/// The sample `i` at or before `t` (searching from `from`, the window's first candidate) and
/// the fraction of the way to sample `i + 1`, if both exist and are at most a gap apart.
/// A sample on `t` (within the grid tolerance) is taken as it is.
fn bracket(order: &[usize], columns: &CsvColumns, from: usize, t: f64, period: f64) -> Option<(usize, f64)> {
    let stamp = |k: usize| in_order(&columns.time_s, order, k);
    // `from` may be just after `t` when the window starts in a gap's shadow: step back.
    let mut i = from.min(order.len().saturating_sub(1));
    while i > 0 && stamp(i) > t + ON_GRID * period {
        i -= 1;
    }
    while i + 1 < order.len() && stamp(i + 1) <= t + ON_GRID * period {
        i += 1;
    }
    if (stamp(i) - t).abs() <= ON_GRID * period {
        return Some((i, 0.0));
    }
    if stamp(i) > t || i + 1 >= order.len() {
        return None;
    }
    let (a, b) = (stamp(i), stamp(i + 1));
    (b - a <= GAP_PERIODS * period).then(|| (i, (t - a) / (b - a)))
}
