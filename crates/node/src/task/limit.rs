//! Limit mode's step: the speed limit Nav2 is to hold, and when it is published.

use lqri_core::{DriveState, Status};

use super::NodeTask;
use crate::notice::{Notice, Notices};

/// A published limit this far above the last one is published at once, m/s (any fall is).
const LIMIT_CHANGE_MPS: f64 = 0.005;
/// Limit mode without odometry for this long is told, s.
const ODOM_MISSING_S: f64 = 2.0;

impl NodeTask {
    /// Limit mode's tick: the limit to publish now, if one is due (every fall, a rise of
    /// `LIMIT_CHANGE_MPS`, the period, and at shutdown), never below the stop limit.
    pub(super) fn limit(
        &mut self,
        now_s: f64,
        shutdown: bool,
        notices: &mut Notices,
    ) -> (Status, Option<f64>) {
        let status = self.controller.limit_tick(now_s);
        let live = status.state == DriveState::Tracking && !shutdown;
        let limit = if live {
            // The lower of the two sources, never under the stop limit (Nav2's 0 is no limit).
            let own = status.v_max_mps.min(self.top_limit_mps);
            self.external_mps.map_or(own, |e| own.min(e)).max(self.stop_limit_mps)
        } else {
            self.stop_limit_mps
        };
        let due = match self.last_limit {
            None => true,
            Some((t, v)) => {
                let age_s = now_s - t;
                limit < v
                    || limit - v >= LIMIT_CHANGE_MPS
                    || age_s >= self.limit_period_s
                    || age_s < 0.0
                    || age_s.is_nan()
            }
        };
        // Since the last odometry, or since the controller (re)started when none came yet: a
        // node on simulated time starts at thousands of seconds, not at 0.
        let since = self.last_odom_s.or(self.started_s).unwrap_or(now_s);
        let odom_age = now_s - since;
        if odom_age > ODOM_MISSING_S && !self.odom_missing_told {
            notices.push(Notice::NoOdometry);
            self.odom_missing_told = true;
        } else if odom_age <= ODOM_MISSING_S {
            self.odom_missing_told = false;
        }
        let publish = (due || shutdown) && limit.is_finite();
        if publish {
            self.last_limit = Some((now_s, limit));
        }
        (status, publish.then_some(limit))
    }
}
