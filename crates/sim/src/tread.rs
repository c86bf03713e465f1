//! The tyres' own periodic excitation. A lugged tyre rolls from lug to lug, so its hub rises
//! and falls once per lug whatever the ground: a line spectrum at `k·v/pitch` (k = 1, 2, …).
//! On a Husky this is what shakes the body on hard ground: BorealTC's asphalt, flooring, ice
//! and snow runs show lines at k × 17.2 cycles per metre of wheel travel at every speed (see
//! [`crate::vehicle::VehicleParams::husky`]).
//!
//! How far the hub moves depends on the ground too (soft ground fills the tread), so the
//! vehicle gives the lug pitch and the harmonics' shape, and a surface gives the amplitude
//! ([`crate::terrain::Surface::lug_relief_m`]).

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

/// The tread of a vehicle's tyres.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Tread {
    /// Distance rolled from one lug to the next, m (0: a smooth tyre, no excitation).
    pub lug_pitch_m: f64,
    /// Harmonic `k` of the hub's motion has `k^−decay` times the fundamental's amplitude.
    pub harmonic_decay: f64,
    /// Harmonics of the lug frequency in the hub's motion (`k = 1 … harmonics`).
    #[serde(default = "default_harmonics")]
    pub harmonics: usize,
}

fn default_harmonics() -> usize {
    4
}

impl Default for Tread {
    fn default() -> Self {
        Self { lug_pitch_m: 0.0, harmonic_decay: 1.0, harmonics: default_harmonics() }
    }
}

/// Most harmonics allowed.
pub const MAX_HARMONICS: usize = 32;
/// Table points per lug pitch (64 per cycle of the highest harmonic allowed).
const POINTS: usize = 2048;

/// One lug period of each wheel's hub motion per unit of fundamental amplitude, tabulated,
/// with a random mounting phase per wheel. Order: front left, front right, rear left, rear
/// right.
#[derive(Debug, Clone)]
pub(crate) struct LugTables {
    pitch_m: f64,
    tables: [Vec<f64>; 4],
}

impl LugTables {
    /// `None` for a smooth tyre.
    pub(crate) fn new(tread: &Tread, seed: u64) -> Option<Self> {
        if tread.lug_pitch_m <= 0.0 {
            return None;
        }
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        rng.set_stream(u64::MAX - 2);
        let tables = std::array::from_fn(|_| {
            let phase: f64 = rng.random();
            // All harmonics in phase at each lug: a pulse per lug, the hub pushed up as the
            // lug takes the load.
            (0..=POINTS)
                .map(|i| {
                    let u = i as f64 / POINTS as f64 + phase;
                    (1..=tread.harmonics.min(MAX_HARMONICS))
                        .map(|k| {
                            let k = k as f64;
                            k.powf(-tread.harmonic_decay) * (std::f64::consts::TAU * k * u).cos()
                        })
                        .sum()
                })
                .collect()
        });
        Some(Self { pitch_m: tread.lug_pitch_m, tables })
    }

    /// Mean hub height per unit amplitude of one axle's two wheels, and its rate, m/s per
    /// unit, after rolling `rolled_m` (left, right) at `speeds_mps` (left, right).
    pub(crate) fn axle(&self, rear: bool, rolled_m: [f64; 2], speeds_mps: [f64; 2]) -> (f64, f64) {
        let [(zl, dzl), (zr, dzr)] = self.wheels(rear, rolled_m, speeds_mps);
        (0.5 * (zl + zr), 0.5 * (dzl + dzr))
    }

    /// Hub height per unit amplitude of one axle's left and right wheels, and their rates.
    pub(crate) fn wheels(&self, rear: bool, rolled_m: [f64; 2], speeds_mps: [f64; 2]) -> [(f64, f64); 2] {
        let [front_left, front_right, rear_left, rear_right] = &self.tables;
        let tables = if rear { [rear_left, rear_right] } else { [front_left, front_right] };
        let mut out = [(0.0, 0.0); 2];
        for (((o, table), rolled), v) in out.iter_mut().zip(tables).zip(rolled_m).zip(speeds_mps) {
            let (h, slope) = self.at(table, rolled);
            *o = (h, slope * v);
        }
        out
    }

    /// Hub height per unit amplitude, and its derivative per metre rolled, of the wheel with
    /// `table` after rolling `rolled_m`.
    fn at(&self, table: &[f64], rolled_m: f64) -> (f64, f64) {
        let x = (rolled_m / self.pitch_m).rem_euclid(1.0) * POINTS as f64;
        let i = (x as usize).min(POINTS - 1);
        // Every table holds POINTS + 1 entries.
        let Some(&[a, b]) = table.get(i..i + 2) else { return (0.0, 0.0) };
        (a + (b - a) * (x - i as f64), (b - a) * POINTS as f64 / self.pitch_m)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn smooth_tyre_has_no_table() {
        assert!(LugTables::new(&Tread::default(), 1).is_none());
    }

    #[test]
    fn the_table_is_periodic_in_the_pitch_and_its_slope_is_consistent() {
        let tread = Tread { lug_pitch_m: 0.058, harmonic_decay: 1.5, harmonics: 4 };
        let lugs = LugTables::new(&tread, 7).unwrap();
        for (wheel, table) in lugs.tables.iter().enumerate() {
            for s in [0.0, 0.0137, 0.3, 2.71] {
                let (z0, _) = lugs.at(table, s);
                let (z1, _) = lugs.at(table, s + 3.0 * tread.lug_pitch_m);
                assert!((z0 - z1).abs() < 1e-9, "wheel {wheel} at {s}: {z0} vs {z1}");
                let h = 1e-6;
                let (zp, slope) = lugs.at(table, s + h);
                assert!(((zp - z0) / h - slope).abs() < 1e-6 * slope.abs().max(1.0));
            }
        }
    }

    #[test]
    fn the_fundamental_has_unit_amplitude() {
        let tread = Tread { lug_pitch_m: 0.05, harmonic_decay: 1.5, harmonics: 8 };
        let lugs = LugTables::new(&tread, 3).unwrap();
        // Project one period onto the fundamental: amplitude 1, whatever the phase.
        let n = 4096;
        let (mut c, mut s) = (0.0, 0.0);
        for i in 0..n {
            let u = i as f64 / n as f64;
            let (z, _) = lugs.at(&lugs.tables[0], u * tread.lug_pitch_m);
            c += z * (std::f64::consts::TAU * u).cos();
            s += z * (std::f64::consts::TAU * u).sin();
        }
        let amplitude = 2.0 * c.hypot(s) / n as f64;
        assert!((amplitude - 1.0).abs() < 1e-3, "{amplitude}");
    }
}
