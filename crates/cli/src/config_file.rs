//! Loading the controller configuration from a TOML file.

use std::path::Path;

use anyhow::Context;
use lqri_core::ControllerConfig;

use crate::failure::{Classify, Failure};

/// The configuration in `path` (validated), or the defaults when there is none.
pub fn load(path: Option<&Path>) -> Result<ControllerConfig, Failure> {
    let Some(path) = path else {
        return Ok(ControllerConfig::default());
    };
    let text =
        std::fs::read_to_string(path).with_context(|| format!("{}: cannot read", path.display())).usage()?;
    let config: ControllerConfig = toml::from_str(&text)
        .map_err(|e| anyhow::anyhow!("{}{}", path.display(), one_line(&e, &text)))
        .usage()?;
    config.validate().with_context(|| format!("{}", path.display())).usage()?;
    Ok(config)
}

/// toml's messages quote the offending line over several lines; keep the position and the
/// reason on one.
pub fn one_line(e: &toml::de::Error, text: &str) -> String {
    let reason = e.message().trim().trim_end_matches('.').replace('\n', " ");
    match e.span() {
        Some(span) => {
            let before = text.get(..span.start).unwrap_or(text);
            let line = before.matches('\n').count() + 1;
            let column = before.len() - before.rfind('\n').map_or(0, |i| i + 1) + 1;
            format!(" line {line}, column {column}: {reason}")
        }
        None => format!(": {reason}"),
    }
}
