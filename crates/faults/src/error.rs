//! Why a run of the campaign could not start.

/// Why a run could not be set up: every plan is drawn valid, so this is the campaign's bug,
/// reported as the run's violation.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// The simulated robot or its scenario.
    #[error("the simulated robot: {0}")]
    Sim(#[from] lqri_sim::SimError),
    /// The node's configuration.
    #[error("the node: {0}")]
    Node(#[from] lqri_core::ConfigError),
}
