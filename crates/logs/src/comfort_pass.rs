//! The comfort measure beside a log's ratio: each window's `a_w` (or vector sum) and the
//! run's exposure, for `analyze`.

use lqri_core::comfort::{VectorSum, WeighedExposure, Weighting};

use crate::error::LogError;

/// The comfort measure alongside the ratio: each window weighted, its samples added to the
/// run's exposure (the running r.m.s. starting over where windows do not follow each other).
pub(crate) struct ComfortPass {
    pub(crate) weighed: WeighedExposure,
    last_index: Option<u64>,
    /// With the vector sum: the horizontal axes' meters (signals 0 and 1; the vertical is 2).
    sum: Option<VectorSum>,
}

impl ComfortPass {
    pub(crate) fn new(
        fs_hz: f64,
        n: usize,
        weighting: Weighting,
        factors: Option<[f64; 3]>,
    ) -> Result<Self, LogError> {
        let sum = factors.map(|k| VectorSum::new(fs_hz, n, k)).transpose()?;
        Ok(Self { weighed: WeighedExposure::new(fs_hz, n, weighting)?, last_index: None, sum })
    }

    /// The signal the exposure is kept of: the vertical.
    pub(crate) fn vertical(&self) -> usize {
        if self.sum.is_some() { 2 } else { 0 }
    }

    /// Window `index`'s samples of each signal: its `a_w` (with the vector sum, the total).
    pub(crate) fn window<'a>(
        &mut self,
        index: u64,
        samples: impl Fn(usize) -> Option<&'a [f64]>,
    ) -> Option<f64> {
        if self.last_index.is_none_or(|last| last + 1 != index) {
            self.weighed.restart();
        }
        self.last_index = Some(index);
        let Some(vertical) = samples(self.vertical()) else {
            // A window without its vertical breaks the weighted signal, as the controller's do.
            self.weighed.restart();
            return None;
        };
        let aw = self.weighed.weigh(vertical)?;
        // The dose takes the vertical of the windows the analysis keeps: with the vector sum,
        // those whose horizontal axes measure too (as the controller's windows do).
        let kept = match &mut self.sum {
            Some(sum) => samples(0).zip(samples(1)).and_then(|(x, y)| sum.total(x, y, aw)),
            None => Some(aw),
        };
        match kept {
            Some(_) => self.weighed.add_weighed(),
            None => self.weighed.restart(),
        }
        kept
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use lqri_core::comfort::WK;

    #[test]
    fn a_window_whose_total_cannot_be_measured_adds_nothing_to_the_dose() {
        let (fs, n) = (100.0, 100);
        let z: Vec<f64> = (0..n).map(|i| 9.8 + (0.6 * i as f64).sin()).collect();
        let mut bad_x = vec![0.0; n];
        bad_x[3] = f64::NAN;
        let zero = vec![0.0; n];
        let mut pass = ComfortPass::new(fs, n, WK, Some([1.0, 1.0, 1.0])).unwrap();
        assert!(pass.window(0, |i| Some(if i == 2 { &z[..] } else { &zero[..] })).is_some());
        let dose = pass.weighed.exposure().vdv();
        assert!(dose > 0.0);
        let bad = [&bad_x[..], &zero[..], &z[..]];
        assert_eq!(pass.window(1, |i| bad.get(i).copied()), None);
        assert_eq!(pass.weighed.exposure().vdv(), dose, "z of a window without its total is not in the dose");
        // The vertical alone keeps every window that measures.
        let mut alone = ComfortPass::new(fs, n, WK, None).unwrap();
        alone.window(0, |_| Some(&z[..]));
        alone.window(1, |_| Some(&z[..]));
        assert!(alone.weighed.exposure().vdv() > dose);
    }
}
