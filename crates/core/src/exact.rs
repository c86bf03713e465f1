//! Deserialisers of fixed-size numeric arrays that refuse a wrong length: serde's own arrays
//! read the first N elements and drop the rest, so `waypoints = [[1, 2, 3]]` became
//! `[[1, 2]]` without a word.

use serde::de::{Deserialize, Deserializer, Error};

/// An `R × C` matrix written as `R` rows of `C` numbers.
pub(crate) fn matrix<'de, D: Deserializer<'de>, const R: usize, const C: usize>(
    d: D,
) -> Result<[[f64; C]; R], D::Error> {
    let rows = Vec::<Vec<f64>>::deserialize(d)?;
    let mut out = [[0.0; C]; R];
    if rows.len() != R || rows.iter().any(|r| r.len() != C) {
        let shape: Vec<usize> = rows.iter().map(Vec::len).collect();
        return Err(D::Error::custom(format!(
            "expected {R} rows of {C} numbers, found {} rows of {shape:?} numbers",
            rows.len()
        )));
    }
    for (dst, src) in out.iter_mut().zip(&rows) {
        dst.copy_from_slice(src);
    }
    Ok(out)
}

/// Points `[x, y]`, each exactly two numbers.
pub(crate) fn points<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<[f64; 2]>, D::Error> {
    let raw = Vec::<Vec<f64>>::deserialize(d)?;
    raw.iter()
        .enumerate()
        .map(|(i, p)| match p[..] {
            [x, y] => Ok([x, y]),
            _ => Err(D::Error::custom(format!("point {i} has {} numbers: expected [x, y]", p.len()))),
        })
        .collect()
}
