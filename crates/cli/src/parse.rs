//! Parsing comma-separated flag values.

use lqri_core::ConfigError;

use crate::failure::{Classify, Failure};

/// Parses `text` as exactly `N` comma-separated finite numbers for `flag`.
pub fn parse_list<const N: usize>(text: &str, flag: &str) -> Result<[f64; N], Failure> {
    let values = parse_numbers(text, flag)?;
    values
        .try_into()
        .map_err(|v: Vec<f64>| {
            ConfigError::new(flag, text, format!("exactly {N} comma-separated numbers (got {})", v.len()))
        })
        .usage()
}

/// Parses `text` as comma-separated finite numbers for `flag`.
pub fn parse_numbers(text: &str, flag: &str) -> Result<Vec<f64>, Failure> {
    text.split(',')
        .map(|s| s.trim().parse::<f64>().ok().filter(|v| v.is_finite()))
        .collect::<Option<Vec<_>>>()
        .ok_or_else(|| {
            crate::failure::usage_error(format!(
                "{flag} {text}: expected comma-separated finite numbers, as in {flag} 1.5,-2"
            ))
        })
}
