//! The replay plant read for ISO 2631-1's vector sum: its vertical is the vertical plant's,
//! sample for sample, and at a recorded speed its totals are the recording's.
#![cfg(test)]

use lqri_core::stats::median;
use lqri_core::{Measure, RatioConfig};
use lqri_replay::validate::played;
use lqri_replay::{RecordedGround, ReplayPlant, builtin};

const K: [f64; 3] = [1.4, 1.4, 1.0];

#[test]
fn reading_x_and_y_leaves_the_vertical_plant_as_it_was() {
    for terrain in ["asphalt", "snow"] {
        let vertical = RecordedGround::from_runs(terrain, &builtin::runs(terrain).unwrap()).unwrap();
        let summed =
            RecordedGround::from_runs_summed(terrain, &builtin::runs_xyz(terrain).unwrap(), K).unwrap();
        // The same windows, speeds and r: the grouping and the curve are z's.
        assert_eq!(vertical.speeds.len(), summed.speeds.len());
        for (a, b) in vertical.speeds.iter().zip(&summed.speeds) {
            assert_eq!((a.speed_mps, &a.ratios, &a.stretches), (b.speed_mps, &b.ratios, &b.stretches));
            assert_eq!(
                b.horizontal.iter().map(Vec::len).collect::<Vec<_>>(),
                b.stretches.iter().map(Vec::len).collect::<Vec<_>>()
            );
            // Each window's total is above its vertical a_w alone (k_z = 1).
            assert!(b.aw_mps2.iter().zip(&a.aw_mps2).all(|(t, z)| t > z), "{terrain}");
        }
        let plant = |g: &RecordedGround| ReplayPlant::new(g, Measure::Ratio, 2.0, 5).unwrap();
        let (mut p, mut q) = (plant(&vertical), plant(&summed));
        assert_eq!((p.aw_factors(), q.aw_factors()), (None, Some(K)));
        // A speed that wanders across the recorded ones: z is the same sample for sample.
        for i in 0..20_000 {
            let v = 0.35 + 0.3 * (f64::from(i) / 900.0).sin();
            let (z, xyz) = (p.sample_xyz(v), q.sample_xyz(v));
            assert_eq!(z[2], xyz[2], "{terrain} at sample {i}");
            assert_eq!((z[0], z[1]), (0.0, 0.0));
        }
    }
}

#[test]
fn at_a_recorded_speed_the_totals_are_the_recordings() {
    for terrain in ["asphalt", "ice", "sandy-loam", "snow"] {
        let g = RecordedGround::from_runs_summed(terrain, &builtin::runs_xyz(terrain).unwrap(), K).unwrap();
        for (i, s) in g.speeds.iter().enumerate() {
            let mut plant =
                ReplayPlant::new(&g, Measure::Iso2631, Measure::Iso2631.default_slope(), 7).unwrap();
            let n = plant.loop_samples(i) / g.window_samples;
            let totals = played(&mut plant, s.speed_mps, n).unwrap();
            // As the vertical plant's check: within two standard errors of a median.
            let sd = lqri_replay::ground::ln_sd(&s.aw_mps2);
            let factor = median(totals.iter().copied()) / median(s.aw_mps2.iter().copied());
            let bound = 2.0 * 1.25 * sd / (s.windows() as f64).sqrt();
            assert!(
                factor.ln().abs() < bound,
                "{terrain} {}: ×{factor} (bound ×{})",
                s.speed_mps,
                bound.exp()
            );
            // And their scatter: joins between stretches add no vibration of their own.
            let played_sd = lqri_replay::ground::ln_sd(&totals);
            assert!((played_sd - sd).abs() < 0.1, "{terrain} {}: scatter {played_sd} vs {sd}", s.speed_mps);
        }
    }
    // The vector sum's meter refuses factors out of range, as the controller does.
    let config = RatioConfig {
        fs_hz: 100.0,
        measure: Measure::Iso2631,
        aw_axes: lqri_core::comfort::AwAxes::VectorSum,
        aw_factors: [1.0, 0.0, 1.0],
        ..RatioConfig::default()
    };
    assert!(lqri_core::MeasureMeter::new(&config).is_err());
}
