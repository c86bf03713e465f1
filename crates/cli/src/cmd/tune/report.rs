//! What `lqri tune` tells: the table on stdout, and the warnings on stderr.

use std::fmt::Write as _;

use lqri_core::ControllerConfig;
use lqri_core::error::fixed;
use lqri_fit::tune::Tuning;

use super::TuneArgs;

/// The warnings about the tuning, on stderr (they hold with `--json` too): a target beyond the
/// target group's speeds, a target group of few windows, logs each their own group, groups
/// that disagree on `r0`, a slope fitted over a narrow span of speeds.
pub(super) fn warnings(args: &TuneArgs, t: &Tuning, (target_mps, given): (f64, bool)) {
    let Some(target) = t.target() else { return };
    let say = |text: String| crate::failure::note(&text);
    let (lo, hi) = target.fit.speed_range_mps;
    // Within a steady window's own spread (0.05 m/s) of the logs' speeds is not beyond them.
    let spread = lqri_fit::observe::MAX_SPEED_SPREAD_MPS;
    if !given && !(lo - spread..=hi + spread).contains(&target_mps) {
        say(format!(
            "warning: the target {} m/s is outside the speeds of group {} ({}–{} m/s): r0 is extrapolated",
            target_mps,
            target.label,
            fixed(lo, 2),
            fixed(hi, 2)
        ));
    }
    if given && args.target_speed_mps.is_none() {
        comfort_speed_warnings(t, target_mps);
    }
    let few = lqri_replay::ground::MIN_SPEED_WINDOWS;
    if target.windows < few {
        // A log of 8 s behind a set point said nothing of it (a probe's, cut from a real one).
        say(format!(
            "warning: group {}'s fit rests on only {} straight, steady window{}, fewer than {}: is a log short, or cut?",
            target.label,
            target.windows,
            if target.windows == 1 { "" } else { "s" },
            few
        ));
    }
    if args.label.is_empty() && t.groups.len() > 1 {
        // A forgotten --label changed r0 by 55 % in a trial: the fit's levels are per group.
        say(format!(
            "note: without --label each log is its own group ({} groups, each with its own level); give a label per log to pool the logs of one ground",
            t.groups.len()
        ));
    }
    let disagreeing = t.disagreeing();
    if !given && !disagreeing.is_empty() {
        let others: Vec<String> =
            disagreeing.iter().map(|(g, f)| format!("{} ×{}", g.label, fixed(*f, 2))).collect();
        say(format!(
            "warning: the groups disagree on r at {} m/s beyond their scatter ({} of {}'s): r0 is {}'s{}",
            target_mps,
            others.join(", "),
            target.label,
            target.label,
            chosen_how(args)
        ));
    }
    if let Some(narrow) = t.narrow_slope() {
        say(format!(
            "warning: the slope {}{} is fitted over speeds within ×{} (under ×{}): it is uncertain; add logs over a wider span of speeds, or set regulator.slope in the configuration",
            fixed(narrow.slope, 2),
            plus_minus(narrow.std_error),
            fixed(narrow.span, 2),
            lqri_fit::tune::NARROW_SPAN
        ));
    }
}

/// With `V0` taken where the set point is met (the comfort speed), what became of it: a speed
/// beyond the logs' (the power law extrapolated: `a_w = 10` m/s² on 0.23–0.79 m/s of asphalt
/// put 58.5 m/s), held to the robot's top speed or the floor's, the floor lowered to it.
fn comfort_speed_warnings(t: &Tuning, v0_mps: f64) {
    let Some(target) = t.target() else { return };
    let Some(speed) = target.oracle_speed_mps else { return };
    let (lo, hi) = target.fit.speed_range_mps;
    let spread = lqri_fit::observe::MAX_SPEED_SPREAD_MPS;
    let say = |text: String| crate::failure::note(&text);
    if !(lo - spread..=hi + spread).contains(&speed) {
        say(format!(
            "warning: group {}'s ground meets the set point at {} m/s, outside its logs' speeds ({}–{} m/s): the fitted power law is extrapolated",
            target.label,
            fixed(speed, 3),
            fixed(lo, 2),
            fixed(hi, 2)
        ));
    }
    if (speed - v0_mps).abs() > 1e-9 {
        say(format!(
            "warning: V0 = {} m/s, held within the robot's speeds (the set point's speed is {} m/s)",
            fixed(v0_mps, 3),
            fixed(speed, 3)
        ));
    }
    let floor = lqri_core::regulator::RegulatorConfig::default().v_min_mps;
    if v0_mps < floor {
        say(format!(
            "warning: regulator.v_min_mps is lowered from {} to V0 = {} m/s, so that the limit can stay at the set point's speed",
            fixed(floor, 3),
            fixed(v0_mps, 3)
        ));
    }
}

/// " ± e", or nothing for an error not known (no degree of freedom left).
fn plus_minus(std_error: f64) -> String {
    if std_error.is_finite() { format!(" ± {}", fixed(std_error, 3)) } else { String::new() }
}

/// How the target group was chosen, for the output.
fn chosen_how(args: &TuneArgs) -> &'static str {
    if args.target_group.is_some() {
        " (--target-group)"
    } else {
        " (the first group; --target-group chooses)"
    }
}

/// The table `lqri tune` prints.
pub(super) fn table(
    args: &TuneArgs,
    t: &Tuning,
    c: &ControllerConfig,
    (target_mps, given): (f64, bool),
) -> String {
    let mut out = String::new();
    let whence = match given {
        true => "given".to_owned(),
        false => {
            let how = if t.groups.len() > 1 { chosen_how(args) } else { "" };
            let label = t.target().map_or("", |g| g.label.as_str());
            format!("group {label}'s {} at {} m/s{how}", symbol(args), (target_mps * 1000.0).round() / 1000.0)
        }
    };
    let slope = slope_text(args, t, c.regulator.slope);
    let _ = writeln!(
        out,
        "r0 = {}: {whence}\nslope {slope}; sampling {} Hz, gravity {}\n",
        fixed(t.r0, 6),
        fixed(t.fs_hz, 1),
        c.imu.gravity.as_str()
    );
    let _ = writeln!(
        out,
        "{:<24} {:>8} {:>9} {:>12} {:>12} {:>9} {:>14} {:>12}",
        "group",
        "windows",
        "left out",
        format!("{} at 1 m/s", symbol(args)),
        format!("{} at {}", symbol(args), (target_mps * 1000.0).round() / 1000.0),
        "scatter",
        "speeds m/s",
        "oracle m/s"
    );
    for g in &t.groups {
        let (lo, hi) = g.fit.speed_range_mps;
        let _ = writeln!(
            out,
            "{:<24} {:>8} {:>9} {:>12} {:>12} {:>8}× {:>14} {:>12}",
            g.label,
            g.windows,
            g.left_out.total(),
            fixed(g.fit.ln_c.exp(), 6),
            fixed(g.r_at_target, 6),
            fixed(g.fit.scatter_ln.exp(), 2),
            format!("{}–{}", fixed(lo, 2), fixed(hi, 2)),
            g.oracle_speed_mps.map_or("—".to_owned(), |v| fixed(v, 3))
        );
    }
    for g in t.groups.iter().filter(|g| g.left_out.total() > 0) {
        let _ = writeln!(out, "left out of {}: {}", g.label, g.left_out.describe());
    }
    for g in t.groups.iter().filter(|g| g.set_aside_samples > 0) {
        let _ = writeln!(
            out,
            "{}: {} speed samples set aside, each more than {} m/s from its steady window's median",
            g.label,
            g.set_aside_samples,
            lqri_fit::observe::MAX_SPEED_SPREAD_MPS / 2.0
        );
    }
    out += &notes(args, c);
    out
}

/// The table's footnotes: what its words and columns mean.
fn notes(args: &TuneArgs, c: &ControllerConfig) -> String {
    let mut out = String::new();
    out += "\nwindows: straight, steady driving; left out: turning (a skid-steer robot turning scrubs its\n\
            tyres, a vibration of its own), changing speed, standing still, without a speed, without\n\
            vibration (r = 0) or lost to the log's gaps.\n\
            scatter: a window's r is within ×/÷ this of the fit about two times in three; the slope's\n\
            ± is its standard error, a lower bound (windows in a row share their ground).\n\
            r at V: the fitted r at the target speed, the r0 that group would give.\n\
            oracle: the speed at which the fitted r is r0 on that group's ground.\n";
    if symbol(args) == "a_w" && c.ratio.aw_axes == lqri_core::comfort::AwAxes::VectorSum {
        let [kx, ky, kz] = c.ratio.aw_factors;
        out += &format!(
            "a_w: ISO 2631-1's vector sum of each 1 s window, m/s², in place of r throughout: x and y\n\
             Wd-weighted, z Wk-weighted, factors {kx}, {ky}, {kz}.\n"
        );
    } else if symbol(args) == "a_w" {
        out += "a_w: ISO 2631-1's Wk-weighted r.m.s. of each 1 s window, m/s², in place of r throughout.\n";
    }
    out
}

/// Where the slope came from, as the table's second line says it.
fn slope_text(args: &TuneArgs, t: &Tuning, slope: f64) -> String {
    match (t.slope_fit, t.not_rising_slope) {
        (Some(fit), _) => format!(
            "{}{}, fitted to the groups that span speeds, over ×{}",
            fixed(slope, 3),
            plus_minus(fit.std_error),
            fixed(fit.span, 2)
        ),
        (None, Some(fitted)) => format!(
            "{}, the default: the slope fitted to the groups that span speeds is {}, not above 0 \
             ({} does not grow with speed in these logs)",
            fixed(slope, 3),
            fixed(fitted, 3),
            symbol(args)
        ),
        (None, None) => format!("{}, the default: no group spans speeds", fixed(slope, 3)),
    }
}

/// The measure fitted, as the table names it: `r` or `a_w`.
fn symbol(args: &TuneArgs) -> &'static str {
    match args.measure.as_deref() {
        Some("iso2631") => "a_w",
        _ => "r",
    }
}
