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
    Setup(#[from] SetupError),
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

/// What of the ROS 2 set-up failed, with the library's own error as its source.
#[derive(Debug, Error)]
pub enum SetupError {
    /// `ROS_DOMAIN_ID` is not a domain (rmw takes 0 … 232).
    #[error("ROS_DOMAIN_ID = {0:?}: allowed 0 … 232")]
    DomainId(String),
    /// A participant, topic, publisher, subscription, service or spinner.
    #[error("{what}: {source}")]
    Create {
        /// What was being made.
        what: String,
        /// What `ros2-client` said.
        source: ros2_client::CreateError,
    },
    /// A node's, topic's or service's name.
    #[error("{what}: {source}")]
    Name {
        /// The name.
        what: String,
        /// What `ros2-client` said.
        source: ros2_client::names::NameError,
    },
    /// The node itself.
    #[error("{what}: {source}")]
    Node {
        /// The node's name.
        what: String,
        /// What `ros2-client` said.
        source: ros2_client::dds::NodeCreateError,
    },
    /// A thread of the node's own (log, side, spinner).
    #[error("{what} thread: {source}")]
    Thread {
        /// Which thread.
        what: &'static str,
        /// What the operating system said.
        source: std::io::Error,
    },
}

impl SetupError {
    /// A `ros2-client` creation error, for `what`.
    pub fn create(what: impl Into<String>) -> impl FnOnce(ros2_client::CreateError) -> NodeError {
        let what = what.into();
        move |source| NodeError::Setup(SetupError::Create { what, source })
    }

    /// A name `ros2-client` refused.
    pub fn name(what: impl Into<String>) -> impl FnOnce(ros2_client::names::NameError) -> NodeError {
        let what = what.into();
        move |source| NodeError::Setup(SetupError::Name { what, source })
    }

    /// A thread that could not be started.
    pub fn thread(what: &'static str) -> impl FnOnce(std::io::Error) -> NodeError {
        move |source| NodeError::Setup(SetupError::Thread { what, source })
    }
}
