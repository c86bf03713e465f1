//! The simulator's physics against closed forms: ISO 8608 spectra, the body's transfer
//! function, the IMU at rest, the ratio's growth with speed, and determinism.
// A test file: clippy.toml lets tests unwrap and index, and this marks its helpers as tests
// too (clippy counts only `#[test]` functions and `cfg(test)` items: rust-clippy#13981).
#![cfg(test)]

use lqri_core::Mode;
use lqri_sim::constant::{CurveSettings, constant_speed_run};
use lqri_sim::scenario::{SurfaceRef, VehicleRef};
use lqri_sim::terrain::{IsoClass, RoadProfile, Roughness, Side, Surface};
use lqri_sim::vehicle::{BodyInput, BodyModel, BodyState, Contact, VehicleParams};
use lqri_sim::{Scenario, simulate};
use lqri_testing::assert_close;
use realfft::RealFftPlanner;
use std::f64::consts::TAU;

/// Welch estimate of the one-sided PSD (m³ per cycle/m) of `z` sampled every `dx` m.
fn welch(z: &[f64], dx: f64, segment: usize) -> Vec<(f64, f64)> {
    let fft = RealFftPlanner::<f64>::new().plan_fft_forward(segment);
    let w: Vec<f64> = (0..segment).map(|i| 0.5 - 0.5 * (TAU * i as f64 / segment as f64).cos()).collect();
    let norm: f64 = w.iter().map(|v| v * v).sum::<f64>() / dx;
    let mut acc = vec![0.0; segment / 2 + 1];
    let mut count = 0;
    let mut start = 0;
    while start + segment <= z.len() {
        let seg = &z[start..start + segment];
        let mean = seg.iter().sum::<f64>() / segment as f64;
        let mut input: Vec<f64> = seg.iter().zip(&w).map(|(v, w)| (v - mean) * w).collect();
        let mut out = fft.make_output_vec();
        fft.process(&mut input, &mut out).unwrap();
        for (a, c) in acc.iter_mut().zip(&out) {
            *a += 2.0 * c.norm_sqr() / norm;
        }
        count += 1;
        start += segment / 2;
    }
    acc.iter()
        .enumerate()
        .skip(1)
        .map(|(k, a)| (k as f64 / (segment as f64 * dx), a / count as f64))
        .collect()
}

#[test]
fn terrain_spectrum_matches_iso_8608_level_and_slope() {
    for class in [IsoClass::B, IsoClass::D] {
        let surface = Surface {
            name: "iso".into(),
            roughness: Roughness::iso(class),
            features: vec![],
            lug_relief_m: 0.0,
        };
        let profile = RoadProfile::generate(&[(0.0, surface)], 400.0, 0.005, 0.0, 7).unwrap();
        let psd = welch(profile.samples(Side::Left), profile.dx_m(), 4096);
        // Band 0.5–20 cycles/m: well inside the grid's resolution and Nyquist (100 cycles/m).
        let band: Vec<(f64, f64)> = psd.into_iter().filter(|(n, _)| (0.5..=20.0).contains(n)).collect();
        let (xs, ys): (Vec<f64>, Vec<f64>) = band.iter().map(|(n, g)| (n.ln(), g.ln())).unzip();
        let (mx, my) = (xs.iter().sum::<f64>() / xs.len() as f64, ys.iter().sum::<f64>() / ys.len() as f64);
        let slope = xs.iter().zip(&ys).map(|(x, y)| (x - mx) * (y - my)).sum::<f64>()
            / xs.iter().map(|x| (x - mx).powi(2)).sum::<f64>();
        // Level: the fitted line at n0 = 0.1 cycles/m against ISO's G_d(n0).
        let level = (my + slope * (0.1f64.ln() - mx)).exp();
        let ratio = level / class.gd_n0_m3();
        assert!((slope + 2.0).abs() < 0.1, "class {class:?}: slope {slope}");
        assert!((0.75..1.33).contains(&ratio), "class {class:?}: level {level:e} vs {:e}", class.gd_n0_m3());
    }
}

#[test]
fn body_heave_matches_its_transfer_function() {
    // Both axles driven in phase: pure heave, H(s) = (2cs + 2k) / (ms² + 2cs + 2k) for z/u.
    let v = VehicleParams::jackal();
    let dt = 1e-3;
    let body = BodyModel::new(&v, dt).unwrap();
    let (m, k, c) = (v.mass_kg, v.axle_stiffness_n_per_m, v.axle_damping_ns_per_m);
    for f in [2.0, 8.0, v.heave_frequency_hz(), 25.0, 40.0] {
        let w = TAU * f;
        let amp = 1e-4; // small enough that no wheel lifts
        let input = |t: f64| {
            let (s, co) = (w * t).sin_cos();
            BodyInput::new(amp * s, amp * w * co, amp * s, amp * w * co, 0.0)
        };
        let mut x = BodyState::zeros();
        let mut contact = Contact::BOTH;
        let mut peak: f64 = 0.0;
        let steps = (4.0 / dt) as usize;
        for i in 0..steps {
            let step = body.step(&x, contact, &input(i as f64 * dt), &input((i + 1) as f64 * dt));
            (x, contact) = (step.x, step.contact);
            if i > steps / 2 {
                peak = peak.max(step.z_dd_mps2.abs());
            }
        }
        let num = (2.0 * k).hypot(2.0 * c * w);
        let den = (2.0 * k - m * w * w).hypot(2.0 * c * w);
        let want = amp * w * w * num / den;
        assert_close!(peak / want, 1.0, 0.02, "{f} Hz: |z̈| {peak} vs {want}");
    }
}

#[test]
fn imu_at_rest_reads_gravity_plus_noise() {
    let mut s = Scenario::paper("rest", &[(0.0, "concrete")], Mode::ClosedLoop, 4.0, 3);
    s.controller.tracking.waypoints = vec![];
    s.after_arrival_s = 20.0;
    let run = simulate(&s.resolve().unwrap()).unwrap();
    let v = VehicleParams::jackal();
    let az: Vec<f64> = run.rows.iter().map(|r| r.az_mps2).collect();
    let mean = az.iter().sum::<f64>() / az.len() as f64;
    let sd = (az.iter().map(|a| (a - mean).powi(2)).sum::<f64>() / az.len() as f64).sqrt();
    assert_close!(mean, 9.80665, 4.0 * v.imu.bias_std_mps2, "mean {mean}");
    assert_close!(sd / v.imu.noise_std_mps2, 1.0, 0.15, "sd {sd}");
    assert!(run.rows.iter().all(|r| r.speed_mps == 0.0));
    // At rest the ratio is gravity's DC plus noise: essentially zero.
    assert!(run.windows.iter().all(|w| w.r < 1e-3));
}

#[test]
fn ratio_grows_with_speed_on_every_preset() {
    let settings = CurveSettings { duration_s: 30.0, ..CurveSettings::default() };
    for name in ["concrete", "grass", "mulch", "iso-b", "iso-c", "iso-d"] {
        let r: Vec<f64> = [0.3, 0.6, 1.0, 1.6]
            .iter()
            .map(|&v| {
                let (run, settle_s) = constant_speed_run(
                    &VehicleRef::Preset("jackal".into()),
                    &SurfaceRef::Preset(name.into()),
                    v,
                    &settings,
                )
                .unwrap();
                lqri_core::stats::median(run.windows.iter().filter(|w| w.t_s > settle_s + 1.0).map(|w| w.r))
            })
            .collect();
        assert!(r.windows(2).all(|w| w[1] > w[0]), "{name}: {r:?}");
    }
}

#[test]
fn same_seed_same_run_other_seed_other_run() {
    let scenario = Scenario::paper("det", &[(0.0, "concrete"), (7.5, "mulch")], Mode::ClosedLoop, 2.0, 11);
    let a = simulate(&scenario.resolve().unwrap()).unwrap();
    let b = simulate(&scenario.resolve().unwrap()).unwrap();
    assert_eq!(a, b);
    let other = Scenario { seed: 12, ..scenario };
    assert_ne!(a.windows, simulate(&other.resolve().unwrap()).unwrap().windows);
}

#[test]
fn scenario_toml_round_trips_and_is_validated() {
    let s = Scenario::paper("rt", &[(0.0, "concrete"), (7.5, "mulch")], Mode::OpenLoop, 2.0, 5);
    let text = s.to_commented_toml().unwrap();
    let back: Scenario = toml::from_str(&text).unwrap();
    assert_eq!(back, s);
    let mut bad = s.clone();
    bad.controller.ratio.fs_hz = 100.0;
    bad.controller.ratio.f_threshold_hz = 5.0;
    let e = bad.resolve().unwrap_err().to_string();
    assert!(e.contains("controller.ratio.fs_hz") && e.contains("vehicle.imu.rate_hz = 60"), "{e}");
    let mut bad = s;
    bad.terrain[1].from_m = -1.0;
    assert!(bad.resolve().unwrap_err().to_string().contains("terrain[1].from_m"));
}

/// A Husky with a noiseless IMU, driven straight at 1 m/s from rest on `surface` for `seconds`.
fn noiseless_husky_run(vehicle: VehicleParams, surface: Surface, seconds: f64) -> Vec<lqri_sim::ImuRecord> {
    let mut v = vehicle;
    v.imu.noise_std_mps2 = 0.0;
    v.imu.bias_std_mps2 = 0.0;
    let mut settings = CurveSettings { duration_s: seconds, seed: 4, ..CurveSettings::default() };
    settings.controller.ratio.fs_hz = v.imu.rate_hz;
    let (run, _) =
        constant_speed_run(&VehicleRef::Params(Box::new(v)), &SurfaceRef::Inline(surface), 1.0, &settings)
            .unwrap();
    run.imu
}

fn smooth() -> Surface {
    Surface {
        name: "smooth".into(),
        roughness: Roughness { class: None, gd_n0_m3: Some(1e-12), waviness: 2.0 },
        features: vec![],
        lug_relief_m: 0.0,
    }
}

#[test]
fn an_accelerating_body_squats_and_its_imu_reads_gravity_along_its_raised_nose() {
    // At the wheels' 2 m/s² limit the body pitches nose up by m·h·a_x / (2k·a²): its IMU's x
    // reads the acceleration plus g·sin φ. (It had read minus: the sign of gravity's share.)
    let v = VehicleParams::husky();
    let (a, k) = (v.wheelbase_m / 2.0, v.axle_stiffness_n_per_m);
    let phi = v.mass_kg * v.cg_height_m * v.wheel_accel_limit_mps2 / (2.0 * k * a * a);
    let imu = noiseless_husky_run(v.clone(), smooth(), 1.0);
    // Past the pitch mode's transient, before the lag takes over from the acceleration limit.
    let ramp: Vec<f64> =
        imu.iter().filter(|s| (0.15..0.25).contains(&s.t_s)).map(|s| s.accel_mps2[0]).collect();
    assert!(ramp.len() >= 8);
    for x in ramp {
        assert_close!(x, v.wheel_accel_limit_mps2 + 9.80665 * phi, 0.1 * 9.80665 * phi);
    }
}

#[test]
fn the_tracks_difference_rolls_the_body_and_leaves_heave_as_it_was() {
    let rough = Surface {
        roughness: Roughness { class: Some(IsoClass::C), gd_n0_m3: None, waviness: 2.0 },
        ..smooth()
    };
    let rolling = VehicleParams { imu_height_m: 0.2, ..VehicleParams::husky() };
    let rigid = VehicleParams { roll_inertia_kgm2: 0.0, ..rolling.clone() };
    let (with, without) =
        (noiseless_husky_run(rolling, rough.clone(), 10.0), noiseless_husky_run(rigid, rough, 10.0));
    let steady = |imu: &[lqri_sim::ImuRecord], axis: usize| -> Vec<f64> {
        imu.iter().filter(|s| s.t_s > 2.0).map(|s| s.accel_mps2[axis]).collect()
    };
    // Driving straight, a body that does not roll feels nothing sideways; one that rolls does.
    assert!(steady(&without, 1).iter().all(|&y| y == 0.0));
    let rms = |v: &[f64]| (v.iter().map(|a| a * a).sum::<f64>() / v.len() as f64).sqrt();
    assert!(rms(&steady(&with, 1)) > 0.05, "{}", rms(&steady(&with, 1)));
    assert!(with.iter().any(|s| s.gyro_radps[0] != 0.0) && without.iter().all(|s| s.gyro_radps[0] == 0.0));
    // Roll is apart from heave and pitch: z is the same sample for sample.
    assert_eq!(steady(&with, 2), steady(&without, 2));
    // Signs, against the gyro's roll rate ψ̇ (left side up): an IMU 0.2 m above the centre of
    // mass swings to the right as the left side rises (y ≈ −h·ψ̈ at the 16 Hz roll mode); one
    // at its height reads gravity's share across the roll (dy/dt = g·ψ̇).
    let correlation = |a: &[f64], b: &[f64]| {
        let dot = |p: &[f64], q: &[f64]| p.iter().zip(q).map(|(x, y)| x * y).sum::<f64>();
        dot(a, b) / (dot(a, a) * dot(b, b)).sqrt()
    };
    let derivative =
        |v: &[f64], dt: f64| -> Vec<f64> { v.windows(3).map(|w| (w[2] - w[0]) / (2.0 * dt)).collect() };
    let dt = 0.01;
    let rate: Vec<f64> = with.iter().filter(|s| s.t_s > 2.0).map(|s| s.gyro_radps[0]).collect();
    let swing: Vec<f64> = derivative(&rate, dt).iter().map(|a| -0.2 * a).collect();
    assert!(correlation(&steady(&with, 1)[1..rate.len() - 1], &swing) > 0.9);
    let level = VehicleParams { imu_height_m: 0.0, ..VehicleParams::husky() };
    let at_cg = noiseless_husky_run(
        level,
        Surface {
            roughness: Roughness { class: Some(IsoClass::C), gd_n0_m3: None, waviness: 2.0 },
            ..smooth()
        },
        10.0,
    );
    let tilt: Vec<f64> = at_cg.iter().filter(|s| s.t_s > 2.0).map(|s| 9.80665 * s.gyro_radps[0]).collect();
    assert!(correlation(&derivative(&steady(&at_cg, 1), dt), &tilt[1..tilt.len() - 1]) > 0.9);
}

#[test]
fn the_imu_saturates_at_its_full_scale() {
    // As an accelerometer does, so that the controller's range check sees a saturated window
    // (a reading beyond the range is no measurement to it and is dropped).
    let mut v = VehicleParams::husky();
    v.imu.range_mps2 = 12.0;
    let rough = Surface {
        roughness: Roughness { class: Some(IsoClass::C), gd_n0_m3: None, waviness: 2.0 },
        ..smooth()
    };
    let imu = noiseless_husky_run(v, rough, 10.0);
    let z: Vec<f64> = imu.iter().map(|s| s.accel_mps2[2]).collect();
    assert!(z.iter().all(|a| a.abs() <= 12.0));
    assert!(z.iter().filter(|&&a| a == 12.0).count() > 10, "the ground shakes it beyond 12 m/s²");
}
