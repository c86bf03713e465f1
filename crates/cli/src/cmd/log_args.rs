//! What `tune` and `experiment replay` both check of the LOGs and `--label`s they are given.

use std::path::PathBuf;

use crate::failure::{Failure, usage_error};

/// Refuses a LOG whose files (as `files_of` resolves them) another LOG reads too: its
/// windows would count twice. `what` names the part compared in the message (`""` for the
/// whole LOG). Returns each LOG's files.
pub(crate) fn given_once<'a>(
    logs: &'a [String],
    what: &str,
    files_of: impl Fn(&str) -> Vec<PathBuf>,
) -> Result<Vec<(&'a String, Vec<PathBuf>)>, Failure> {
    let resolved: Vec<(&String, Vec<PathBuf>)> = logs.iter().map(|l| (l, files_of(l))).collect();
    for (i, (log, files)) in resolved.iter().enumerate() {
        let same = |other: &[PathBuf]| {
            files.iter().any(|f| other.iter().any(|e| lqri_logs::inputs::same_file(f, e)))
        };
        if let Some((first, _)) = resolved.iter().take(i).find(|(_, earlier)| same(earlier)) {
            let again = if log == first { String::new() } else { format!(" (as {first} and {log})") };
            return Err(usage_error(format!(
                "{log}{what} is given twice{again}: its windows would count twice"
            )));
        }
    }
    Ok(resolved)
}

/// Refuses `--label`s that are not one per LOG (none is fine) or that are empty.
pub(crate) fn labels_fit(labels: &[String], logs: usize) -> Result<(), Failure> {
    if !labels.is_empty() && labels.len() != logs {
        return Err(usage_error(format!(
            "--label: {} labels for {logs} logs; give one per log, in order, or none",
            labels.len()
        )));
    }
    if labels.iter().any(String::is_empty) {
        return Err(usage_error("--label: a label cannot be empty"));
    }
    Ok(())
}

/// Refuses a log that is another's recording under a second name: the same stamps, all of them,
/// and the same vertical acceleration up to a constant (a copy with gravity taken off, a bag
/// beside a copy of its MCAP), whose windows would count twice. Two simulated runs share their
/// stamps, not their vibration.
pub(crate) fn once_per_recording<'a>(
    seen: impl IntoIterator<Item = (&'a str, &'a lqri_logs::CsvColumns)>,
    name: &str,
    imu: &lqri_logs::CsvColumns,
) -> Result<(), Failure> {
    fn vertical(c: &lqri_logs::CsvColumns) -> &[f64] {
        c.signals.last().map_or(&[][..], Vec::as_slice)
    }
    let same = |other: &lqri_logs::CsvColumns| {
        let (a, b) = (vertical(other), vertical(imu));
        if other.time_s != imu.time_s || a.len() != b.len() || a.is_empty() {
            return false;
        }
        let offset = a.first().zip(b.first()).map_or(0.0, |(x, y)| x - y);
        a.iter()
            .zip(b)
            .all(|(x, y)| (x - y - offset).abs() <= 1e-9 * (1.0 + x.abs()) || (x.is_nan() && y.is_nan()))
    };
    match seen.into_iter().find(|(_, other)| same(other)) {
        Some((first, _)) => Err(crate::failure::usage_error(format!(
            "{first} and {name} hold one IMU recording (the same {} stamps, and the same vertical acceleration \
             up to a constant): give it once",
            imu.time_s.len()
        ))),
        None => Ok(()),
    }
}
