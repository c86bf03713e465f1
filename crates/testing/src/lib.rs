//! What the workspace's tests share: one way to say "this number is that number, to within a
//! tolerance", with a message that shows both and their difference.
// An assertion that fails panics, as `assert!` does: that is this crate's whole job, and it
// is a dev-dependency only.
#![allow(clippy::panic)]

/// Asserts `|actual − expected| ≤ tol` (absolute). A NaN on either side fails. More arguments
/// are a `format!` of context for the message.
///
/// ```
/// lqri_testing::assert_close!(0.1 + 0.2, 0.3, 1e-15);
/// lqri_testing::assert_close!(1.0f64.exp(), 2.718281828, 1e-9, "e at step {}", 3);
/// ```
#[macro_export]
macro_rules! assert_close {
    ($actual:expr, $expected:expr, $tol:expr $(,)?) => {
        $crate::check_close(
            $crate::Value::value(&$actual),
            $crate::Value::value(&$expected),
            $crate::Value::value(&$tol),
            stringify!($actual),
            "",
        )
    };
    ($actual:expr, $expected:expr, $tol:expr, $($context:tt)+) => {
        $crate::check_close(
            $crate::Value::value(&$actual),
            $crate::Value::value(&$expected),
            $crate::Value::value(&$tol),
            stringify!($actual),
            &format!($($context)+),
        )
    };
}

/// A number given as itself or by reference.
pub trait Value {
    /// The number.
    fn value(&self) -> f64;
}

impl Value for f64 {
    fn value(&self) -> f64 {
        *self
    }
}

impl Value for &f64 {
    fn value(&self) -> f64 {
        **self
    }
}

/// The check behind [`assert_close!`].
#[track_caller]
pub fn check_close(actual: f64, expected: f64, tol: f64, what: &str, context: &str) {
    let diff = (actual - expected).abs();
    // A NaN difference or tolerance compares as neither: it fails.
    let within = matches!(diff.partial_cmp(&tol), Some(std::cmp::Ordering::Less | std::cmp::Ordering::Equal));
    if !within {
        let context = if context.is_empty() { String::new() } else { format!(" ({context})") };
        panic!("{what} = {actual:e}, expected {expected:e} within {tol:e}: off by {diff:e}{context}");
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn passes_within_and_fails_outside_or_on_nan() {
        assert_close!(1.0, 1.0 + 1e-13, 1e-12);
        assert!(std::panic::catch_unwind(|| assert_close!(1.0, 1.1, 1e-3)).is_err());
        assert!(std::panic::catch_unwind(|| assert_close!(f64::NAN, 1.0, 1e-3)).is_err());
        let e = std::panic::catch_unwind(|| assert_close!(2.0, 1.0, 0.5, "row {}", 7)).unwrap_err();
        let text = e.downcast_ref::<String>().unwrap();
        assert!(text.contains("off by 1e0") && text.contains("(row 7)"), "{text}");
    }
}
