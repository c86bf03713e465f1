//! ISO 2631-1's vector sum over three axes as the controller's measure: each window's total
//! against the root sum of squares of its axes' weighted sines, and its settings checked by
//! name.

use lqri_core::comfort::axes::HEALTH_FACTORS;
use lqri_core::comfort::{AwAxes, WD, WK};
use lqri_core::config::{Axis, SignalConfig};
use lqri_core::{ControllerConfig, LqriController, Measure, WindowEnd};

/// `a_w` over x, y and z at 100 Hz, set point 0.5 m/s², with `factors`.
fn summing(factors: [f64; 3]) -> ControllerConfig {
    let mut c = ControllerConfig::default();
    c.ratio.measure = Measure::Iso2631;
    c.ratio.aw_axes = AwAxes::VectorSum;
    c.ratio.aw_factors = factors;
    c.ratio.fs_hz = 100.0;
    c.regulator.r0 = 0.5;
    let third = 1.0 / 3.0;
    c.imu.signals =
        [Axis::Z, Axis::X, Axis::Y].into_iter().map(|axis| SignalConfig { axis, weight: third }).collect();
    c
}

#[test]
fn each_window_gives_the_total_of_its_three_weighted_axes() {
    // Surge 0.6 m/s² at 2 Hz, sway 0.4 at 3 Hz, heave 0.8 at 5 Hz on gravity (bins of the
    // 1 s window, so that each is periodic in it).
    let tones = [(0.6, 2.0), (0.4, 3.0), (0.8, 5.0)];
    let mut ctl = LqriController::new(&summing(HEALTH_FACTORS).validate().unwrap());
    let mut totals = Vec::new();
    for i in 0..400u32 {
        let t = f64::from(i) / 100.0;
        let [x, y, z] = tones.map(|(a, f)| a * (std::f64::consts::TAU * f * t).sin());
        if let Some(WindowEnd::Ratio(av)) = ctl.push_imu(t, [x, y, 9.81 + z]) {
            totals.push(av);
            assert_eq!(ctl.last_aw_mps2(), Some(av), "the status reports the total");
        }
    }
    let r = std::f64::consts::FRAC_1_SQRT_2;
    let [(ax, fx), (ay, fy), (az, fz)] = tones;
    let expected = ((1.4 * ax * WD.magnitude(fx) * r).powi(2)
        + (1.4 * ay * WD.magnitude(fy) * r).powi(2)
        + (az * WK.magnitude(fz) * r).powi(2))
    .sqrt();
    assert_eq!(totals.len(), 4);
    for av in totals {
        assert!((av - expected).abs() < 1e-9 * expected, "{av} against {expected}");
    }
    // The dose stays the vertical's (VDV per axis): Wk's sine alone, over 4 s.
    let b = az * WK.magnitude(fz);
    let vdv = (0.375 * b.powi(4) * 4.0).powf(0.25);
    assert!((ctl.exposure().unwrap().vdv() - vdv).abs() < 1e-9 * vdv);
}

#[test]
fn its_settings_are_checked_by_name() {
    // The vector sum needs x, y and z among the signals.
    let mut c = summing([1.0; 3]);
    c.imu.signals = vec![SignalConfig { axis: Axis::Z, weight: 1.0 }];
    let e = c.validate().unwrap_err();
    assert_eq!(e.field, "imu.signals");
    assert!(e.allowed.contains("x, y and z"), "{e}");
    // Factors from 0.1 to 2.
    for (bad, which) in [
        ([0.0, 1.0, 1.0], "k_x"),
        ([1.0, 2.5, 1.0], "k_y"),
        ([1.0, 1.0, f64::INFINITY], "k_z"),
        ([1.0, 1.0, 5e-324], "k_z"),
        ([0.099, 1.0, 1.0], "k_x"),
    ] {
        let e = summing(bad).validate().unwrap_err();
        assert_eq!(e.field, "ratio.aw_factors", "{e}");
        assert!(e.allowed.contains(which), "{e}");
    }
    assert!(summing([0.1, 2.0, 0.25]).validate().is_ok());
    // Three signals with the vertical a_w alone are refused as before.
    let mut c = summing([1.0; 3]);
    c.ratio.aw_axes = AwAxes::Vertical;
    assert_eq!(c.validate().unwrap_err().field, "imu.signals");
    // With r as the measure, the vector sum is reported beside it and needs the axes too.
    let mut c = summing([1.0; 3]);
    c.ratio.measure = Measure::Ratio;
    c.regulator.r0 = 0.1;
    assert!(c.validate().is_ok());
    c.imu.signals = vec![SignalConfig { axis: Axis::Z, weight: 1.0 }];
    assert_eq!(c.validate().unwrap_err().field, "imu.signals");
    // The file form names it: the commented TOML round-trips.
    let text = summing(HEALTH_FACTORS).to_commented_toml();
    assert!(
        text.contains("aw_axes = \"vector-sum\"") && text.contains("aw_factors = [1.4, 1.4, 1.0]"),
        "{text}"
    );
    let back: ControllerConfig = toml::from_str(&text).unwrap();
    assert_eq!(back, summing(HEALTH_FACTORS));
    // Exactly three factors: a fourth is refused, not dropped unread.
    for (factors, len) in [("[1.4, 1.4, 1.0, 9.0]", "length 4"), ("[1.4, 1.4]", "length 2")] {
        let text = text.replace("aw_factors = [1.4, 1.4, 1.0]", &format!("aw_factors = {factors}"));
        let e = toml::from_str::<ControllerConfig>(&text).unwrap_err().to_string();
        assert!(e.contains(len) && e.contains("three factors"), "{e}");
    }
}

#[test]
fn a_meter_takes_an_imu_sample_as_its_configuration_reads_it() {
    // The simulator's constant-speed runs (terrain curves, the benchmark's oracle) and the
    // replay's check give each meter the IMU's three axes: a vector-sum meter sums them, a
    // vertical one reads z alone. Each against the weighted sines' r.m.s.
    use lqri_core::MeasureMeter;
    let tones = [(0.6, 2.0), (0.4, 3.0), (0.8, 5.0)];
    let summed = summing([1.0, 1.0, 1.0]).ratio;
    let vertical = lqri_core::RatioConfig { aw_axes: AwAxes::Vertical, ..summed.clone() };
    let (mut sum, mut z_only) = (MeasureMeter::new(&summed).unwrap(), MeasureMeter::new(&vertical).unwrap());
    let r = std::f64::consts::FRAC_1_SQRT_2;
    let [(ax, fx), (ay, fy), (az, fz)] = tones;
    let heave = az * WK.magnitude(fz) * r;
    let total =
        ((ax * WD.magnitude(fx) * r).powi(2) + (ay * WD.magnitude(fy) * r).powi(2) + heave.powi(2)).sqrt();
    let mut windows = 0;
    for i in 0..300u32 {
        let t = f64::from(i) / 100.0;
        let [x, y, h] = tones.map(|(a, f)| a * (std::f64::consts::TAU * f * t).sin());
        let sample = [x, y, 9.81 + h];
        match (sum.push_accel(sample), z_only.push_accel(sample)) {
            (Some(WindowEnd::Ratio(s)), Some(WindowEnd::Ratio(v))) => {
                windows += 1;
                assert!((v - heave).abs() < 1e-9 * heave, "{v} against {heave}");
                assert!((s - total).abs() < 1e-9 * total, "{s} against {total}");
            }
            (None, None) => {}
            other => panic!("the two meters part at sample {i}: {other:?}"),
        }
    }
    assert_eq!(windows, 3);
}
