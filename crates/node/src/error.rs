//! Errors of the node.

use thiserror::Error;

/// Why the node could not start or go on.
#[derive(Debug, Error)]
pub enum NodeError {
    /// The configuration is out of range.
    #[error(transparent)]
    Config(#[from] lqri_core::ConfigError),
    /// DDS or ROS 2 set-up failed (participant, node, topic, publisher, subscription).
    #[error("ROS 2 set-up: {0}")]
    Setup(String),
    /// The ROS arguments or a parameter file.
    #[error(transparent)]
    Param(#[from] crate::params::ParamError),
    /// The recording (`--record`) could not be written.
    #[error("recording {file}: {message}")]
    Record {
        /// The file.
        file: String,
        /// What went wrong.
        message: String,
    },
    /// A message could not be published.
    #[error("publishing on {topic}: {message}")]
    Publish {
        /// The topic.
        topic: String,
        /// What the writer said.
        message: String,
    },
}
