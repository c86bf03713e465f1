//! What a person on board feels: the frequency weightings of ISO 2631-1 ([`weighting`]) and a
//! window's weighted r.m.s. acceleration `a_w` ([`aw`]), in m/s², and a run's exposure
//! (VDV, MTVV, crest factor: [`exposure`]), and the reactions ISO 2631-1's Annex C gives it
//! ([`classes`]); the total over three axes ([`axes`]).

pub mod aw;
pub mod axes;
pub mod classes;
pub mod exposure;
pub mod weighed;
pub mod weighting;

pub use aw::AwMeter;
pub use axes::{AwAxes, VectorSum};
pub use exposure::Exposure;
pub use weighed::WeighedExposure;
pub use weighting::{WD, WK, Weighting};
