//! Typed errors of the core. Each names the value or field at fault.

use thiserror::Error;

/// A bad vehicle parameter.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ModelError {
    /// The track width is not a finite positive length.
    #[error("track width must be a finite length above 0 m, got {0}")]
    TrackWidth(f64),
}

/// A discretisation that cannot be carried out.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum DiscretizeError {
    /// The sampling period is not finite and positive.
    #[error("sampling period must be a finite time above 0 s, got {0}")]
    Period(f64),
    /// A matrix entry (or the matrix exponential) is not finite.
    #[error("system matrices must be finite")]
    NonFinite,
}

/// An LQR problem that has no valid answer.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum LqrError {
    /// A weight matrix is not symmetric.
    #[error("{name} must be symmetric (largest asymmetry {asymmetry})")]
    NotSymmetric {
        /// `"Q"` or `"R"`.
        name: &'static str,
        /// `max |M − Mᵀ|`.
        asymmetry: f64,
    },
    /// Q has a negative eigenvalue.
    #[error("Q must be positive semi-definite (smallest eigenvalue {min_eigenvalue})")]
    QNotPositiveSemiDefinite {
        /// The smallest eigenvalue of Q.
        min_eigenvalue: f64,
    },
    /// R is not positive definite.
    #[error("R must be positive definite (smallest eigenvalue {min_eigenvalue})")]
    RNotPositiveDefinite {
        /// The smallest eigenvalue of R.
        min_eigenvalue: f64,
    },
    /// A matrix entry is NaN or infinite.
    #[error("{name} must be finite")]
    NonFinite {
        /// Which matrix.
        name: &'static str,
    },
    /// The horizon is zero.
    #[error("horizon must be at least 1 step")]
    ZeroHorizon,
    /// `R + BᵀPB` lost positive definiteness (numerical breakdown).
    #[error("R + BᵀPB is not positive definite at step {step}")]
    Breakdown {
        /// Riccati step at which it happened.
        step: usize,
    },
    /// Some unstable or marginal mode cannot be moved by the input: the infinite-horizon
    /// DARE has no stabilising solution (SPEC §3).
    #[error(
        "the pair (A, B) is not stabilisable: the mode with eigenvalue {eigenvalue_re}{eigenvalue_im:+}i \
         (|λ| = {modulus}) cannot be controlled, so the infinite-horizon DARE has no stabilising \
         solution; use the finite-horizon LQR"
    )]
    NotStabilisable {
        /// Real part of the uncontrollable eigenvalue.
        eigenvalue_re: f64,
        /// Imaginary part of the uncontrollable eigenvalue.
        eigenvalue_im: f64,
        /// Its modulus (≥ 1).
        modulus: f64,
    },
    /// The converged Riccati solution does not stabilise the closed loop (e.g. `Q` does not
    /// observe an unstable mode).
    #[error("the DARE solution does not stabilise A − BK (spectral radius {spectral_radius})")]
    NotStabilising {
        /// Largest `|λ|` of `A − BK`.
        spectral_radius: f64,
    },
    /// The Riccati iteration did not converge in the allotted steps.
    #[error("the Riccati iteration did not converge in {iterations} steps")]
    NoConvergence {
        /// Steps tried.
        iterations: usize,
    },
}

/// A configuration value outside its allowed range.
#[derive(Debug, Clone, PartialEq, Error)]
#[error("{field} = {value} is out of range: allowed {allowed}")]
pub struct ConfigError {
    /// Dotted path of the field, as written in the TOML file (e.g. `ratio.f_threshold_hz`).
    pub field: String,
    /// The rejected value, as text.
    pub value: String,
    /// The allowed range or set, in words.
    pub allowed: String,
}

impl ConfigError {
    /// A rejection of `field`, whose value was `value`, with the `allowed` range.
    pub fn new(field: impl Into<String>, value: impl ToString, allowed: impl Into<String>) -> Self {
        let value = excerpt(&short_number(value.to_string()), VALUE_ECHO_CHARS).into_owned();
        Self { field: field.into(), value, allowed: allowed.into() }
    }
}

/// The most of a rejected value an error echoes, characters: enough to recognise it. A
/// 10,000-deep inline table was echoed whole, one 40 KB line.
pub const VALUE_ECHO_CHARS: usize = 120;

/// `text` cut to its first and last characters when longer than `max_chars`, with the length
/// in between said: `{a={a={a=… (39,880 characters cut) …}}}`.
pub fn excerpt(text: &str, max_chars: usize) -> std::borrow::Cow<'_, str> {
    let count = text.chars().count();
    if count <= max_chars {
        return std::borrow::Cow::Borrowed(text);
    }
    let keep = max_chars / 2;
    let head: String = text.chars().take(keep).collect();
    let tail: String = text.chars().skip(count - keep).collect();
    std::borrow::Cow::Owned(format!("{head}… ({} characters cut) …{tail}", count - 2 * keep))
}

/// `text` fit for a terminal: every control character but a line break and a tab written as
/// its escape (`\u{1b}`), so a file name, a label or a peer's frame id cannot move the
/// cursor, recolour or retitle the terminal it is shown on.
pub fn terminal_safe(text: &str) -> std::borrow::Cow<'_, str> {
    escape_controls(text, |c| c != '\n' && c != '\t')
}

/// `text` on one line: every control character, line breaks too, written as its escape.
pub fn one_line_safe(text: &str) -> std::borrow::Cow<'_, str> {
    escape_controls(text, |_| true)
}

/// `text` with the control characters `escaped` picks written as escapes.
fn escape_controls(text: &str, escaped: impl Fn(char) -> bool) -> std::borrow::Cow<'_, str> {
    let unsafe_char = |c: char| c.is_control() && escaped(c);
    if !text.chars().any(unsafe_char) {
        return std::borrow::Cow::Borrowed(text);
    }
    let mut out = String::with_capacity(text.len() + 16);
    for c in text.chars() {
        if unsafe_char(c) {
            out.extend(c.escape_default());
        } else {
            out.push(c);
        }
    }
    std::borrow::Cow::Owned(out)
}

/// A measured value shown with `decimals` decimals where that is short (`|v| < 10⁶`), and as
/// [`short`] past it: a 1e300 sample once printed 300 digits.
pub fn measured(v: f64, decimals: usize) -> String {
    if v.abs() < 1e6 { format!("{v:.decimals$}") } else { short(v) }
}

/// `v` with at most six significant digits, as a person reads a limit: `50.000000000001066`
/// prints as `50`, `1e308` as `1e308`.
pub fn short(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return format!("{v}");
    }
    let magnitude = v.abs().log10().floor();
    if !(-4.0..=6.0).contains(&magnitude) {
        let text = format!("{v:.5e}");
        let (mantissa, exponent) = text.split_once('e').unwrap_or((&text, "0"));
        let mantissa = mantissa.trim_end_matches('0').trim_end_matches('.');
        return format!("{mantissa}e{exponent}");
    }
    let decimals = (5.0 - magnitude).max(0.0) as usize;
    let text = format!("{v:.decimals$}");
    if text.contains('.') { text.trim_end_matches('0').trim_end_matches('.').to_owned() } else { text }
}

/// `v` with `decimals` decimals, as a table prints it, unless that would take more than
/// twelve digits before the point (`1e300` m/s is a value a broken log can hold): then short.
pub fn fixed(v: f64, decimals: usize) -> String {
    if v.is_finite() && v.abs() >= 1e12 { short(v) } else { format!("{v:.decimals$}") }
}

/// `v` as it was given, in its shortest exact form: `0.1234567890123` stays whole, `1e-300`
/// does not print as 300 zeros. For echoing a user's value back to them.
pub fn echo(v: f64) -> String {
    short_number(format!("{v}"))
}

/// A number as a person reads it: `1e308`, not 309 digits; `1e-300`, not 300 zeros. Text that
/// is not a plain number is left as it is.
fn short_number(text: String) -> String {
    match text.parse::<f64>() {
        Ok(v) if v.is_finite() && text.len() > 12 && !text.contains('e') => {
            let short = format!("{v:e}");
            if short.len() < text.len() { short } else { text }
        }
        _ => text,
    }
}

/// `prefix.name`, or `name` when there is no prefix: the dotted path of a configuration field.
pub(crate) fn field_path(prefix: &str, name: &str) -> String {
    if prefix.is_empty() { name.to_owned() } else { format!("{prefix}.{name}") }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn limits_are_printed_short() {
        assert_eq!(short(50.000000000001066), "50");
        assert_eq!(short(0.1), "0.1");
        assert_eq!(short(30.0), "30");
        assert_eq!(short(1e308), "1e308");
        assert_eq!(short(1e-300), "1e-300");
        assert_eq!(short(2.5e-10), "2.5e-10");
        assert_eq!(short(1234.5678), "1234.57");
    }

    #[test]
    fn values_are_printed_short() {
        assert_eq!(ConfigError::new("a", 1e308, "x").value, "1e308");
        assert_eq!(ConfigError::new("a", 1e-300, "x").value, "1e-300");
        assert_eq!(ConfigError::new("a", 0.25, "x").value, "0.25");
        assert_eq!(ConfigError::new("a", "[1.0, 2.0]", "x").value, "[1.0, 2.0]");
        assert_eq!(ConfigError::new("a", 3u64, "x").value, "3");
        let deep = format!("{}{}", "[".repeat(10_000), "]".repeat(10_000));
        let shown = ConfigError::new("a", &deep, "x").value;
        assert!(shown.chars().count() < 160, "{shown}");
        assert!(shown.starts_with("[[[") && shown.ends_with("]]]") && shown.contains("19880 characters cut"));
    }

    #[test]
    fn table_cells_keep_their_decimals_unless_huge() {
        assert_eq!(fixed(0.5, 3), "0.500");
        assert_eq!(fixed(1.7e9, 3), "1700000000.000");
        assert_eq!(fixed(1e300, 3), "1e300");
        assert_eq!(fixed(f64::NAN, 3), "NaN");
    }

    #[test]
    fn echoed_values_keep_every_digit_and_no_padding() {
        assert_eq!(echo(0.1234567890123), "0.1234567890123");
        assert_eq!(echo(1e-300), "1e-300");
        assert_eq!(echo(1e300), "1e300");
        assert_eq!(echo(0.5), "0.5");
        assert_eq!(echo(f64::NAN), "NaN");
    }
}
