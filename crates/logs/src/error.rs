//! Errors reading and analysing logs. Each names the source and, where there is one, the line.

use lqri_core::ConfigError;
use thiserror::Error;

/// A log that cannot be read or analysed.
#[derive(Debug, Error)]
pub enum LogError {
    /// The file could not be opened or read.
    #[error("{file}: {error}")]
    Io {
        /// The path.
        file: String,
        /// What the operating system said.
        error: std::io::Error,
    },
    /// A ROS bag or folder, not a log this reader takes: what it is and what to do.
    #[error("{file}: {what}")]
    NotALog {
        /// The path.
        file: String,
        /// What it is and how to read it.
        what: String,
    },
    /// A rosbag2 folder that cannot be read: its metadata or its storage.
    #[error("{file}: {message}")]
    Bag {
        /// The file at fault.
        file: String,
        /// What is wrong.
        message: String,
    },
    /// An input larger than this reader takes.
    #[error("{file}: larger than {limit}, the limit for {what}")]
    TooLarge {
        /// The path.
        file: String,
        /// The limit, as a size (`4 GiB`).
        limit: String,
        /// What the limit is of.
        what: String,
    },
    /// Nothing at all, not even a header row.
    #[error("{file}: empty file: expected a header row naming its columns")]
    Empty {
        /// The file.
        file: String,
    },
    /// A header but no data.
    #[error("{file}: no data rows after the header")]
    NoRows {
        /// The file.
        file: String,
    },
    /// A requested column is not in the header.
    #[error("{file}: no column `{column}` in the header (columns: {available})")]
    MissingColumn {
        /// The file.
        file: String,
        /// The column asked for.
        column: String,
        /// The header's columns.
        available: String,
    },
    /// A requested column's name appears more than once in the header: which one is meant
    /// cannot be told.
    #[error(
        "{file}: column `{column}` appears {count} times in the header (columns: {available}): rename the extra ones"
    )]
    AmbiguousColumn {
        /// The file.
        file: String,
        /// The column asked for.
        column: String,
        /// How many columns have that name.
        count: usize,
        /// The header's columns.
        available: String,
    },
    /// The last row has no line end: the file may have been cut in the middle of a number.
    #[error(
        "{file} line {line}: the last line has no line end: the file may have been cut short while it \
         was written (its last number cut too); if it is whole, end it with a newline"
    )]
    CutShort {
        /// The file.
        file: String,
        /// 1-based line number of the last row.
        line: u64,
    },
    /// A cell that is not a number.
    #[error("{file} line {line}, column `{column}`: `{text}` is not a number")]
    BadNumber {
        /// The file.
        file: String,
        /// 1-based line number.
        line: u64,
        /// The column's name.
        column: String,
        /// The cell's text (shortened).
        text: String,
    },
    /// The CSV structure is broken.
    #[error("{file}{}: {message}", line.map(|l| format!(" line {l}")).unwrap_or_default())]
    Csv {
        /// The file.
        file: String,
        /// 1-based line number, when known.
        line: Option<u64>,
        /// What is wrong.
        message: String,
    },
    /// The time column does not give a sampling rate.
    #[error("{file}: {message}{}", if *.needs_rate { "; give the sampling rate" } else { "" })]
    Timing {
        /// The file.
        file: String,
        /// What is wrong.
        message: String,
        /// Giving the rate would let the log be read: a caller that knows how (a flag, a
        /// field) says so.
        needs_rate: bool,
    },
    /// An MCAP file could not be written or read.
    #[error("{file}: {message}")]
    Mcap {
        /// The file.
        file: String,
        /// What went wrong.
        message: String,
    },
    /// A log whose values no robot gives: their units are not the ones read.
    #[error("{file}: {message}")]
    Implausible {
        /// The file.
        file: String,
        /// What is wrong, with the value.
        message: String,
    },
    /// Analysis settings out of range.
    #[error(transparent)]
    Config(#[from] ConfigError),
}

impl LogError {
    /// True for errors in the settings (usage) rather than in the data.
    pub fn is_config(&self) -> bool {
        matches!(self, LogError::Config(_))
    }
}
