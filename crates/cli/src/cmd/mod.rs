//! One module per subcommand.

pub mod analyze;
pub mod bench;
pub mod config;
pub mod gain;
