//! The task's health for `/diagnostics`.

use lqri_core::DriveState;

use super::NodeTask;
use crate::config::NodeMode;
use crate::notice::OutputNotice;

/// How often `/diagnostics` goes out, s (diagnostic_updater's default period).
pub const DIAGNOSTICS_PERIOD_S: f64 = 1.0;

impl NodeTask {
    /// The node's health for `/diagnostics` when one is due at `now_s`: once a period, the
    /// first a period after the first step (rates need time to measure), and on the `last`
    /// step; after the clock went back (`use_sim_time`), at once rather than when it catches
    /// up. `dropped` counts the messages the adapter could not decode so far.
    pub fn diagnostics(&mut self, now_s: f64, last: bool, dropped: u64) -> Option<crate::health::Health> {
        let mut next_s = *self.next_diagnostics_s.get_or_insert(now_s + DIAGNOSTICS_PERIOD_S);
        if now_s < next_s - DIAGNOSTICS_PERIOD_S {
            next_s = now_s;
        }
        if now_s >= next_s || last {
            self.next_diagnostics_s = Some(now_s + DIAGNOSTICS_PERIOD_S);
            Some(self.health(now_s, dropped))
        } else {
            self.next_diagnostics_s = Some(next_s);
            None
        }
    }

    /// The node's health since the last call, for `/diagnostics`; `dropped` counts the
    /// messages the adapter could not decode so far.
    pub fn health(&mut self, now_s: f64, dropped: u64) -> crate::health::Health {
        let status = self.controller.status(DriveState::Arrived);
        let counts = crate::health::Counters {
            imu_messages: self.imu_messages,
            odom_messages: self.odom_messages,
            rejected_imu: status.counts.rejected_imu,
            rejected_pose: status.counts.rejected_pose,
            discarded_windows: status.counts.discarded_windows,
            goals_refused: self.goals_refused,
            dropped,
        };
        let odom_missing = self.mode == NodeMode::Limit && self.odom_missing_told;
        let output = self.output_finding.map(|verdict| OutputNotice { verdict, ..self.output_names });
        let findings = crate::health::Findings { rate_mismatch: self.rate_mismatch, odom_missing, output };
        let mut health = self.health.report(
            now_s,
            self.first_step_s.unwrap_or(now_s),
            &status,
            self.last_state,
            counts,
            findings,
        );
        comfort_values(&self.controller, status.last_ratio, &mut health.values);
        health
    }
}

/// The window measure regulated, and what a person on board feels whichever it is: the last
/// window's vertical `a_w` (m/s²; with `a_w` as the measure it takes the place of `ratio`),
/// the exposure since the start (ISO 2631-1 §6.3: VDV, MTVV), and the reaction Annex C gives
/// the last window: `none` before the first window, and for one the IMU's checks refused.
fn comfort_values(
    controller: &lqri_core::LqriController,
    last: Option<f64>,
    values: &mut Vec<(&'static str, String)>,
) {
    let measure = controller.measure();
    let shown = |v: Option<f64>, digits: usize| v.map_or("none yet".to_owned(), |v| format!("{v:.digits$}"));
    // The window measure regulated, under its own name: `ratio`, or `a_w_mps2` below.
    values.insert(1, ("measure", measure.as_str().to_owned()));
    if measure == lqri_core::Measure::Ratio {
        values.insert(2, ("ratio", shown(last, 6)));
    }
    let Some(exposure) = controller.exposure() else { return };
    let aw = controller.last_aw_mps2();
    let reaction = aw.and_then(lqri_core::comfort::classes::reaction);
    let none = || "none".to_owned();
    values.push(("a_w_mps2", aw.map_or_else(none, |a| format!("{a:.4}"))));
    values.push(("vdv_ms175", format!("{:.4}", exposure.vdv())));
    values.push(("mtvv_mps2", exposure.mtvv_mps2().map_or_else(none, |m| format!("{m:.4}"))));
    values.push(("comfort_class", reaction.unwrap_or_else(none)));
}
