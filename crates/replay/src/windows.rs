//! A recorded run's steady windows as the plant will play them: its readings within the IMU's
//! range, gravity on z, and each window's vertical samples (and with the vector sum, its x and
//! y) with what the analysis said of it.

use lqri_fit::RunLog;
use lqri_fit::observe::{observe_counted, observe_summed};

use crate::error::ReplayError;
use crate::ground::MIN_RATIO;

/// A steady window's samples and what the analysis said of it.
pub(crate) struct Taken {
    pub(crate) speed_mps: f64,
    pub(crate) log: usize,
    pub(crate) t_start_s: f64,
    pub(crate) r: f64,
    pub(crate) aw_mps2: Option<f64>,
    pub(crate) samples: Vec<f64>,
    pub(crate) horizontal: Vec<[f64; 2]>,
}

/// `run` as the plant plays it to a controller that takes gravity included, and how many of its
/// readings were beyond the IMU's range ±16 g. Those are set to NaN, so their windows are
/// dropped as the node drops them (`tune` does the same). A driver's removed gravity is put back
/// on z, as `tune` does (and the node, told `imu.gravity = "removed"`). Without it the ratio,
/// whose DC is gravity's, was ×300 and no run arrived. A mean that is neither (an axis in g, or
/// pointing down) is refused, as `tune` refuses it.
pub(crate) fn as_played(run: &RunLog) -> Result<(RunLog, u64), ReplayError> {
    let mut out = run.clone();
    let read = lqri_fit::imu_check::as_the_node_reads(&mut out.az.signals)
        .map_err(|message| ReplayError::Imu { log: run.name.clone(), message })?;
    Ok((out, read.beyond_range_samples))
}

/// Windows of one run that [`take_windows`] left out, by why.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct Dropped {
    pub(crate) irregular: usize,
    pub(crate) still: usize,
    /// Windows with no speed sample in them (the speed's stamps do not reach them).
    pub(crate) no_speed: usize,
}

/// The steady windows of `run` (the `log`-th) at `fs` Hz, appended to `taken`: their speed,
/// `r` and samples are the vertical's whichever the axes read; with `factors`, their `a_w` is
/// the vector sum's total and their x and y samples are kept too.
pub(crate) fn take_windows(
    run: &RunLog,
    log: usize,
    fs: f64,
    factors: Option<[f64; 3]>,
    taken: &mut Vec<Taken>,
) -> Result<Dropped, ReplayError> {
    let n = (fs.round() as usize).max(1);
    let vertical = vertical_of(&run.az);
    let (windows, lost) =
        observe_counted(&vertical, &run.track, Some(fs)).map_err(|e| ReplayError::log(&run.name, e))?;
    let totals = match factors {
        Some(k) => {
            observe_summed(&run.az, &run.track, Some(fs), Some(k))
                .map_err(|e| ReplayError::log(&run.name, e))?
                .0
        }
        None => Vec::new(),
    };
    // Both analyses lay the same grid on the same stamps: a window of one is at the same start
    // in the other, unless the other dropped it (a non-finite x or y).
    let mut totals = totals.iter().peekable();
    let times = sorted_times(&run.az.time_s);
    let z = run.az.signals.len().saturating_sub(1);
    // The grid's own losses (a gap, a non-finite or out-of-range sample) are irregular too.
    let mut dropped = Dropped { irregular: lost.gaps + lost.non_finite, ..Dropped::default() };
    dropped.no_speed =
        windows.iter().filter(|w| w.left_out == Some(lqri_fit::observe::LeftOutReason::NoSpeed)).count();
    for w in windows.iter().filter(|w| w.steady()) {
        while totals.next_if(|o| o.t_start_s < w.t_start_s).is_some() {}
        if w.r.is_nan() || w.r <= MIN_RATIO {
            dropped.still += 1;
            continue;
        }
        let (Some(speed), Some(samples)) = (w.speed_mps, samples_of(run, &times, w.t_start_s, n, fs, z))
        else {
            dropped.irregular += 1;
            continue;
        };
        let (aw_mps2, horizontal) = match factors {
            None => (w.aw_mps2, Vec::new()),
            Some(_) => {
                let total = totals.next_if(|o| o.t_start_s == w.t_start_s).and_then(|o| o.aw_mps2);
                let x = samples_of(run, &times, w.t_start_s, n, fs, 0);
                let y = samples_of(run, &times, w.t_start_s, n, fs, 1);
                let (Some(total), Some(x), Some(y)) = (total, x, y) else {
                    // The plant plays z, x and y together: a window without all three is not played.
                    dropped.irregular += 1;
                    continue;
                };
                (Some(total), x.into_iter().zip(y).map(|(a, b)| [a, b]).collect())
            }
        };
        taken.push(Taken {
            speed_mps: speed.abs(),
            log,
            t_start_s: w.t_start_s,
            r: w.r,
            aw_mps2,
            samples,
            horizontal,
        });
    }
    Ok(dropped)
}

/// The log's stamps with their rows, sorted by stamp.
fn sorted_times(time_s: &[f64]) -> Vec<(f64, usize)> {
    let mut t: Vec<(f64, usize)> = time_s.iter().copied().enumerate().map(|(i, t)| (t, i)).collect();
    t.retain(|(t, _)| t.is_finite());
    t.sort_by(|a, b| a.0.total_cmp(&b.0));
    t
}

/// The log's vertical acceleration alone (its last signal: z, or the only one).
fn vertical_of(columns: &lqri_logs::CsvColumns) -> std::borrow::Cow<'_, lqri_logs::CsvColumns> {
    if columns.signals.len() <= 1 {
        return std::borrow::Cow::Borrowed(columns);
    }
    let last = columns.signals.len() - 1;
    std::borrow::Cow::Owned(lqri_logs::CsvColumns {
        source: columns.source.clone(),
        time_s: columns.time_s.clone(),
        signals: columns.signals.get(last).cloned().into_iter().collect(),
        signal_names: columns.signal_names.get(last).cloned().into_iter().collect(),
    })
}

/// The `n` samples of signal `signal` in the window starting at `t0`, if the log holds exactly
/// that many there and every one is finite.
fn samples_of(
    run: &RunLog,
    times: &[(f64, usize)],
    t0: f64,
    n: usize,
    fs_hz: f64,
    signal: usize,
) -> Option<Vec<f64>> {
    // Half a period either side: a sample belongs to the window its stamp rounds into.
    let (lo, hi) = (t0 - 0.5 / fs_hz, t0 + (n as f64 - 0.5) / fs_hz);
    let first = times.partition_point(|(t, _)| *t < lo);
    let last = times.partition_point(|(t, _)| *t < hi);
    let az = run.az.signals.get(signal)?;
    let out: Vec<f64> = times.get(first..last)?.iter().filter_map(|&(_, i)| az.get(i).copied()).collect();
    (out.len() == n && out.iter().all(|a| a.is_finite())).then_some(out)
}
