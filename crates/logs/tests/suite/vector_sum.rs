//! A log's ISO 2631-1 vector sum over three columns: each window's total against the root sum
//! of squares of its axes' weighted sines, the dose the vertical's, and the columns counted.

use lqri_core::comfort::{WD, WK};
use lqri_core::ratio::RatioConfig;
use lqri_logs::{CsvColumns, analyze_summed};

fn log(tones: [(f64, f64); 3], seconds: usize) -> CsvColumns {
    let times: Vec<f64> = (0..seconds * 100).map(|i| i as f64 / 100.0).collect();
    let column = |(a, f): (f64, f64), base: f64| -> Vec<f64> {
        times.iter().map(|t| base + a * (std::f64::consts::TAU * f * t).sin()).collect()
    };
    CsvColumns {
        source: "three.csv".into(),
        signals: vec![column(tones[0], 0.3), column(tones[1], -0.2), column(tones[2], 9.81)],
        signal_names: vec!["ax".into(), "ay".into(), "az".into()],
        time_s: times,
    }
}

#[test]
fn each_window_gives_the_total_of_its_three_weighted_columns() {
    // Bins of the 1 s window, each column with an offset (a tilted IMU's share of gravity).
    let tones = [(0.6, 2.0), (0.4, 3.0), (0.8, 5.0)];
    let third = [1.0 / 3.0; 3];
    let a = analyze_summed(&log(tones, 6), &third, &RatioConfig::default(), Some(100.0), [1.4, 1.4, 1.0])
        .unwrap();
    let r = std::f64::consts::FRAC_1_SQRT_2;
    let [(ax, fx), (ay, fy), (az, fz)] = tones;
    let want = ((1.4 * ax * WD.magnitude(fx) * r).powi(2)
        + (1.4 * ay * WD.magnitude(fy) * r).powi(2)
        + (az * WK.magnitude(fz) * r).powi(2))
    .sqrt();
    assert_eq!(a.windows.len(), 6);
    for w in &a.windows {
        let got = w.aw_mps2.unwrap();
        assert!((got - want).abs() < 1e-9 * want, "{got} against {want}");
    }
    // The dose is the vertical's: Wk's sine alone over 6 s.
    let b = az * WK.magnitude(fz);
    let vdv = (0.375 * b.powi(4) * 6.0).powf(0.25);
    assert!((a.exposure.unwrap().vdv() - vdv).abs() < 1e-9 * vdv);
}

#[test]
fn the_vector_sum_needs_three_columns_and_factors_in_range() {
    let mut two = log([(0.6, 2.0), (0.4, 3.0), (0.8, 5.0)], 3);
    two.signals.pop();
    two.signal_names.pop();
    let e = analyze_summed(&two, &[0.5, 0.5], &RatioConfig::default(), Some(100.0), [1.0; 3]).unwrap_err();
    assert!(e.to_string().contains("three, in the order x, y, z"), "{e}");
    let three = log([(0.6, 2.0), (0.4, 3.0), (0.8, 5.0)], 3);
    let e = analyze_summed(&three, &[1.0 / 3.0; 3], &RatioConfig::default(), Some(100.0), [1.0, 3.0, 1.0])
        .unwrap_err();
    assert!(e.to_string().contains("aw_factors"), "{e}");
}
