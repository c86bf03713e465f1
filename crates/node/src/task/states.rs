//! Every state the node says, in `lqri/status`, `/diagnostics` and its log: one home for the
//! texts, so that what `Status.msg` lists and what the node says cannot drift apart. Static
//! text: nothing to allocate per tick.

use lqri_core::{DriveState, Status, StopReason};

/// Track mode's state before any goal, with no path configured.
pub const WAITING_FOR_GOAL: &str = "waiting: no goal";

/// The state before the first `/clock` message, with `use_sim_time`.
pub const WAITING_FOR_CLOCK: &str = "waiting for /clock";

/// What the status message says of the controller's state.
pub fn state_text(state: DriveState) -> &'static str {
    match state {
        DriveState::Tracking => "tracking",
        DriveState::Arrived => "arrived",
        DriveState::Stopped(StopReason::NoPose) => "stopped: no-pose",
        DriveState::Stopped(StopReason::PoseStale) => "stopped: pose-stale",
        DriveState::Stopped(StopReason::ImuStale) => "stopped: imu-stale",
        DriveState::Stopped(StopReason::BadTime) => "stopped: bad-time",
        DriveState::Stopped(StopReason::NumericalFault) => "stopped: numerical-fault",
        DriveState::Stopped(StopReason::ImuGravity) => "stopped: imu-gravity",
        DriveState::Stopped(StopReason::ImuFrozen) => "stopped: imu-frozen",
        DriveState::Stopped(StopReason::OdometryStuck) => "stopped: odometry-stuck",
        DriveState::Stopped(StopReason::ImuUnusable) => "stopped: imu-unusable",
    }
}

/// The state of track mode as the status says it.
pub fn track_state_text(status: &Status) -> &'static str {
    match status.state {
        DriveState::Tracking if status.at_floor => "tracking: at floor",
        state => state_text(state),
    }
}

/// The state of limit mode as the status says it.
pub fn limit_state_text(status: &Status) -> &'static str {
    match status.state {
        DriveState::Tracking if status.at_floor => "limiting: at floor",
        DriveState::Tracking | DriveState::Arrived => "limiting",
        state => state_text(state),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn state_text_names_the_stop_reason_as_the_core_does() {
        for reason in StopReason::ALL {
            assert_eq!(state_text(DriveState::Stopped(reason)), format!("stopped: {}", reason.as_str()));
        }
    }
}
