//! A window's `a_w` with its weighted signal added to a run's exposure: the one piece the
//! controller's windows and a log's analysis share. Buffers are made once; a window allocates
//! nothing.

use super::{AwMeter, Exposure, Weighting};
use crate::error::ConfigError;

/// Windows weighed one after another into an exposure.
#[derive(Debug)]
pub struct WeighedExposure {
    meter: AwMeter,
    weighted: Vec<f64>,
    exposure: Exposure,
    /// The last window weighed measured and is not in the exposure yet.
    pending: bool,
}

impl WeighedExposure {
    /// For windows of `window_samples` samples at `fs_hz`, weighted by `weighting`.
    pub fn new(fs_hz: f64, window_samples: usize, weighting: Weighting) -> Result<Self, ConfigError> {
        Ok(Self {
            meter: AwMeter::new(fs_hz, window_samples, weighting)?,
            weighted: vec![0.0; window_samples],
            exposure: Exposure::new(fs_hz),
            pending: false,
        })
    }

    /// The `a_w` of `samples`, m/s², their weighted signal added to the exposure; `None` for a
    /// window that cannot be measured, which breaks the weighted signal as a gap does.
    pub fn window(&mut self, samples: &[f64]) -> Option<f64> {
        let aw = self.weigh(samples);
        if aw.is_some() {
            self.add_weighed();
        }
        aw
    }

    /// The `a_w` of `samples`, m/s², their weighted signal kept for [`Self::add_weighed`]
    /// (a window judged afterwards: a controller's, whose IMU may turn out faulty; a log's
    /// vector sum, whose horizontal axes may not measure); `None`
    /// for a window that cannot be measured, which breaks the weighted signal as a gap does.
    pub fn weigh(&mut self, samples: &[f64]) -> Option<f64> {
        let aw = self.meter.weigh(samples, &mut self.weighted);
        if aw.is_none() {
            self.exposure.restart();
        }
        self.pending = aw.is_some();
        aw
    }

    /// The last window [weighed](Self::weigh) into the exposure: the caller adds each window
    /// it keeps, and [restarts](Self::restart) for one it does not. Only a window that measured
    /// is added, and only once.
    pub fn add_weighed(&mut self) {
        if std::mem::take(&mut self.pending) {
            self.weighted.iter().for_each(|&a| self.exposure.push(a));
        }
    }

    /// The next window does not follow the last (a gap, a window dropped): the running
    /// r.m.s. starts over; the dose goes on.
    pub fn restart(&mut self) {
        self.pending = false;
        self.exposure.restart();
    }

    /// The exposure so far.
    pub fn exposure(&self) -> &Exposure {
        &self.exposure
    }

    /// The exposure, the windows done.
    pub fn into_exposure(self) -> Exposure {
        self.exposure
    }
}
