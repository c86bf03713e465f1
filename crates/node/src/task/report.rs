//! The task's health for `/diagnostics`.

use lqri_core::DriveState;

use super::NodeTask;
use crate::config::NodeMode;
use crate::notice::OutputNotice;

impl NodeTask {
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
        self.health.report(
            now_s,
            self.first_step_s.unwrap_or(now_s),
            &status,
            self.last_state,
            counts,
            findings,
        )
    }
}
