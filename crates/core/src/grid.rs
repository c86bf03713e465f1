//! Windows of time, not of sample counts: samples laid on the window's time grid before the
//! ratio meter sees them (SPEC §5). The one home of the rule, for the online controller and
//! for log analysis alike.
//!
//! The grid starts at the first sample, `t₀`, with a slot every period `T = 1/f_s`; window `k`
//! is slots `kN … kN + N − 1`. Samples come in time order, and each takes the next free slot
//! as it is, unless its stamp says otherwise:
//! - a sample stamped less than a period either side of the next free slot takes it: a sensor
//!   samples at its own steady rate, and a driver that stamps on receipt (over USB or serial,
//!   at a loop's ticks) or a DDS delivery moves the stamp, not the sample, by up to a period;
//! - a sample stamped a period or more after the next free slot takes the slot nearest its
//!   stamp: the slots it skips are missing, each filled by linear interpolation between the
//!   samples either side (counted). One lost sample can pass for lateness (the slots after it
//!   then lag by a period, until the next loss or late stamp): a slot is never more than a
//!   period from its sample's stamp;
//! - a sample stamped a period or more before the next free slot is surplus (an IMU faster
//!   than `f_s`), dropped and counted.
//!
//! "A period", to [`SLOT_MARGIN`]: a stamp one period off by rounding counts as one off.
//!
//! Samples are not interpolated onto exact times: linear interpolation at half a period's
//! offset has the gain `|cos(π f / f_s)|` at frequency `f`, 0.26 at 25 Hz of 60 Hz, so
//! jittered stamps read as smoother ground (a lower `r`, the unsafe direction).
//!
//! A window is judged by time:
//! - a step between two samples longer than the longest gap ([`longest_gap_s`]: 0.1 s, or
//!   10 % of the window if that is shorter, and never under 1.5 periods) is a break: the
//!   window it falls in is dropped and counted, and the grid starts again at the sample after
//!   it;
//! - a window with more than `⌊0.1 N⌋` missing slots ([`MISSING_SHARE`]) is dropped and
//!   counted: interpolation may bridge a late or lost sample, not stand in for many;
//! - a sample with a non-finite value spoils the window it arrives in, and any slot it is a
//!   neighbour of (the meter's rule for a non-finite value).
//!
//! A regular log (every sample within a period of its slot, none missing) is fed exactly as
//! it was recorded. [`GridMeter::push`] allocates nothing: its buffers are made in
//! [`GridMeter::new`].

use crate::error::ConfigError;
use crate::ratio::{GAP_PERIODS, MeterCounts, RatioConfig, RatioMeter, WindowEnd};

/// How much less than a whole period off its slot a stamp must be to take it, in periods: a
/// stamp a period late to rounding is the next slot's (a regular log that lost one sample
/// has that slot interpolated, whichever way the division rounds).
pub const SLOT_MARGIN: f64 = 1e-6;

/// The longest step between two samples bridged by interpolation, s (for a 1 s window; at most
/// [`MISSING_SHARE`] of a shorter window).
pub const LONGEST_GAP_S: f64 = 0.1;
/// The largest share of a window's `N` samples that may be missing, late ones or lost ones.
pub const MISSING_SHARE: f64 = 0.1;

/// The longest step between samples a window may bridge at `fs_hz` with windows of
/// `window_s`, s: [`LONGEST_GAP_S`], or [`MISSING_SHARE`] of the window if shorter, never under
/// [`GAP_PERIODS`] periods. A bridged step then spans less than a window, so one sample ends
/// at most one window.
pub fn longest_gap_s(fs_hz: f64, window_s: f64) -> f64 {
    (LONGEST_GAP_S.min(MISSING_SHARE * window_s)).max(GAP_PERIODS / fs_hz)
}

/// The most samples a window of `n` may miss and still give a ratio.
pub fn max_missing(n: usize) -> usize {
    (MISSING_SHARE * n as f64 + 1e-9).floor() as usize
}

/// What a sample did to the windows.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum GridStep {
    /// The sample went into the open window (or was surplus, or refused: a stamp not after
    /// the last).
    Open,
    /// The sample filled the open window's last slot: its result.
    Ended(WindowEnd),
    /// The step before this sample was longer than the longest gap: the open window was
    /// dropped if it had any slot filled (`dropped`), and the grid starts at this sample.
    Broken {
        /// A window with slots filled was dropped.
        dropped: bool,
    },
}

/// Counters of the grid's life.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct GridCounts {
    /// Steps longer than the longest gap: the grid started again after each.
    pub breaks: u64,
    /// Windows dropped at a break (they had slots filled).
    pub gap_windows: u64,
    /// Windows dropped for more missing slots than [`MISSING_SHARE`] allows.
    pub short_windows: u64,
    /// Windows that gave a ratio with at least one slot interpolated (a missing sample).
    pub resampled_windows: u64,
    /// Samples dropped for coming more than a period before their slot (an IMU faster than
    /// the configured rate).
    pub surplus_samples: u64,
    /// Slots filled: the work done, linear in the samples.
    pub points: u64,
}

/// The ratio meter fed on a time grid: see the module's documentation.
#[derive(Debug)]
pub struct GridMeter {
    meter: RatioMeter,
    period_s: f64,
    longest_gap_s: f64,
    max_missing: usize,
    /// The grid's start since the last break, s.
    origin_s: f64,
    /// The stamp of the last sample in order (kept or surplus), if any.
    last_s: Option<f64>,
    /// The last kept sample: its slot and values.
    slot: u64,
    last: Vec<f64>,
    /// A slot's values, as fed.
    point: Vec<f64>,
    /// The open window's missing slots, and whether a sample in it was not finite.
    missing: usize,
    spoiled: bool,
    /// The stamp of the open window's first slot (its sample's own, if one took it).
    open_start_s: f64,
    ended_start_s: f64,
    counts: GridCounts,
}

impl GridMeter {
    /// A meter over `weights.len()` signals on the grid of `config`.
    pub fn new(config: &RatioConfig, weights: &[f64]) -> Result<Self, ConfigError> {
        Ok(Self::around(RatioMeter::new(config, weights)?))
    }

    /// The grid laid before `meter` (its rate and window).
    pub fn around(meter: RatioMeter) -> Self {
        let config = meter.config();
        let signals = meter.signal_count();
        Self {
            period_s: 1.0 / config.fs_hz,
            longest_gap_s: longest_gap_s(config.fs_hz, config.window_s),
            max_missing: max_missing(meter.window_samples()),
            meter,
            origin_s: 0.0,
            last_s: None,
            slot: 0,
            last: vec![0.0; signals],
            point: vec![0.0; signals],
            missing: 0,
            spoiled: false,
            open_start_s: f64::NAN,
            ended_start_s: f64::NAN,
            counts: GridCounts::default(),
        }
    }

    /// The meter the grid feeds (its settings, counters and last spectrum).
    pub fn meter(&self) -> &RatioMeter {
        &self.meter
    }

    /// The meter's counters (windows completed and discarded, for any reason).
    pub fn meter_counts(&self) -> MeterCounts {
        self.meter.counts()
    }

    /// The grid's counters.
    pub fn counts(&self) -> GridCounts {
        self.counts
    }

    /// The longest step between samples bridged, s.
    pub fn longest_gap_s(&self) -> f64 {
        self.longest_gap_s
    }

    /// The stamp of the first slot of the window that ended last (the sample's own stamp
    /// where one took it), s; NaN before any.
    pub fn ended_start_s(&self) -> f64 {
        self.ended_start_s
    }

    /// Adds the sample `values` (one per signal) stamped `t_s`. A stamp that is not finite or
    /// not after the last is refused (the caller counts it); wrong-width values count as a
    /// non-finite sample.
    pub fn push(&mut self, t_s: f64, values: &[f64]) -> GridStep {
        if !t_s.is_finite() || self.last_s.is_some_and(|last| t_s <= last) {
            return GridStep::Open;
        }
        let finite = values.len() == self.last.len() && values.iter().all(|v| v.is_finite());
        let Some(last_s) = self.last_s.replace(t_s) else {
            self.start(t_s, values, finite);
            return GridStep::Open;
        };
        if t_s - last_s > self.longest_gap_s {
            self.counts.breaks += 1;
            let dropped = self.meter.filled() > 0;
            if dropped {
                self.counts.gap_windows += 1;
            }
            self.meter.restart();
            self.start(t_s, values, finite);
            return GridStep::Broken { dropped };
        }
        self.spoiled |= !finite;
        let x = (t_s - self.origin_s) / self.period_s;
        let next = self.slot + 1;
        if x <= next as f64 - 1.0 + SLOT_MARGIN {
            self.counts.surplus_samples += 1;
            return GridStep::Open;
        }
        // `as` saturates; a bridged step is at most a window, so `slot - next` is small.
        let slot = if x < next as f64 + 1.0 - SLOT_MARGIN { next } else { (x.round() as u64).max(next + 1) };
        let mut outcome = GridStep::Open;
        for s in next..slot {
            let f = (s - self.slot) as f64 / (slot - self.slot) as f64;
            for ((p, &a), b) in self.point.iter_mut().zip(&self.last).zip(padded(values)) {
                *p = a + (b - a) * f;
            }
            self.missing += 1;
            let start_s = self.origin_s + s as f64 * self.period_s;
            outcome = self.feed(start_s).unwrap_or(outcome);
        }
        self.keep(slot, values);
        self.point.copy_from_slice(&self.last);
        self.feed(t_s).unwrap_or(outcome)
    }

    /// Starts the grid at this sample, which takes its first slot.
    fn start(&mut self, t_s: f64, values: &[f64], finite: bool) {
        self.origin_s = t_s;
        (self.missing, self.spoiled) = (0, !finite);
        self.keep(0, values);
        self.point.copy_from_slice(&self.last);
        // N ≥ 4: the first slot never ends a window.
        let _ = self.feed(t_s);
    }

    /// The sample as the last kept one, in `slot` (a wrong width is kept as NaN, to spoil
    /// what it touches).
    fn keep(&mut self, slot: u64, values: &[f64]) {
        self.slot = slot;
        if values.len() == self.last.len() {
            self.last.copy_from_slice(values);
        } else {
            self.last.fill(f64::NAN);
        }
    }

    /// Feeds `self.point` to the meter as the next slot, stamped `start_s` if it opens a
    /// window; the window's end if it closes one.
    fn feed(&mut self, start_s: f64) -> Option<GridStep> {
        let n = self.meter.window_samples();
        let j = self.meter.filled();
        if j == 0 {
            self.open_start_s = start_s;
        }
        self.spoiled |= !self.point.iter().all(|v| v.is_finite());
        if j + 1 == n && self.missing > self.max_missing {
            self.counts.short_windows += 1;
            self.meter.discard_window();
        } else if j + 1 == n && self.spoiled {
            // A non-finite sample that is no slot's neighbour (surplus) still spoils.
            self.meter.discard_window();
        }
        self.counts.points += 1;
        let end = self.meter.push(&self.point)?;
        if self.missing > 0 && matches!(end, WindowEnd::Ratio(_)) {
            self.counts.resampled_windows += 1;
        }
        self.ended_start_s = self.open_start_s;
        (self.missing, self.spoiled) = (0, false);
        Some(GridStep::Ended(end))
    }
}

/// `values`, then NaN for ever: a sample of the wrong width interpolates to NaN.
fn padded(values: &[f64]) -> impl Iterator<Item = f64> + '_ {
    values.iter().copied().chain(std::iter::repeat(f64::NAN))
}
