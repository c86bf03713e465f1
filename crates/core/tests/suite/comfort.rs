//! The ISO 2631-1 weightings against published values: ISO 8041's reference values and its
//! design-goal table (four figures), ISO 2631-1's Table 3 (three figures); a window's `a_w`
//! against Parseval.

use lqri_core::comfort::{AwMeter, WD, WK};

/// ISO 2631-1:1997, Table 3: the weighting factors ×1000 at the one-third-octave band centres
/// −3 … 19 (nominal 0.5 … 80 Hz), which the table gives at the bands' exact frequencies
/// 10^(x/10) Hz, to three significant figures. Transcriptions differ at Wd's 10 Hz (202 and
/// 212); Annex A's formulas give 201.7, so 202 is taken.
const TABLE_3: [(i32, f64, f64); 23] = [
    (-3, 418.0, 853.0),
    (-2, 459.0, 944.0),
    (-1, 477.0, 992.0),
    (0, 482.0, 1011.0),
    (1, 484.0, 1008.0),
    (2, 494.0, 968.0),
    (3, 531.0, 890.0),
    (4, 631.0, 776.0),
    (5, 804.0, 642.0),
    (6, 967.0, 512.0),
    (7, 1039.0, 409.0),
    (8, 1054.0, 323.0),
    (9, 1036.0, 253.0),
    (10, 988.0, 202.0),
    (11, 902.0, 161.0),
    (12, 768.0, 125.0),
    (13, 636.0, 100.0),
    (14, 513.0, 80.0),
    (15, 405.0, 63.2),
    (16, 314.0, 49.4),
    (17, 246.0, 38.8),
    (18, 186.0, 29.5),
    (19, 132.0, 21.1),
];

#[test]
fn the_weightings_meet_iso_8041s_reference_value_to_four_figures() {
    // ISO 8041 gives each weighting's value at its reference frequency, 100 rad/s (15.915 Hz)
    // for the whole-body ones: Wd 0.1261 (as quoted by instrument makers, e.g. ZETLAB's list of
    // weighting functions). Half a unit in the fourth figure is 0.04 %.
    let f = 100.0 / (2.0 * std::f64::consts::PI);
    assert!((WD.magnitude(f) - 0.1261).abs() < 0.00005, "Wd {}", WD.magnitude(f));
    // Wk's, by the same formulas: 0.7718.
    assert!((WK.magnitude(f) - 0.7718).abs() < 0.00005, "Wk {}", WK.magnitude(f));
}

/// ISO 8041-1:2017, Annex B, Tables B.8 (Wk) and B.3 (Wd): the design-goal weighting factors at
/// the one-third-octave bands −10 … 20, at their exact frequencies 10^(n/10) Hz (0.1 … 100 Hz),
/// to four significant figures. As transcribed in the `phonometry` project's reference data
/// (jmrplens/phonometry on GitHub, `ISO8041_1_ANNEX_B_FACTORS`), which checked each row against
/// the tables' own dB column.
const ISO_8041_ANNEX_B: [(i32, f64, f64); 31] = [
    (-10, 0.03121, 0.06242),
    (-9, 0.04931, 0.09867),
    (-8, 0.07756, 0.1553),
    (-7, 0.1207, 0.242),
    (-6, 0.1832, 0.3682),
    (-5, 0.2644, 0.533),
    (-4, 0.3504, 0.7097),
    (-3, 0.4188, 0.854),
    (-2, 0.4588, 0.9443),
    (-1, 0.4767, 0.9914),
    (0, 0.4825, 1.011),
    (1, 0.4846, 1.007),
    (2, 0.4935, 0.9707),
    (3, 0.5308, 0.8913),
    (4, 0.6335, 0.7733),
    (5, 0.8071, 0.6398),
    (6, 0.9648, 0.5143),
    (7, 1.039, 0.4081),
    (8, 1.054, 0.3226),
    (9, 1.037, 0.255),
    (10, 0.9884, 0.2017),
    (11, 0.8989, 0.1597),
    (12, 0.7743, 0.1266),
    (13, 0.6373, 0.1004),
    (14, 0.5103, 0.07958),
    (15, 0.4031, 0.06299),
    (16, 0.316, 0.04965),
    (17, 0.2451, 0.03872),
    (18, 0.1857, 0.02946),
    (19, 0.1339, 0.0213),
    (20, 0.08873, 0.01414),
];

#[test]
fn the_weightings_meet_iso_8041s_design_goal_table_to_a_tenth_of_a_percent() {
    // The bar is 0.1 % at every tabulated frequency from 0.1 to 100 Hz. Each row must
    // also round to the table's four figures: within half a unit of its last digit (a few
    // rows print three, their trailing zero dropped; 0.242 is 0.2420).
    let half_unit = |v: f64| 0.5 * 10f64.powf(v.log10().floor() - 3.0) * (1.0 + 1e-9);
    let (mut worst_k, mut worst_d) = (0.0f64, 0.0f64);
    for (n, wk, wd) in ISO_8041_ANNEX_B {
        let f = 10f64.powf(f64::from(n) / 10.0);
        let (k, d) = (WK.magnitude(f), WD.magnitude(f));
        assert!((k - wk).abs() <= half_unit(wk), "Wk at band {n} ({f:.4} Hz): {k} against {wk}");
        assert!((d - wd).abs() <= half_unit(wd), "Wd at band {n} ({f:.4} Hz): {d} against {wd}");
        (worst_k, worst_d) = (worst_k.max((k / wk - 1.0).abs()), worst_d.max((d / wd - 1.0).abs()));
    }
    // Measured: 0.034 % (Wk, 6.31 Hz) and 0.027 % (Wd) at worst.
    assert!(worst_k < 1e-3 && worst_d < 1e-3, "worst Wk {worst_k}, Wd {worst_d}");
}

#[test]
fn the_weightings_follow_iso_2631s_table_3() {
    // Table 3 is rounded to three figures and, at a few bands, departs from Annex A's formulas
    // by more than its rounding: at most 1.42 % for Wk (79.4 Hz; 0.82 % at 15.8 Hz) and 1.29 %
    // for Wd (15.8 Hz), measured. The formulas are what ISO 8041 specifies for instruments
    // (the tests above, to ISO 8041-1's design-goal table within 0.1 %).
    let (mut worst_k, mut worst_d) = (0.0f64, 0.0f64);
    for (x, wk, wd) in TABLE_3 {
        let f = 10f64.powf(f64::from(x) / 10.0);
        worst_k = worst_k.max((1000.0 * WK.magnitude(f) / wk - 1.0).abs());
        worst_d = worst_d.max((1000.0 * WD.magnitude(f) / wd - 1.0).abs());
    }
    assert!(worst_k < 0.0145, "Wk off Table 3 by {worst_k}");
    assert!(worst_d < 0.0132, "Wd off Table 3 by {worst_d}");
}

#[test]
fn a_window_of_mixed_tones_has_the_rms_of_its_weighted_parts() {
    // Parseval: tones at bin frequencies add in power, each weighted by its |W(f)|.
    let (fs, n) = (100.0, 100);
    let mut meter = AwMeter::new(fs, n, WK).unwrap();
    let tones = [(0.3, 2.0), (0.5, 6.0), (0.2, 17.0), (0.1, 40.0)];
    let window: Vec<f64> = (0..n)
        .map(|i| {
            let t = i as f64 / fs;
            9.81 + tones.iter().map(|(a, f)| a * (2.0 * std::f64::consts::PI * f * t).cos()).sum::<f64>()
        })
        .collect();
    let want = tones.iter().map(|(a, f)| (a * WK.magnitude(*f)).powi(2) / 2.0).sum::<f64>().sqrt();
    let got = meter.measure(&window).unwrap();
    assert!((got / want - 1.0).abs() < 1e-9, "{got} vs {want}");
}

/// A controller whose windows give `a_w` (ISO 2631-1, Wk), set point 0.5 m/s², 100 Hz.
fn aw_controller() -> lqri_core::LqriController {
    let mut c = lqri_core::ControllerConfig::default();
    c.ratio.measure = lqri_core::Measure::Iso2631;
    c.ratio.fs_hz = 100.0;
    c.regulator.r0 = 0.5;
    lqri_core::LqriController::new(&c.validate().unwrap())
}

#[test]
fn the_controller_regulates_a_w_of_its_windows_and_keeps_the_dose() {
    // A 4 Hz sine of 0.8 m/s² on gravity, 100 Hz: each window's measure is 0.8·|Wk(4)|/√2.
    let (amplitude, f) = (0.8, 4.0);
    let expected = amplitude * WK.magnitude(f) / std::f64::consts::SQRT_2;
    let mut ctl = aw_controller();
    let mut measured = Vec::new();
    for i in 0..500u32 {
        let t = f64::from(i) / 100.0;
        let az = 9.81 + amplitude * (std::f64::consts::TAU * f * t).sin();
        if let Some(lqri_core::WindowEnd::Ratio(aw)) = ctl.push_imu(t, [0.0, 0.0, az]) {
            measured.push(aw);
        }
    }
    assert_eq!(measured.len(), 5);
    for aw in &measured {
        assert!((aw - expected).abs() < 1e-9, "{aw} against {expected}");
    }
    // a_w = 0.78 > 0.5: the regulator reads it against r0 in m/s² and lowers the limit.
    assert!(expected > 0.5 && ctl.target_limit_mps() < 1.0, "{}", ctl.target_limit_mps());
    // VDV over 5 s of a weighted sine of amplitude B: (∫ B⁴ sin⁴ dt)^¼ = (3/8·B⁴·5)^¼.
    let b = amplitude * WK.magnitude(f);
    let vdv = (0.375 * b.powi(4) * 5.0).powf(0.25);
    let exposure = ctl.exposure().unwrap();
    assert!((exposure.vdv() - vdv).abs() < 1e-9 * vdv, "{} against {vdv}", exposure.vdv());
    assert!((exposure.mtvv_mps2().unwrap() - expected).abs() < 1e-9);
}

/// The 4 Hz sine of 0.8 m/s² the dose tests play: its weighted amplitude `b`.
const SINE: (f64, f64) = (0.8, 4.0);

/// `samples` at 100 Hz into an `a_w` controller, `accel(i, sine)` each (the sine's value at
/// sample `i`): the controller, and each window's `a_w` and the VDV after it.
fn dose_run(
    samples: u32,
    accel: impl Fn(u32, f64) -> [f64; 3],
) -> (lqri_core::LqriController, Vec<(Option<f64>, f64)>) {
    let (amplitude, f) = SINE;
    let mut ctl = aw_controller();
    let mut last = Vec::new();
    for i in 0..samples {
        let t = f64::from(i) / 100.0;
        let sine = amplitude * (std::f64::consts::TAU * f * t).sin();
        if ctl.push_imu(t, accel(i, sine)).is_some() {
            last.push((ctl.last_aw_mps2(), ctl.exposure().unwrap().vdv()));
        }
    }
    (ctl, last)
}

/// The sine's VDV over `seconds`: (∫ b⁴ sin⁴ dt)^¼ = (3/8·b⁴·seconds)^¼.
fn sine_vdv(seconds: f64) -> f64 {
    (0.375 * (SINE.0 * WK.magnitude(SINE.1)).powi(4) * seconds).powf(0.25)
}

/// The run's MTVV is the sine's r.m.s.: nothing refused entered it.
fn assert_mtvv_is_the_sines(ctl: &lqri_core::LqriController) {
    let mtvv = ctl.exposure().unwrap().mtvv_mps2().unwrap();
    let rms = SINE.0 * WK.magnitude(SINE.1) / std::f64::consts::SQRT_2;
    assert!((mtvv - rms).abs() < 1e-9, "MTVV {mtvv}");
}

#[test]
fn windows_the_imu_checks_refuse_stay_out_of_the_dose() {
    // 2 s of a 4 Hz sine on gravity, then 3 s of the same sine with spikes that lift the
    // window's mean z to 15 m/s² (gravity contradicted), then 3 s of a stuck z, then the sine.
    let (ctl, last) = dose_run(1000, |i, sine| {
        let az = match i {
            200..500 if i % 20 == 0 => 120.0,
            200..500 => 15.0 + sine,
            500..800 => 9.81,
            _ => 9.81 + sine,
        };
        [0.0, 0.0, az]
    });
    assert_eq!(last.len(), 10);
    // The refused windows give no a_w and add nothing to the dose.
    for (k, (aw, vdv)) in last.iter().enumerate() {
        match k {
            0 | 1 => {
                assert!(aw.is_some() && (vdv - sine_vdv(k as f64 + 1.0)).abs() < 1e-9, "{k}: {aw:?} {vdv}")
            }
            2..8 => assert!(aw.is_none() && (vdv - sine_vdv(2.0)).abs() < 1e-9, "{k}: {aw:?} {vdv}"),
            // The sine again: its seconds add on to the first two.
            _ => {
                let good = k as f64 - 5.0;
                assert!(
                    aw.is_some() && (vdv - sine_vdv(good)).abs() < 1e-9,
                    "{k}: {aw:?} {vdv} against {}",
                    sine_vdv(good)
                );
            }
        }
    }
    // The spikes never entered the largest running r.m.s.
    assert_mtvv_is_the_sines(&ctl);
}

#[test]
fn a_window_in_which_the_imu_turned_stays_out_of_the_dose() {
    // 2 s of a 4 Hz sine on gravity; at 2.5 s gravity moves to x (the IMU turned, or its
    // frame changed) for good. The window from 2 to 3 s is half each: its mean z (about g/2)
    // passed the check, and the step in it read as "extremely uncomfortable" for the rest of
    // the run's MTVV.
    let (ctl, last) =
        dose_run(500, |i, sine| if i < 250 { [0.0, 0.0, 9.81 + sine] } else { [9.81, 0.0, sine] });
    assert_eq!(last.len(), 5);
    for (k, (aw, vdv)) in last.iter().enumerate().skip(2) {
        assert!(aw.is_none() && (vdv - sine_vdv(2.0)).abs() < 1e-9, "{k}: {aw:?} {vdv}");
    }
    assert_mtvv_is_the_sines(&ctl);
    assert!(ctl.gravity_fault().and_then(|g| g.horizontal).is_some());
}

#[test]
fn a_w_settings_are_checked_by_name_and_a_slow_imu_is_warned_of() {
    let mut c = lqri_core::ControllerConfig::default();
    c.ratio.measure = lqri_core::Measure::Iso2631;
    // r0 in m/s² with a_w: 2 m/s² passes, where the ratio's (0, 1) would refuse it.
    c.regulator.r0 = 2.0;
    assert!(c.validate().is_ok());
    c.regulator.r0 = 20.0;
    let e = c.validate().unwrap_err();
    assert_eq!(e.field, "regulator.r0");
    assert!(e.allowed.contains("[0.01, 10] m/s²"), "{e}");
    c.regulator.r0 = 0.5;
    c.imu.signals.push(lqri_core::config::SignalConfig { axis: lqri_core::config::Axis::X, weight: 0.5 });
    c.imu.signals[0].weight = 0.5;
    let e = c.validate().unwrap_err();
    assert_eq!(e.field, "imu.signals");
    assert!(e.allowed.contains("one signal on z"), "{e}");
    // One signal, but forward: Wk is the vertical weighting.
    c.imu.signals = vec![lqri_core::config::SignalConfig { axis: lqri_core::config::Axis::X, weight: 1.0 }];
    assert!(c.validate().unwrap_err().to_string().contains("imu.signals = [x]"));
    // The paper's law integrates ki·(r0 − r): its gain is in m/s per unit of r.
    let mut c = lqri_core::ControllerConfig::default();
    c.ratio.measure = lqri_core::Measure::Iso2631;
    c.regulator.r0 = 0.5;
    c.regulator.law = lqri_core::regulator::RegulatorLaw::Paper;
    c.regulator.v_min_mps = 0.05;
    assert_eq!(c.validate().unwrap_err().field, "regulator.law");
    let mut c = lqri_core::ControllerConfig::default();
    c.ratio.measure = lqri_core::Measure::Iso2631;
    c.regulator.r0 = 0.5;
    c.ratio.window = lqri_core::ratio::WindowFunction::Hann;
    assert_eq!(c.validate().unwrap_err().field, "ratio.window");
    // The ratio keeps its own range.
    let mut c = lqri_core::ControllerConfig::default();
    c.regulator.r0 = 2.0;
    assert!(c.validate().unwrap_err().allowed.contains("(0, 1)"));
    // A 60 Hz IMU sees Wk's band up to 30 Hz only; 200 Hz sees all of it; r needs no warning.
    let w = lqri_core::Measure::Iso2631.band_warning(60.0).unwrap();
    assert!(w.contains("Nyquist limit of 30 Hz leaves out 30-100 Hz") && w.contains("may read high"), "{w}");
    assert!(lqri_core::Measure::Iso2631.band_warning(200.0).is_none());
    assert!(lqri_core::Measure::Ratio.band_warning(60.0).is_none());
    // The ratio's default set point left in place with a_w is said; a set point in m/s² is not.
    let w = lqri_core::Measure::Iso2631.set_point_warning(0.1).unwrap();
    assert!(w.contains("0.1 m/s^2") && w.contains("ratio's default"), "{w}");
    assert!(lqri_core::Measure::Iso2631.set_point_warning(0.5).is_none());
    assert!(lqri_core::Measure::Ratio.set_point_warning(0.1).is_none());
}
