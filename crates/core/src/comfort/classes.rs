//! ISO 2631-1:1997 Annex C.2.3: the likely reactions of passengers of public transport to an
//! overall vibration total value, in m/s². The standard's ranges overlap (people differ):
//!
//! | a_w, m/s² | reaction |
//! |---|---|
//! | below 0.315 | not uncomfortable |
//! | 0.315 to 0.63 | a little uncomfortable |
//! | 0.5 to 1 | fairly uncomfortable |
//! | 0.8 to 1.6 | uncomfortable |
//! | 1.25 to 2.5 | very uncomfortable |
//! | above 2 | extremely uncomfortable |
//!
//! A value in two ranges is both, and is named so ("a little to fairly uncomfortable"). The
//! annex is informative, for a seated person and the total of all axes; a chassis IMU's
//! vertical `a_w` is not a seat's (docs/COMFORT.md).

/// One of the annex's reactions.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ComfortClass {
    /// Its name as the annex words it.
    pub name: &'static str,
    /// Its name on a command line (`a-little-uncomfortable`).
    pub key: &'static str,
    /// Where its range starts, m/s².
    pub from_mps2: f64,
    /// Where its range ends, m/s² (infinite for the last).
    pub to_mps2: f64,
}

/// The annex's reactions, from the mildest.
pub const CLASSES: [ComfortClass; 6] = [
    ComfortClass { name: "not uncomfortable", key: "not-uncomfortable", from_mps2: 0.0, to_mps2: 0.315 },
    ComfortClass {
        name: "a little uncomfortable",
        key: "a-little-uncomfortable",
        from_mps2: 0.315,
        to_mps2: 0.63,
    },
    ComfortClass { name: "fairly uncomfortable", key: "fairly-uncomfortable", from_mps2: 0.5, to_mps2: 1.0 },
    ComfortClass { name: "uncomfortable", key: "uncomfortable", from_mps2: 0.8, to_mps2: 1.6 },
    ComfortClass { name: "very uncomfortable", key: "very-uncomfortable", from_mps2: 1.25, to_mps2: 2.5 },
    ComfortClass {
        name: "extremely uncomfortable",
        key: "extremely-uncomfortable",
        from_mps2: 2.0,
        to_mps2: f64::INFINITY,
    },
];

/// The reaction the annex gives `a_w` (m/s²): one class, or the two whose ranges it is in
/// ("a little to fairly uncomfortable"); `None` for a value that is not a magnitude.
pub fn reaction(aw_mps2: f64) -> Option<String> {
    if !(aw_mps2.is_finite() && aw_mps2 >= 0.0) {
        return None;
    }
    // The classes whose ranges hold it: closed ranges, but for the first's "less than 0.315"
    // and the last's "greater than 2", as the annex words them.
    let last = CLASSES.len() - 1;
    let holds = |k: usize, c: &ComfortClass| match k {
        0 => aw_mps2 < c.to_mps2,
        _ if k == last => aw_mps2 > c.from_mps2,
        _ => (c.from_mps2..=c.to_mps2).contains(&aw_mps2),
    };
    let first = CLASSES.iter().enumerate().position(|(k, c)| holds(k, c)).unwrap_or(0);
    let i = CLASSES.iter().enumerate().rposition(|(k, c)| holds(k, c)).unwrap_or(first);
    let (a, b) = (CLASSES.get(first)?, CLASSES.get(i)?);
    if first == i {
        return Some(a.name.to_owned());
    }
    // "a little" and "fairly" share their last word; "very" and "extremely" too.
    let head = a.name.strip_suffix(" uncomfortable").unwrap_or(a.name);
    Some(format!("{head} to {}", b.name))
}

/// The set point a class name stands for, m/s²: where the next class begins, so that the
/// ride's median stays short of it (`not-uncomfortable`: 0.315 m/s²). The last class has no
/// such point; an unknown name has none either. Names are taken in any case.
pub fn set_point_of(key: &str) -> Option<f64> {
    let i =
        CLASSES.iter().position(|c| c.key.eq_ignore_ascii_case(key) || c.name.eq_ignore_ascii_case(key))?;
    CLASSES.get(i + 1).map(|next| next.from_mps2)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_range_and_each_overlap_is_named() {
        let cases = [
            (0.2, "not uncomfortable"),
            (0.4, "a little uncomfortable"),
            (0.55, "a little to fairly uncomfortable"),
            (0.7, "fairly uncomfortable"),
            (0.9, "fairly to uncomfortable"),
            (1.1, "uncomfortable"),
            (1.4, "uncomfortable to very uncomfortable"),
            (1.8, "very uncomfortable"),
            (2.2, "very to extremely uncomfortable"),
            (3.0, "extremely uncomfortable"),
        ];
        for (aw, name) in cases {
            assert_eq!(reaction(aw).as_deref(), Some(name), "{aw}");
        }
        assert_eq!(reaction(0.315).as_deref(), Some("a little uncomfortable"));
        // The edges as the annex words them: "greater than 2", ranges closed between.
        assert_eq!(reaction(2.0).as_deref(), Some("very uncomfortable"));
        assert_eq!(reaction(0.63).as_deref(), Some("a little to fairly uncomfortable"));
        assert_eq!(reaction(1.6).as_deref(), Some("uncomfortable to very uncomfortable"));
        assert_eq!(reaction(0.0).as_deref(), Some("not uncomfortable"));
        assert_eq!(reaction(f64::NAN), None);
        assert_eq!(reaction(-1.0), None);
    }

    #[test]
    fn a_class_stands_for_where_the_next_begins() {
        assert_eq!(set_point_of("not-uncomfortable"), Some(0.315));
        assert_eq!(set_point_of("a-little-uncomfortable"), Some(0.5));
        assert_eq!(set_point_of("very uncomfortable"), Some(2.0));
        assert_eq!(set_point_of("extremely-uncomfortable"), None);
        assert_eq!(set_point_of("comfy"), None);
    }
}
