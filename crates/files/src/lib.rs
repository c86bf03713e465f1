//! The files the project writes, and the one YAML policy it reads with: a small crate of its
//! own, so that the node, the simulated robot, the plots and the fault campaign write their
//! outputs without depending on the log readers (SQLite, CSV) they never use.
//!
//! - [`output`]: output files named safely and written atomically;
//! - [`ros2_mcap`]: ROS 2 MCAP files written as `ros2 bag record` writes them;
//! - [`yaml`]: plain YAML without aliases, for bags' metadata and ROS 2 parameter files.

pub mod output;
pub mod ros2_mcap;
pub mod yaml;

pub use output::{overwrites_input, refuse_special, safe_stem, with_ext, write_atomic, write_text};
pub use ros2_mcap::{Ros2McapWriter, Topic, to_ns};

/// A file that could not be written.
#[derive(Debug, thiserror::Error)]
pub enum FileError {
    /// The operating system refused: opening, writing or renaming.
    #[error("{file}: {error}")]
    Io {
        /// The path.
        file: String,
        /// What the operating system said.
        error: std::io::Error,
    },
    /// The MCAP writer failed (a full disk says "No space left on device").
    #[error("{file}: {message}")]
    Mcap {
        /// The file.
        file: String,
        /// What went wrong.
        message: String,
    },
}
