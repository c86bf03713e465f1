//! The node's health for `/diagnostics`: a level (OK, WARN, ERROR), a line saying why, and
//! the numbers behind it, once a second. Pure: the task hands in its state and counters.

use lqri_core::Status;
use lqri_msgs::DiagnosticStatus;

/// The counters the report compares with the last report's.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Counters {
    /// IMU messages taken.
    pub imu_messages: u64,
    /// Odometry messages taken.
    pub odom_messages: u64,
    /// IMU samples the controller rejected.
    pub rejected_imu: u64,
    /// Poses the controller rejected.
    pub rejected_pose: u64,
    /// Ratio windows discarded.
    pub discarded_windows: u64,
    /// Goals refused.
    pub goals_refused: u64,
    /// Messages that could not be decoded.
    pub dropped: u64,
}

/// What the task found that the counters do not show.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Findings {
    /// The IMU's measured and configured rates, when they differ by more than 5 %.
    pub rate_mismatch: Option<(f64, f64)>,
    /// Limit mode without odometry for 2 s.
    pub odom_missing: bool,
    /// Nobody of its type has taken the output for a few seconds.
    pub output: Option<crate::notice::OutputNotice>,
}

/// One report.
#[derive(Debug, Clone, PartialEq)]
pub struct Health {
    /// [`DiagnosticStatus::OK`], `WARN` or `ERROR`.
    pub level: u8,
    /// The state, and for a warning what to look at.
    pub message: String,
    /// `(key, value)` pairs.
    pub values: Vec<(&'static str, String)>,
}

/// The last report's time and counters.
#[derive(Debug, Clone, Copy, Default)]
pub struct HealthMemory {
    last: Option<(f64, Counters)>,
}

impl HealthMemory {
    /// The report at `now_s` of `state` (the status text), rates and increases measured
    /// since the last report (the first: since `start_s`, the task's first step).
    pub fn report(
        &mut self,
        now_s: f64,
        start_s: f64,
        status: &Status,
        state: &str,
        counters: Counters,
        findings: Findings,
    ) -> Health {
        let (since_s, before) = match self.last {
            // A clock that went back: measure from now on.
            Some((t, _)) if t > now_s => (0.0, counters),
            Some((t, c)) => (now_s - t, c),
            None => (now_s - start_s, Counters::default()),
        };
        self.last = Some((now_s, counters));
        let rate = |now: u64, then: u64| {
            if since_s > 0.0 { now.saturating_sub(then) as f64 / since_s } else { f64::NAN }
        };
        let (imu_hz, odom_hz) = (
            rate(counters.imu_messages, before.imu_messages),
            rate(counters.odom_messages, before.odom_messages),
        );
        let mut warnings = Vec::new();
        if state.ends_with("at floor") {
            warnings.push("the ground is rougher than r0 even at the floor speed".to_owned());
        }
        if let Some((measured, configured)) = findings.rate_mismatch {
            warnings.push(format!(
                "the IMU arrives at {measured:.1} Hz, controller.ratio.fs_hz = {configured} Hz"
            ));
        }
        if findings.odom_missing {
            warnings.push("no odometry: the limit cannot rise".to_owned());
        }
        for (what, now, then) in [
            ("IMU samples rejected", counters.rejected_imu, before.rejected_imu),
            ("poses rejected", counters.rejected_pose, before.rejected_pose),
            ("windows discarded", counters.discarded_windows, before.discarded_windows),
            ("goals refused", counters.goals_refused, before.goals_refused),
            ("messages undecodable", counters.dropped, before.dropped),
        ] {
            if now > then {
                warnings.push(format!("{} {what} in the last {since_s:.1} s", now - then));
            }
        }
        let wrong_type = findings.output.is_some_and(|o| o.verdict == crate::graph::OutputMatch::OtherType);
        if let Some(o) = findings.output {
            warnings
                .push(o.to_string().trim_start_matches("error: ").trim_start_matches("warning: ").to_owned());
        }
        let (level, message) = if state.starts_with("stopped") && warnings.is_empty() {
            (DiagnosticStatus::ERROR, format!("{state}: the robot is held"))
        } else if state.starts_with("stopped") {
            // What else stands may be why (an IMU slower than fs_hz gives no window).
            (DiagnosticStatus::ERROR, format!("{state}: the robot is held; {}", warnings.join("; ")))
        } else if wrong_type {
            (DiagnosticStatus::ERROR, format!("{state}; {}", warnings.join("; ")))
        } else if warnings.is_empty() {
            (DiagnosticStatus::OK, state.to_owned())
        } else {
            (DiagnosticStatus::WARN, format!("{state}; {}", warnings.join("; ")))
        };
        let values = vec![
            ("state", state.to_owned()),
            ("controller_mode", status.mode.as_str().to_owned()),
            ("v_max_mps", format!("{:.3}", status.v_max_mps)),
            ("imu_rate_hz", format!("{imu_hz:.1}")),
            ("odom_rate_hz", format!("{odom_hz:.1}")),
            ("rejected_imu_samples", counters.rejected_imu.to_string()),
            ("rejected_poses", counters.rejected_pose.to_string()),
            ("imu_gaps", status.counts.imu_gaps.to_string()),
            ("completed_windows", status.counts.completed_windows.to_string()),
            ("discarded_windows", counters.discarded_windows.to_string()),
            ("goals_refused", counters.goals_refused.to_string()),
            ("dropped_messages", counters.dropped.to_string()),
        ];
        Health { level, message, values }
    }
}
