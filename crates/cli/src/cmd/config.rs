//! `lqri config`: print the default configuration, or check and print a file's.

use std::path::PathBuf;

use clap::Args;

use crate::config_file;
use crate::failure::{Failure, usage_error};

/// Flags of `lqri config`.
#[derive(Debug, Args)]
pub struct ConfigArgs {
    /// Print the default configuration as commented TOML.
    #[arg(long, conflicts_with = "config")]
    print_default: bool,
    /// Check this configuration file and print it in full, defaults filled in.
    #[arg(long)]
    config: Option<PathBuf>,
}

/// Runs `lqri config`.
pub fn run(args: &ConfigArgs) -> Result<String, Failure> {
    let mut out = String::new();
    if !args.print_default && args.config.is_none() {
        return Err(usage_error("say --print-default, or --config FILE to check a file"));
    }
    out.push_str(&config_file::load(args.config.as_deref())?.to_commented_toml());
    Ok(out)
}
