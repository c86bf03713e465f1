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
    // A label is a row of a table and a key of the JSON: a newline in it would break the row.
    if let Some(label) = labels.iter().find(|l| l.chars().any(char::is_control)) {
        return Err(usage_error(format!(
            "--label {label:?}: a label is shown in tables, so it cannot hold a control character (a newline, a tab)"
        )));
    }
    Ok(())
}

/// What tells one IMU recording from another, kept small: a log's stamps (their count and a hash
/// of their bits, NaN included) and the shape of its vertical acceleration (256 samples spread
/// over it, less its first finite value, so a copy with gravity taken off has the same shape).
/// Two simulated runs share their stamps, not their vibration.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Recording {
    stamps: usize,
    stamps_hash: u64,
    shape: Vec<f64>,
}

impl Recording {
    /// The recording `imu` is (its vertical the last signal).
    pub(crate) fn of(imu: &lqri_logs::CsvColumns) -> Self {
        use std::hash::{Hash, Hasher};
        let mut h = std::collections::hash_map::DefaultHasher::new();
        imu.time_s.iter().for_each(|t| t.to_bits().hash(&mut h));
        let z = imu.signals.last().map_or(&[][..], Vec::as_slice);
        let first = z.iter().copied().find(|v| v.is_finite()).unwrap_or(0.0);
        let step = (z.len() / 256).max(1);
        let shape = z.iter().step_by(step).take(256).map(|v| v - first).collect();
        Self { stamps: imu.time_s.len(), stamps_hash: h.finish(), shape }
    }

    fn same(&self, other: &Self) -> bool {
        let close = |a: f64, b: f64| (a - b).abs() <= 1e-9 * (1.0 + a.abs()) || (a.is_nan() && b.is_nan());
        self.stamps == other.stamps
            && self.stamps_hash == other.stamps_hash
            && self.shape.len() == other.shape.len()
            && self.shape.iter().zip(&other.shape).all(|(&a, &b)| close(a, b))
    }
}

/// Refuses a log that is another's recording under a second name (a copy with gravity taken
/// off, a bag beside a copy of its MCAP): its windows would count twice.
pub(crate) fn once_per_recording<'a>(
    seen: impl IntoIterator<Item = &'a (String, Recording)>,
    name: &str,
    this: &Recording,
) -> Result<(), Failure> {
    match seen.into_iter().find(|(_, other)| other.same(this)) {
        Some((first, _)) => Err(crate::failure::usage_error(format!(
            "{first} and {name} hold one IMU recording (the same {} stamps, and the same vertical acceleration \
             up to a constant): give it once",
            this.stamps
        ))),
        None => Ok(()),
    }
}
