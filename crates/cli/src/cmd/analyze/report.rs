//! What `lqri analyze` reports: the table, the JSON object, the figure.

use std::path::Path;

use lqri_logs::{Analysis, SpeedTrack};
use serde::Serialize;

use crate::failure::{Classify, Failure};

#[derive(Serialize)]
struct WindowJson {
    window: u64,
    t_start_s: f64,
    r: f64,
    #[serde(skip_serializing_if = "Option::is_none")]
    aw_mps2: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    speed_mps: Option<f64>,
}

/// ISO 2631-1 §6.2.1: up to this crest factor the basic evaluation (a_w) is adequate.
const CREST_FACTOR_LIMIT: f64 = 9.0;

/// The log's comfort measure over its windows (`--measure iso2631`).
#[derive(Serialize, Clone)]
struct ComfortJson {
    weighting: &'static str,
    /// With `--vector-sum`: the factors `[k_x, k_y, k_z]` (each window's `aw_mps2` the total;
    /// the dose the vertical's).
    #[serde(skip_serializing_if = "Option::is_none")]
    aw_factors: Option<[f64; 3]>,
    /// The r.m.s. of the windows' a_w: the log's weighted r.m.s. acceleration, m/s².
    aw_mps2: f64,
    /// The largest window's a_w, m/s² (1 s windows side by side).
    aw_max_window_mps2: f64,
    windows: usize,
    /// The vibration dose value over the windows' weighted signals, m/s^1.75.
    vdv_ms175: f64,
    /// The maximum transient vibration value: the largest 1 s running r.m.s., m/s² (null
    /// without a second of contiguous windows).
    mtvv_mps2: Option<f64>,
    /// The largest |weighted acceleration|, m/s².
    peak_mps2: f64,
    /// Peak over r.m.s. (ISO 2631-1 holds its basic method adequate up to 9).
    crest_factor: f64,
    /// ISO 2631-1 Annex C's likely reaction to `aw_mps2` (two classes where its ranges
    /// overlap).
    comfort_class: Option<String>,
}

impl ComfortJson {
    fn of(a: &Analysis) -> Option<Self> {
        let aw: Vec<f64> = a.windows.iter().filter_map(|w| w.aw_mps2).collect();
        if aw.is_empty() {
            return None;
        }
        let rms = (aw.iter().map(|x| x * x).sum::<f64>() / aw.len() as f64).sqrt();
        let e = a.exposure.as_ref()?;
        Some(Self {
            weighting: if a.vector_sum_factors.is_some() {
                "vector sum: Wd on x and y, Wk on z"
            } else {
                "Wk"
            },
            aw_factors: a.vector_sum_factors,
            aw_mps2: rms,
            aw_max_window_mps2: aw.iter().copied().fold(0.0, f64::max),
            windows: aw.len(),
            vdv_ms175: e.vdv(),
            mtvv_mps2: e.mtvv_mps2(),
            peak_mps2: e.peak_mps2(),
            crest_factor: e.crest_factor(),
            comfort_class: lqri_core::comfort::classes::reaction(rms),
        })
    }
}

#[derive(Serialize)]
struct AnalysisJson {
    fs_hz: f64,
    window_samples: usize,
    windows: Vec<WindowJson>,
    rejected_samples: u64,
    discarded_windows: u64,
    samples: usize,
    timing: TimingJson,
    /// The second source of speed (`--wheels`, `--odom`), when given.
    #[serde(skip_serializing_if = "Option::is_none")]
    speed: Option<SpeedJson>,
    /// The comfort measure, with `--measure iso2631`.
    #[serde(skip_serializing_if = "Option::is_none")]
    comfort: Option<ComfortJson>,
}

/// What was read from the second source of speed.
#[derive(Serialize, Clone, Copy)]
struct SpeedJson {
    samples: usize,
    rejected: u64,
    out_of_order: u64,
}

#[derive(Serialize)]
struct TimingJson {
    out_of_order: u64,
    duplicates: u64,
    gaps: u64,
    longest_step_s: f64,
    resampled_windows: u64,
    skipped_windows: u64,
    short_windows: u64,
    surplus_samples: u64,
}

impl SpeedJson {
    fn of(track: &SpeedTrack) -> Self {
        Self { samples: track.len(), rejected: track.rejected, out_of_order: track.out_of_order }
    }
}

/// The JSON object: every window (with its mean speed if there is a second source), the
/// counts, the timing report.
pub(super) fn json(
    analysis: &Analysis,
    speeds: Option<&[Option<f64>]>,
    track: Option<&SpeedTrack>,
) -> Result<String, Failure> {
    let speed_of = |i: usize| speeds.and_then(|s| s.get(i).copied().flatten());
    let speed_counts = track.map(SpeedJson::of);
    let json = AnalysisJson {
        fs_hz: analysis.fs_hz,
        window_samples: analysis.window_samples,
        windows: analysis
            .windows
            .iter()
            .enumerate()
            .map(|(i, w)| WindowJson {
                window: w.index,
                t_start_s: w.t_start_s,
                r: w.r,
                aw_mps2: w.aw_mps2,
                speed_mps: speed_of(i),
            })
            .collect(),
        rejected_samples: analysis.rejected_samples,
        discarded_windows: analysis.discarded_windows,
        samples: analysis.samples,
        timing: TimingJson {
            out_of_order: analysis.timing.out_of_order,
            duplicates: analysis.timing.duplicates,
            gaps: analysis.timing.gaps,
            longest_step_s: analysis.timing.longest_step_s,
            resampled_windows: analysis.timing.resampled_windows,
            skipped_windows: analysis.timing.skipped_windows,
            short_windows: analysis.timing.short_windows,
            surplus_samples: analysis.timing.surplus_samples,
        },
        speed: speed_counts,
        comfort: ComfortJson::of(analysis),
    };
    Ok(format!("{}\n", serde_json::to_string(&json).data()?))
}

/// The figure: `r` per window and, with a second source, the mean speed, each at its
/// window's end (as the simulation's figures and the controller have them); `r0` dashed.
pub(super) fn plot(
    path: &Path,
    file: &Path,
    analysis: &Analysis,
    speeds: Option<&[Option<f64>]>,
    r0: Option<f64>,
) -> Result<(), Failure> {
    let window_s = analysis.window_samples as f64 / analysis.fs_hz;
    // Time from the first window's start: a log's stamps are often Unix times (1.7e9 s),
    // which no axis label can show.
    let t0 = analysis.windows.first().map_or(0.0, |w| w.t_start_s);
    let end = |w: &lqri_logs::analyze::WindowRatio| w.t_start_s - t0 + window_s;
    // With `--measure iso2631` the windows carry a_w, what the figure is then of.
    let weighted = analysis.windows.iter().any(|w| w.aw_mps2.is_some());
    let (quantity, symbol) = match (weighted, analysis.vector_sum_factors) {
        (true, Some(_)) => (lqri_plot::Quantity::AW_VECTOR_SUM, "a_w"),
        (true, None) => (lqri_plot::Quantity::AW, "a_w"),
        (false, _) => (lqri_plot::Quantity::RATIO, "r"),
    };
    let ratios: Vec<(f64, f64)> = analysis
        .windows
        .iter()
        .filter_map(|w| if weighted { w.aw_mps2.map(|a| (end(w), a)) } else { Some((end(w), w.r)) })
        .collect();
    let speed_points: Option<Vec<(f64, f64)>> =
        speeds.map(|s| analysis.windows.iter().zip(s).filter_map(|(w, v)| v.map(|v| (end(w), v))).collect());
    let name =
        file.file_name().map_or_else(|| file.display().to_string(), |n| n.to_string_lossy().into_owned());
    let title = format!(
        "{name}: {symbol} of {} windows of {window_s:.3} s at {:.1} Hz, from t = {t0:.3} s",
        analysis.windows.len(),
        analysis.fs_hz
    );
    lqri_plot::write_log_figure(path, &title, (quantity, &ratios), speed_points.as_deref(), r0).data()
}

/// The table, with the speed source's counts when it had irregular rows.
pub(super) fn table(
    file: &Path,
    analysis: &Analysis,
    speeds: Option<&[Option<f64>]>,
    track: Option<&SpeedTrack>,
) -> String {
    let mut out = String::new();
    print_table(&mut out, file, analysis, speeds);
    if let Some(c) = track.map(SpeedJson::of).filter(|c| c.rejected > 0 || c.out_of_order > 0) {
        outln!(
            out,
            "speed: {} samples used; {} rejected (non-finite); {} out of order (sorted)",
            c.samples,
            c.rejected,
            c.out_of_order
        );
    }
    out
}

/// The windows' summary line, or why there is none.
fn print_summary(out: &mut String, a: &Analysis) {
    match a.summary() {
        Some((median, min, max)) => {
            outln!(out, "{} windows: median r {median:.6}, min {min:.6}, max {max:.6}", a.windows.len())
        }
        None => outln!(out, "{}", no_window(a)),
    }
}

/// Why a log gave no window with a measure.
fn no_window(a: &Analysis) -> String {
    if a.discarded_windows > 0 {
        format!(
            "no window kept: all {} complete windows were discarded (a non-finite or overflowing value in each)",
            a.discarded_windows
        )
    } else if a.timing.skipped_windows + a.timing.short_windows > 0 {
        format!(
            "no window with a ratio: {} skipped for gaps, {} for missing over a tenth of their samples",
            a.timing.skipped_windows, a.timing.short_windows
        )
    } else {
        format!("no complete window: {} samples, {} needed", a.samples, a.window_samples)
    }
}

fn print_table(out: &mut String, file: &Path, a: &Analysis, speeds: Option<&[Option<f64>]>) {
    outln!(
        out,
        "{}: {} samples at {:.6} Hz, windows of {} samples",
        file.display(),
        a.samples,
        a.fs_hz,
        a.window_samples
    );
    let comfort = ComfortJson::of(a);
    outln!(
        out,
        "{:>7} {:>12} {:>12}{}{}",
        "window",
        "t_start_s",
        "r",
        if comfort.is_some() { "      aw_mps2" } else { "" },
        if speeds.is_some() { "    speed_mps" } else { "" }
    );
    for (i, w) in a.windows.iter().enumerate() {
        let speed = match speeds.map(|s| s.get(i).copied().flatten()) {
            Some(Some(v)) => format!(" {:>12}", lqri_core::error::fixed(v, 3)),
            Some(None) => format!(" {:>12}", "—"),
            None => String::new(),
        };
        let t = lqri_core::error::fixed(w.t_start_s, 3);
        let aw = w.aw_mps2.map_or(String::new(), |v| format!(" {v:>12.4}"));
        outln!(out, "{:>7} {t:>12} {:>12.6}{aw}{speed}", w.index, w.r);
    }
    if let Some(c) = comfort {
        print_comfort(out, &c);
    }
    print_summary(out, a);
    if a.rejected_samples > 0 || a.discarded_windows > 0 {
        outln!(
            out,
            "{} samples rejected (non-finite, or stamped where no time grid can be laid); {} windows discarded",
            a.rejected_samples,
            a.discarded_windows
        );
    }
    let t = &a.timing;
    let irregular = t.out_of_order + t.duplicates + t.gaps + t.resampled_windows + t.short_windows;
    if irregular + t.surplus_samples > 0 {
        outln!(
            out,
            "stamps: {} out of order (sorted), {} duplicated (dropped), {} gaps over {} s \
             (longest step {:.3} s), {} surplus (dropped); {} windows with lost samples bridged, \
             {} skipped for gaps, {} for missing over {} % of their samples",
            t.out_of_order,
            t.duplicates,
            t.gaps,
            lqri_core::error::short(lqri_core::grid::longest_gap_s(
                a.fs_hz,
                a.window_samples as f64 / a.fs_hz
            )),
            t.longest_step_s,
            t.surplus_samples,
            t.resampled_windows,
            t.skipped_windows,
            t.short_windows,
            lqri_core::grid::MISSING_SHARE * 100.0,
        );
    }
}

/// The comfort measure's lines (`--measure iso2631`).
fn print_comfort(out: &mut String, c: &ComfortJson) {
    outln!(
        out,
        "a_w ({}, ISO 2631-1), m/s²: {:.4} over {} windows (their r.m.s.), largest window {:.4}; Annex C: {}",
        c.weighting,
        c.aw_mps2,
        c.windows,
        c.aw_max_window_mps2,
        c.comfort_class.as_deref().unwrap_or("—")
    );
    let mtvv = c.mtvv_mps2.map_or("—".to_owned(), |m| format!("{m:.4} m/s²"));
    // A log with no vibration has no crest factor (peak over an r.m.s. of rounding errors).
    let crest = if c.crest_factor.is_finite() {
        format!("{:.2}", c.crest_factor)
    } else {
        "— (no vibration)".to_owned()
    };
    outln!(
        out,
        "VDV {:.4} m/s^1.75, MTVV {mtvv}, peak {:.4} m/s², crest factor {crest}",
        c.vdv_ms175,
        c.peak_mps2
    );
    if c.crest_factor > CREST_FACTOR_LIMIT {
        outln!(
            out,
            "crest factor above {CREST_FACTOR_LIMIT}: ISO 2631-1 (6.2.1) holds a_w alone inadequate for such shocks; \
             VDV and MTVV say more"
        );
    }
}
