//! `lqri tune --measure iso2631`: the same tuning on each window's `a_w` (ISO 2631-1, m/s²)
//! instead of `r`, with the set point given in m/s² (or as an Annex C class) or taken at a
//! target speed.

use lqri_core::Measure;
use lqri_fit::tune::{LogWindows, Target, Tuning, tune};

use super::TuneArgs;
use crate::failure::{Classify, Failure, usage_error};

/// What the tuning fits and where its set point comes from.
#[derive(Debug, Clone, Copy)]
pub(super) struct TuneMeasure {
    /// `r` or `a_w`.
    pub measure: Measure,
    /// `--target-aw-mps2`, m/s².
    pub aw_mps2: Option<f64>,
    /// `--vector-sum`: its factors `[k_x, k_y, k_z]`.
    pub factors: Option<[f64; 3]>,
}

/// `--measure` and `--target-aw-mps2` with `--target-speed-mps` and `--r0`, checked together.
pub(super) fn resolve(args: &TuneArgs) -> Result<TuneMeasure, Failure> {
    let measure = crate::cmd::benchmark::measure_named(args.measure.as_deref())?;
    let aw_mps2 = args.target_aw_mps2.as_deref().map(crate::cmd::benchmark::aw_set_point).transpose()?;
    let factors = crate::cmd::analyze::vector_sum_for(args.vector_sum.as_deref(), measure)?;
    match measure {
        Measure::Ratio if aw_mps2.is_some() => {
            Err(usage_error("--target-aw-mps2 is the set point of --measure iso2631"))
        }
        Measure::Ratio if args.target_speed_mps.is_none() => {
            Err(usage_error("tune needs --target-speed-mps (with --measure iso2631, or --target-aw-mps2)"))
        }
        Measure::Iso2631 if args.r0.is_some() => {
            Err(usage_error("--r0 is a set point of r; with --measure iso2631 give --target-aw-mps2"))
        }
        Measure::Iso2631 if aw_mps2.is_none() && args.target_speed_mps.is_none() => Err(usage_error(
            "tune --measure iso2631 needs --target-aw-mps2 A (or a class name), or --target-speed-mps",
        )),
        _ => Ok(TuneMeasure { measure, aw_mps2, factors }),
    }
}

/// The tuning, and the target speed `V0`: the one given, or with only a set point `a_w`,
/// the speed at which the target group's ground gives it (its comfort speed).
pub(super) fn tune_for(
    windows: &[LogWindows],
    args: &TuneArgs,
    m: TuneMeasure,
    top_mps: f64,
) -> Result<(Tuning, f64), Failure> {
    let r0 = m.aw_mps2.or(args.r0);
    let group = args.target_group.as_deref();
    if let Some(v) = args.target_speed_mps {
        return Ok((tune(windows, &Target { speed_mps: v, r0, group, measure: m.measure }).data()?, v));
    }
    // Any speed finds the groups' comfort speeds; then the target group's is the target.
    let first = tune(windows, &Target { speed_mps: top_mps, r0, group, measure: m.measure }).data()?;
    let comfort = first.target().and_then(|g| g.oracle_speed_mps).unwrap_or(top_mps);
    let v = comfort.clamp(lqri_core::regulator::MIN_FLOOR_MPS, top_mps);
    Ok((tune(windows, &Target { speed_mps: v, r0, group, measure: m.measure }).data()?, v))
}
