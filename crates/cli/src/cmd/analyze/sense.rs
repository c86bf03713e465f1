//! What `--measure iso2631` needs of a log's IMU, checked as `tune` and `replay` check it. An
//! `a_w` is in m/s², so a vertical in g, one that never changes, or the axes out of order would
//! each read as a comfortable ride: a judgement the log cannot support.

use super::{AnalyzeArgs, MeasureArg};
use crate::failure::{EXIT_DATA, Failure};

/// Refuses a log whose IMU cannot give an `a_w`, naming the column and its mean.
pub(super) fn check_imu(args: &AnalyzeArgs, columns: &lqri_logs::CsvColumns) -> Result<(), Failure> {
    if args.measure != MeasureArg::Iso2631 {
        return Ok(());
    }
    let refuse = |why: String| Failure {
        code: EXIT_DATA,
        error: anyhow::anyhow!(
            "{}: {why} (--measure iso2631 needs accelerations in m/s²)",
            args.file().display()
        ),
    };
    if args.vector_sum.is_some() {
        lqri_fit::imu_check::vector_sum_axes(columns).map_err(refuse)?;
    }
    let (Some(z), Some(name)) = (columns.signals.last(), columns.signal_names.last()) else {
        return Ok(());
    };
    let kept = lqri_fit::imu_check::in_range(z);
    if let (Some(first), true) = (kept.first(), kept.len() > 1)
        && kept.iter().all(|v| v == first)
    {
        return Err(refuse(format!(
            "`{name}` is {} in every sample: a sensor that is stuck, or not published, reads as no vibration",
            lqri_core::error::measured(*first, 3)
        )));
    }
    // The node's own reading of the vertical: about +g (gravity in) or about 0 (removed).
    let mut vertical = vec![z.clone()];
    lqri_fit::imu_check::as_the_node_reads(&mut vertical)
        .map(|_| ())
        .map_err(|why| refuse(format!("`{name}`: {why}")))
}
