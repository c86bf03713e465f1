//! `lqri tune`'s logs: each read with the axes its measure needs, checked to be one recording
//! each, and reduced to its windows; a log with no usable window left out and said.

use anyhow::Context;
use lqri_fit::tune::LogWindows;
use lqri_fit::{load_run, load_run_xyz};

use super::TuneArgs;
use super::measure::TuneMeasure;
use crate::failure::{Classify, Failure};

/// The windows of every LOG, the unusable ones left out (with a warning each).
pub(super) fn read(args: &TuneArgs, m: TuneMeasure) -> Result<Vec<LogWindows>, Failure> {
    let mut windows = Vec::with_capacity(args.logs.len());
    let mut seen = Vec::with_capacity(args.logs.len());
    for (i, spec) in args.logs.iter().enumerate() {
        let label = args.label.get(i).unwrap_or(spec);
        let log = match m.factors {
            Some(_) => load_run_xyz(spec),
            None => load_run(spec),
        }
        .with_context(|| spec.clone())
        .data()?;
        let this = crate::cmd::log_args::Recording::of(&log.az);
        crate::cmd::log_args::once_per_recording(&seen, spec, &this)?;
        let of = match m.factors {
            Some(k) => LogWindows::of_vector_sum(&log, label, k),
            None => LogWindows::of_measure(&log, label, m.measure),
        };
        windows.push(of.with_context(|| spec.clone()).data()?);
        seen.push((spec.clone(), this));
    }
    Ok(usable(windows))
}

/// The logs with a straight, steady window: one without (a run that only turns) says nothing
/// of the ground at a speed, so it is left out and said, not allowed to refuse the others.
/// If none has one, all are kept, for `tune` to refuse them naming why.
fn usable(windows: Vec<LogWindows>) -> Vec<LogWindows> {
    for w in windows.iter().filter(|w| w.rejected_speed_samples > 0) {
        crate::failure::note(&format!(
            "warning: {}: {} speed samples rejected (a non-finite stamp, speed or yaw rate)",
            w.name, w.rejected_speed_samples
        ));
    }
    for w in windows.iter().filter(|w| w.beyond_range_samples > 0) {
        crate::failure::note(&format!(
            "warning: {}: {} IMU samples beyond ±{} m/s², the IMU range the configuration keeps (16 g): the node takes them for no measurement, so their windows are left out here too",
            w.name,
            w.beyond_range_samples,
            lqri_core::error::fixed(lqri_core::config::DEFAULT_IMU_RANGE_MPS2, 1)
        ));
    }
    for w in windows.iter().filter(|w| w.reordered_stamps > 0) {
        // A clock that jumps back leaves its samples sorted among others: the windows then
        // mix two stretches of the run (a trial gave an r0 17 % off, without a word).
        crate::failure::note(&format!(
            "warning: {}: {} IMU samples with stamps out of order or repeated (sorted, or dropped): does its clock jump back? Its windows may mix two stretches of the run",
            w.name, w.reordered_stamps
        ));
    }
    let (usable, empty): (Vec<LogWindows>, Vec<LogWindows>) =
        windows.into_iter().partition(|w| !w.steady.is_empty());
    if usable.is_empty() {
        return empty;
    }
    for w in &empty {
        crate::failure::note(&format!(
            "warning: {}: no straight, steady window with vibration in it (of {}: {}; {} speed samples rejected as non-finite): left out",
            w.name,
            w.windows_in_all(),
            w.left_out.describe(),
            w.rejected_speed_samples
        ));
    }
    usable
}
