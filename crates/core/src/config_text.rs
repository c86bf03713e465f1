//! The commented TOML form of [`ControllerConfig`].

use std::fmt::Write;

use crate::config::{Axis, ControllerConfig};
use crate::ratio::{RatioScaling, WindowFunction};

fn matrix<const R: usize, const C: usize>(m: &[[f64; C]; R]) -> String {
    let rows: Vec<String> = m
        .iter()
        .map(|row| format!("[{}]", row.iter().map(|v| format!("{v:?}")).collect::<Vec<_>>().join(", ")))
        .collect();
    format!("[{}]", rows.join(", "))
}

pub(crate) fn commented_toml(c: &ControllerConfig) -> String {
    let waypoints = format!(
        "[{}]",
        c.tracking
            .waypoints
            .iter()
            .map(|w| format!("[{:?}, {:?}]", w[0], w[1]))
            .collect::<Vec<_>>()
            .join(", ")
    );
    let mut s = String::new();
    // Writing to a String cannot fail.
    let _ = write!(
        s,
        r#"# LQR-I controller configuration. The paper's values (SPEC §8), and what a robot needs
# beyond them: a floor and anti-windup on the regulator, a lookahead, rate limits on the
# command (`ControllerConfig::paper()` turns those off, as the paper's experiments run).

# "closed-loop": V_max from the vibration regulator (eq. 6).
# "open-loop": V_max fixed at regulator.v0_mps (the paper's baseline).
mode = "{mode}"

[vehicle]
# Track width w, m (Clearpath Jackal: 0.4).
track_width_m = {w:?}

[lqr]
# State weight Q (rows/columns x, y, theta), symmetric positive semi-definite (eq. 4).
q = {q}
# Input weight R (rows/columns v_L, v_R), symmetric positive definite (eq. 4).
r = {r}
# Riccati steps of the finite-horizon LQR (the paper: 50).
horizon = {horizon}
# Discretisation period, s: the controller's tick period (100 Hz).
dt_s = {dt:?}
# Relinearise about the current heading every this many seconds; 0 = every tick.
relinearize_period_s = {relin:?}

[tracking]
# Waypoints [x_m, y_m] in the odometry frame, visited in order.
waypoints = {waypoints}
# The last waypoint within this distance, m, is reached (with no lookahead, any waypoint).
reach_tolerance_m = {tol:?}
# Lookahead, m, in [0, 10]: aim at the point this far along the path ahead of the robot, and
# pass intermediate waypoints within it, at speed. 0: aim at each waypoint (the paper).
lookahead_m = {look:?}

[ratio]
# IMU sampling rate f_s, Hz.
fs_hz = {fs:?}
# Window duration, s; fs_hz * window_s must be a whole number of samples.
window_s = {win:?}
# Threshold frequency f_th, Hz, below fs_hz / 2.
f_threshold_hz = {fth:?}
# Subtract each window's mean first (removes gravity's DC; the paper keeps it).
remove_mean = {rm}
# "rectangular" (the paper) or "hann".
window = "{window}"
# "fraction" (power share at or above f_th, in [0, 1]) or "literal-eq5"
# (that share times f_s / (2(N - 1)), as eq. 5 is printed).
scaling = "{scaling}"

[imu]
# Acceleration axes of the ratio and their spectrum weights (beta > 0, summing to 1), one
# signal per axis at most.
signals = [{signals}]
# "included" (raw accelerometer, about +9.8 m/s^2 on z at rest: REP 145) or "removed" (the
# driver subtracts gravity; it is added back on z). A window whose mean vertical
# acceleration contradicts it stops the robot ("stopped: imu-gravity").
gravity = "{gravity}"

[regulator]
# Nominal speed V0, m/s.
v0_mps = {v0:?}
# Speed limit V_lim, m/s, at least v0_mps.
v_lim_mps = {vlim:?}
# Set point r0 of the high-frequency content ratio, in (0, 1).
r0 = {r0:?}
# Integral gain K_i (4 on one surface, 2 on rough or mixed terrain).
ki = {ki:?}
# Floor V_min of the limit, m/s, in [0, v0_mps] (the paper: 0).
v_min_mps = {vmin:?}
# Anti-windup headroom, m/s: after a window in which the robot's peak speed stayed more than
# half of it below V_max, the limit may not rise above that speed plus this, and comes down
# to it. inf: off (the paper, whose limit winds up near the waypoint).
windup_headroom_mps = {headroom:?}

[watchdog]
# Stop when the last good pose is older than this, s.
pose_timeout_s = {pto:?}
# Stop when the last good IMU sample is older than this, s (closed loop).
imu_timeout_s = {ito:?}

[command]
# Largest change of the forward speed command and of the limit it is held to, m/s^2
# (inf: none, the paper). A stop is never slowed.
max_accel_mps2 = {acc:?}
# Largest change of the yaw-rate command, rad/s^2 (inf: none).
max_yaw_accel_radps2 = {yacc:?}
"#,
        mode = c.mode.as_str(),
        w = c.vehicle.track_width_m,
        q = matrix(&c.lqr.q),
        r = matrix(&c.lqr.r),
        horizon = c.lqr.horizon,
        dt = c.lqr.dt_s,
        relin = c.lqr.relinearize_period_s,
        waypoints = waypoints,
        tol = c.tracking.reach_tolerance_m,
        look = c.tracking.lookahead_m,
        gravity = c.imu.gravity.as_str(),
        vmin = c.regulator.v_min_mps,
        headroom = c.regulator.windup_headroom_mps,
        acc = c.command.max_accel_mps2,
        yacc = c.command.max_yaw_accel_radps2,
        fs = c.ratio.fs_hz,
        win = c.ratio.window_s,
        fth = c.ratio.f_threshold_hz,
        rm = c.ratio.remove_mean,
        window = match c.ratio.window {
            WindowFunction::Rectangular => "rectangular",
            WindowFunction::Hann => "hann",
        },
        scaling = match c.ratio.scaling {
            RatioScaling::Fraction => "fraction",
            RatioScaling::LiteralEq5 => "literal-eq5",
        },
        signals = c
            .imu
            .signals
            .iter()
            .map(|sig| format!(
                "{{ axis = \"{}\", weight = {:?} }}",
                match sig.axis {
                    Axis::X => "x",
                    Axis::Y => "y",
                    Axis::Z => "z",
                },
                sig.weight
            ))
            .collect::<Vec<_>>()
            .join(", "),
        v0 = c.regulator.v0_mps,
        vlim = c.regulator.v_lim_mps,
        r0 = c.regulator.r0,
        ki = c.regulator.ki,
        pto = c.watchdog.pose_timeout_s,
        ito = c.watchdog.imu_timeout_s,
    );
    s
}
