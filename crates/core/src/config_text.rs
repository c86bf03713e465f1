//! The commented TOML form of [`ControllerConfig`]: one entry per field, its table, its
//! comment and how its value is written, so that no field is left out or written twice (a
//! test holds the entries to the fields the configuration serialises).

use crate::config::{Axis, ControllerConfig};
use crate::ratio::{RatioScaling, WindowFunction};

/// One field of the template.
pub(crate) struct Field {
    /// Its table (`""` for the top level).
    pub(crate) table: &'static str,
    /// Its key.
    pub(crate) key: &'static str,
    /// What it means, its unit and range, one `#` line per line.
    comment: &'static str,
    /// Whether its value is a quoted string.
    quoted: bool,
    /// Its value in TOML.
    value: fn(&ControllerConfig) -> String,
}

/// The comment above the whole file.
const HEADER: &str = "LQR-I controller configuration. The paper's values (SPEC §8), and what a robot needs\nbeyond them: a floor and anti-windup on the regulator, a lookahead, rate limits on the\ncommand (`ControllerConfig::paper()` turns those off, as the paper's experiments run).";

/// Every field, in the file's order.
pub(crate) const FIELDS: &[Field] = &[
    Field {
        table: "",
        key: "mode",
        comment: "\"closed-loop\": V_max from the vibration regulator (eq. 6).\n\"open-loop\": V_max fixed at regulator.v0_mps (the paper's baseline).",
        quoted: true,
        value: |c| c.mode.as_str().to_owned(),
    },
    Field {
        table: "vehicle",
        key: "track_width_m",
        comment: "Track width w, m: the paper's Jackal 0.4; a J100 on Clearpath's ROS 2 stack turns \
                  with wheel_separation × multiplier = 0.5634 (docs/ROS2.md), the node's default.",
        quoted: false,
        value: |c| float(c.vehicle.track_width_m),
    },
    Field {
        table: "lqr",
        key: "q",
        comment: "State weight Q (rows/columns x, y, theta), symmetric positive semi-definite (eq. 4).",
        quoted: false,
        value: |c| matrix(&c.lqr.q),
    },
    Field {
        table: "lqr",
        key: "r",
        comment: "Input weight R (rows/columns v_L, v_R), symmetric positive definite (eq. 4).",
        quoted: false,
        value: |c| matrix(&c.lqr.r),
    },
    Field {
        table: "lqr",
        key: "horizon",
        comment: "Riccati steps of the finite-horizon LQR (the paper: 50).",
        quoted: false,
        value: |c| c.lqr.horizon.to_string(),
    },
    Field {
        table: "lqr",
        key: "dt_s",
        comment: "Discretisation period, s: the controller's tick period (100 Hz).",
        quoted: false,
        value: |c| float(c.lqr.dt_s),
    },
    Field {
        table: "lqr",
        key: "relinearize_period_s",
        comment: "Relinearise about the current heading every this many seconds; 0 = every tick.",
        quoted: false,
        value: |c| float(c.lqr.relinearize_period_s),
    },
    Field {
        table: "tracking",
        key: "waypoints",
        comment: "Waypoints [x_m, y_m] in the odometry frame, visited in order. None by default: the\nrobot holds still until a goal comes (lqri node: lqri/goal or --goal).",
        quoted: false,
        value: |c| waypoints(c),
    },
    Field {
        table: "tracking",
        key: "reach_tolerance_m",
        comment: "The last waypoint within this distance, m, is reached (with no lookahead, any waypoint).",
        quoted: false,
        value: |c| float(c.tracking.reach_tolerance_m),
    },
    Field {
        table: "tracking",
        key: "lookahead_m",
        comment: "Lookahead, m, in [0, 10]: aim at the point this far along the path ahead of the robot, and\npass intermediate waypoints within it, at speed. 0: aim at each waypoint (the paper).",
        quoted: false,
        value: |c| float(c.tracking.lookahead_m),
    },
    Field {
        table: "ratio",
        key: "fs_hz",
        comment: "IMU sampling rate f_s, Hz.",
        quoted: false,
        value: |c| float(c.ratio.fs_hz),
    },
    Field {
        table: "ratio",
        key: "window_s",
        comment: "Window duration, s; fs_hz * window_s must be a whole number of samples.",
        quoted: false,
        value: |c| float(c.ratio.window_s),
    },
    Field {
        table: "ratio",
        key: "f_threshold_hz",
        comment: "Threshold frequency f_th, Hz, below fs_hz / 2.",
        quoted: false,
        value: |c| float(c.ratio.f_threshold_hz),
    },
    Field {
        table: "ratio",
        key: "remove_mean",
        comment: "Subtract each window's mean first (removes gravity's DC; the paper keeps it).",
        quoted: false,
        value: |c| c.ratio.remove_mean.to_string(),
    },
    Field {
        table: "ratio",
        key: "window",
        comment: "\"rectangular\" (the paper) or \"hann\".",
        quoted: true,
        value: |c| window(c),
    },
    Field {
        table: "ratio",
        key: "scaling",
        comment: "\"fraction\" (power share at or above f_th, in [0, 1]) or \"literal-eq5\"\n(that share times f_s / (2(N - 1)), as eq. 5 is printed).",
        quoted: true,
        value: |c| scaling(c),
    },
    Field {
        table: "ratio",
        key: "measure",
        comment: "The measure the regulator reads of each window: \"ratio\" (the paper's r, dimensionless) or\n\"iso2631\" (ISO 2631-1's a_w, m/s^2: Wk-weighted r.m.s. of the one vertical signal, the\nwindow less its mean, untapered). regulator.r0 is in its unit.",
        quoted: true,
        value: |c| c.ratio.measure.as_str().to_owned(),
    },
    Field {
        table: "ratio",
        key: "aw_axes",
        comment: "The axes a_w is taken over: \"vertical\" (Wk on z alone) or \"vector-sum\" (ISO 2631-1 §6.5:\nthe root sum of squares of k_x·a_wx, k_y·a_wy with Wd and k_z·a_wz with Wk; imu.signals must\nlist x, y and z). The same weightings serve a seated and a lying person (Table 1).",
        quoted: true,
        value: |c| c.ratio.aw_axes.as_str().to_owned(),
    },
    Field {
        table: "ratio",
        key: "aw_factors",
        comment: "The vector sum's multiplying factors [k_x, k_y, k_z], each from 0.1 to 2: [1, 1, 1] for comfort\n(§8.2.3; also what this project takes for a person lying down), [1.4, 1.4, 1] for health,\nseated (§7.2.3).",
        quoted: false,
        value: |c| {
            format!("[{}]", c.ratio.aw_factors.iter().map(|k| float(*k)).collect::<Vec<_>>().join(", "))
        },
    },
    Field {
        table: "imu",
        key: "signals",
        comment: "Acceleration axes of the ratio and their spectrum weights (beta > 0, summing to 1), one\nsignal per axis at most.",
        quoted: false,
        value: |c| signals(c),
    },
    Field {
        table: "imu",
        key: "gravity",
        comment: "\"included\" (raw accelerometer, about +9.8 m/s^2 on z at rest: REP 145) or \"removed\" (the\ndriver subtracts gravity; it is added back on z). A window whose mean vertical\nacceleration contradicts it stops the robot (\"stopped: imu-gravity\").",
        quoted: true,
        value: |c| c.imu.gravity.as_str().to_owned(),
    },
    Field {
        table: "imu",
        key: "range_mps2",
        comment: "The accelerometer's range, m/s^2, in (0, 10000] (default ±16 g): a reading beyond it on any\naxis is rejected and its window dropped; one at it is clipped, and its window taken as\nrougher than r0 at once.",
        quoted: false,
        value: |c| float(c.imu.range_mps2),
    },
    Field {
        table: "regulator",
        key: "law",
        comment: "\"scale-free\": ln V_max integrates (gain/slope)·ln(r0/r), the same gain for any robot,\nIMU and ground (docs/REGULATOR.md). \"paper\": eq. 6, V_max = V0 + I with I integrating\nki·(r0 − r)·Δt_win.",
        quoted: true,
        value: |c| c.regulator.law.as_str().to_owned(),
    },
    Field {
        table: "regulator",
        key: "v0_mps",
        comment: "Nominal speed V0, m/s.",
        quoted: false,
        value: |c| float(c.regulator.v0_mps),
    },
    Field {
        table: "regulator",
        key: "v_lim_mps",
        comment: "Speed limit V_lim, m/s, at least v0_mps.",
        quoted: false,
        value: |c| float(c.regulator.v_lim_mps),
    },
    Field {
        table: "regulator",
        key: "r0",
        comment: "Set point r0 of the window measure, in its unit: the ratio r in (0, 1), or a_w in\n[0.01, 10] m/s^2 with ratio.measure = \"iso2631\".",
        quoted: false,
        value: |c| float(c.regulator.r0),
    },
    Field {
        table: "regulator",
        key: "ki",
        comment: "Integral gain K_i of the paper's law, m/s per unit ratio per s (4 on one surface, 2 on\nrough or mixed terrain).",
        quoted: false,
        value: |c| float(c.regulator.ki),
    },
    Field {
        table: "regulator",
        key: "gain",
        comment: "Gain g of the scale-free law, dimensionless, in (0, 2): where r grows as v^s', each window\nmultiplies the speed error by 1 − g·s'/slope (at most 1: no overshoot).",
        quoted: false,
        value: |c| float(c.regulator.gain),
    },
    Field {
        table: "regulator",
        key: "slope",
        comment: "Slope d ln r / d ln v the scale-free law assumes, in [0.1, 20] (lqri tune fits it).",
        quoted: false,
        value: |c| float(c.regulator.slope),
    },
    Field {
        table: "regulator",
        key: "v_min_mps",
        comment: "Floor V_min of the limit, m/s, in [0, v0_mps] (the paper: 0; the scale-free law: at least 0.01).",
        quoted: false,
        value: |c| float(c.regulator.v_min_mps),
    },
    Field {
        table: "regulator",
        key: "windup_headroom_mps",
        comment: "Anti-windup headroom, m/s: after a window in which the robot's peak speed stayed more than\nhalf of it below V_max, the limit may not rise above that speed plus this, and comes down\nto it. inf: off (the paper, whose limit winds up near the waypoint).",
        quoted: false,
        value: |c| float(c.regulator.windup_headroom_mps),
    },
    Field {
        table: "watchdog",
        key: "pose_timeout_s",
        comment: "Stop when the last good pose is older than this, s.",
        quoted: false,
        value: |c| float(c.watchdog.pose_timeout_s),
    },
    Field {
        table: "watchdog",
        key: "imu_timeout_s",
        comment: "Stop when the last good IMU sample is older than this, s (closed loop).",
        quoted: false,
        value: |c| float(c.watchdog.imu_timeout_s),
    },
    Field {
        table: "command",
        key: "max_accel_mps2",
        comment: "Largest change of the forward speed command and of the limit it is held to, m/s^2,\nat least 0.1 (inf: none, the paper). A stop is never slowed.",
        quoted: false,
        value: |c| float(c.command.max_accel_mps2),
    },
    Field {
        table: "command",
        key: "max_yaw_accel_radps2",
        comment: "Largest change of the yaw-rate command, rad/s^2, at least 0.1 (inf: none).",
        quoted: false,
        value: |c| float(c.command.max_yaw_accel_radps2),
    },
];

/// A float in its shortest exact form, always with a point or an exponent (`4.0`, `inf`).
fn float(v: f64) -> String {
    format!("{v:?}")
}

fn matrix<const R: usize, const C: usize>(m: &[[f64; C]; R]) -> String {
    let rows: Vec<String> = m
        .iter()
        .map(|row| format!("[{}]", row.iter().map(|v| format!("{v:?}")).collect::<Vec<_>>().join(", ")))
        .collect();
    format!("[{}]", rows.join(", "))
}

fn waypoints(c: &ControllerConfig) -> String {
    let points: Vec<String> =
        c.tracking.waypoints.iter().map(|w| format!("[{:?}, {:?}]", w[0], w[1])).collect();
    format!("[{}]", points.join(", "))
}

fn window(c: &ControllerConfig) -> String {
    match c.ratio.window {
        WindowFunction::Rectangular => "rectangular",
        WindowFunction::Hann => "hann",
    }
    .to_owned()
}

fn scaling(c: &ControllerConfig) -> String {
    match c.ratio.scaling {
        RatioScaling::Fraction => "fraction",
        RatioScaling::LiteralEq5 => "literal-eq5",
    }
    .to_owned()
}

fn signals(c: &ControllerConfig) -> String {
    let each: Vec<String> = c
        .imu
        .signals
        .iter()
        .map(|sig| {
            let axis = match sig.axis {
                Axis::X => "x",
                Axis::Y => "y",
                Axis::Z => "z",
            };
            format!("{{ axis = \"{axis}\", weight = {:?} }}", sig.weight)
        })
        .collect();
    format!("[{}]", each.join(", "))
}

/// `c` as commented TOML.
/// Each field's dotted name (`regulator.r0`) and what it means, its unit and range: the
/// comments of the commented file, for tools that describe a field (ROS 2 parameters).
pub(crate) fn field_docs() -> impl Iterator<Item = (String, &'static str)> {
    FIELDS.iter().map(|f| {
        let name = if f.table.is_empty() { f.key.to_owned() } else { format!("{}.{}", f.table, f.key) };
        (name, f.comment)
    })
}

pub(crate) fn commented_toml(c: &ControllerConfig) -> String {
    let comment = |text: &str| text.lines().map(|l| format!("# {l}\n")).collect::<String>();
    let mut s = comment(HEADER);
    let mut table = "";
    for f in FIELDS {
        if f.table != table {
            table = f.table;
            s.push_str(&format!("\n[{table}]\n"));
        } else if table.is_empty() {
            s.push('\n');
        }
        s.push_str(&comment(f.comment));
        let value = (f.value)(c);
        if f.quoted {
            s.push_str(&format!("{} = \"{value}\"\n", f.key));
        } else {
            s.push_str(&format!("{} = {value}\n", f.key));
        }
    }
    s
}

#[cfg(test)]
mod tests {
    use std::collections::BTreeSet;

    use super::*;

    #[test]
    fn every_field_is_in_the_template_once() {
        // The fields serde writes, table by table, against the template's entries: a field
        // added to the configuration and not documented here (or the reverse) fails.
        let value = toml::Value::try_from(ControllerConfig::default()).unwrap();
        let mut serialised = BTreeSet::new();
        for (key, v) in value.as_table().unwrap() {
            match v.as_table() {
                Some(t) => serialised.extend(t.keys().map(|k| (key.clone(), k.clone()))),
                None => {
                    serialised.insert((String::new(), key.clone()));
                }
            }
        }
        let documented: Vec<(String, String)> =
            FIELDS.iter().map(|f| (f.table.to_owned(), f.key.to_owned())).collect();
        let unique: BTreeSet<(String, String)> = documented.iter().cloned().collect();
        assert_eq!(unique.len(), documented.len(), "a field documented twice");
        assert_eq!(unique, serialised);
        assert!(FIELDS.iter().all(|f| !f.comment.trim().is_empty()));
    }
}
