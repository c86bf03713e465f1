//! The replay plant against what it is made of: the recordings' own medians and scatter, a
//! synthetic ground whose law is known, and a robot driven on it.
#![cfg(test)]

use lqri_core::stats::median;
use lqri_core::{ControllerConfig, Measure, Mode};
use lqri_fit::RunLog;
use lqri_logs::{CsvColumns, SpeedTrack};
use lqri_replay::validate::{leave_one_out, played};
use lqri_replay::{RecordedGround, ReplayPlant, builtin};

fn ground(terrain: &str) -> RecordedGround {
    RecordedGround::from_runs(terrain, &builtin::runs(terrain).expect("built-in runs")).expect("a ground")
}

#[test]
fn the_builtin_grounds_hold_the_speeds_tune_finds() {
    let speeds = |t: &str| -> Vec<f64> {
        ground(t).speeds.iter().map(|s| (s.speed_mps * 100.0).round() / 100.0).collect()
    };
    assert_eq!(speeds("asphalt"), [0.23, 0.47, 0.79]);
    assert_eq!(speeds("flooring"), [0.23]);
    assert_eq!(speeds("ice"), [0.39, 0.79]);
    assert_eq!(speeds("sandy-loam"), [0.39, 0.55]);
    // Snow's 0.47 m/s stretch is a few windows: too few to be a level.
    let snow = ground("snow");
    assert_eq!(speeds("snow"), [0.39, 0.55]);
    assert_eq!(snow.small.len(), 1);
    assert!(snow.small[0].windows < lqri_replay::ground::MIN_SPEED_WINDOWS);
    assert!((snow.fs_hz - 100.0).abs() < 0.01);
}

#[test]
fn at_a_recorded_speed_the_plant_is_the_recording() {
    for terrain in ["ice", "sandy-loam"] {
        let g = ground(terrain);
        for (i, s) in g.speeds.iter().enumerate() {
            let mut plant = ReplayPlant::new(&g, Measure::Ratio, 2.0, 7).unwrap();
            let n = plant.loop_samples(i) / g.window_samples;
            let played = played(&mut plant, s.speed_mps, n).unwrap();
            // The plant's windows do not fall where the recording's did, and its joins are
            // faded: the median and the scatter are the recording's, not its windows. Within
            // two standard errors of a median (1.25·σ/√n in ln r).
            let factor = median(played.iter().copied()) / s.r_median();
            let bound = 2.0 * 1.25 * s.ln_r_sd() / (s.windows() as f64).sqrt();
            assert!(
                factor.ln().abs() < bound,
                "{terrain} {}: ×{factor} (bound ×{})",
                s.speed_mps,
                bound.exp()
            );
            let sd = lqri_replay::ground::ln_sd(&played);
            assert!((sd - s.ln_r_sd()).abs() < 0.2, "{terrain}: scatter {sd} vs {}", s.ln_r_sd());
        }
    }
}

#[test]
fn over_many_windows_the_plants_median_at_a_recorded_speed_is_the_recordings() {
    // Each loop is scaled by its median as played: over ten laps its windows fall all over it,
    // and their median is the recording's, in the measure the plant follows (before it was
    // scaled by the recording's median, ×0.90–1.13 here).
    for terrain in ["asphalt", "ice", "sandy-loam", "snow"] {
        let g = ground(terrain);
        for measure in [Measure::Ratio, Measure::Iso2631] {
            let slope = measure.default_slope();
            for (i, s) in g.speeds.iter().enumerate() {
                let mut plant = ReplayPlant::new(&g, measure, slope, 11).unwrap();
                let n = 10 * plant.loop_samples(i) / g.window_samples;
                let m = median(played(&mut plant, s.speed_mps, n).unwrap().iter().copied());
                let factor = m / s.median(measure);
                // `a_w` is linear in the vibration, `r` only nearly a power of it.
                let bound = if measure == Measure::Ratio { 0.05 } else { 0.02 };
                assert!((factor - 1.0).abs() < bound, "{terrain} {measure:?} {}: ×{factor}", s.speed_mps);
            }
        }
    }
}

#[test]
fn between_recorded_speeds_the_median_follows_the_curve() {
    let g = ground("ice");
    let mut plant = ReplayPlant::new(&g, Measure::Ratio, 2.0, 3).unwrap();
    for v in [0.3, 0.5, 0.6, 0.7, 0.9] {
        let played = played(&mut plant, v, 120).unwrap();
        let want = plant.curve().ln_at(v).exp();
        let factor = median(played.iter().copied()) / want;
        assert!((0.85..1.18).contains(&factor), "ice at {v}: ×{factor}");
    }
}

#[test]
fn in_a_w_between_and_beyond_recorded_speeds_the_median_follows_a_ws_curve() {
    // a_w is an amplitude: the plant scales by the curve's ratio itself, not its square root
    // (which would put 0.3 m/s ×1.1 above the curve and 0.9 m/s ×0.95 below it here).
    let g = ground("ice");
    let slope = lqri_replay::validate::slope_beyond(&g, &[], Measure::Iso2631).unwrap();
    let mut plant = ReplayPlant::new(&g, Measure::Iso2631, slope, 3).unwrap();
    for v in [0.3, 0.5, 0.6, 0.7, 0.9] {
        let m = median(played(&mut plant, v, 600).unwrap().iter().copied());
        let factor = m / plant.curve().ln_at(v).exp();
        assert!((factor - 1.0).abs() < 0.03, "ice at {v}: ×{factor}");
    }
}

#[test]
fn where_the_plant_moves_to_the_next_recorded_speed_its_median_does_not_step() {
    // Shared asphalt moves from its 0.469 to its 0.787 m/s recordings at 0.607 m/s. A loop's
    // windows fall elsewhere than the recording's did, and a loop scaled by the recording's
    // median kept that error: the plant's median stepped there, ×0.87 against the curve in `r`
    // (600 windows) and in `a_w` 0.636 → 0.557 m/s² (300 windows, following `r`'s curve).
    // Scaled by its own played median, in the measure read.
    let g = ground("asphalt");
    for measure in [Measure::Ratio, Measure::Iso2631] {
        let slope = measure.default_slope();
        let plant = || ReplayPlant::new(&g, measure, slope, 2).unwrap();
        let median_at = |v: f64| median(played(&mut plant(), v, 600).unwrap().iter().copied());
        let (below, above) = (median_at(0.60), median_at(0.62));
        assert_ne!(plant().nearest(0.60), plant().nearest(0.62), "the two speeds play two recordings");
        let curve = (plant().curve().ln_at(0.62) - plant().curve().ln_at(0.60)).exp();
        let step = above / below / curve;
        assert!(step.ln().abs() < 0.05, "{measure:?}: {below} → {above}, the curve ×{curve}: step ×{step}");
    }
}

#[test]
fn the_plant_is_a_function_of_its_seed() {
    let g = ground("sandy-loam");
    let draw = |seed| {
        let mut p = ReplayPlant::new(&g, Measure::Ratio, 2.0, seed).unwrap();
        (0..2000).map(|i| p.sample(0.3 + 1e-4 * f64::from(i))).collect::<Vec<f64>>()
    };
    assert_eq!(draw(5), draw(5));
    assert_ne!(draw(5), draw(6));
}

/// A synthetic run at `v`: a 20 Hz vibration of amplitude `v` m/s² (so `r ∝ v²`) on gravity,
/// 100 Hz, 60 s, straight and steady.
fn synthetic_run(v: f64, name: &str) -> RunLog {
    shaken_run(v, v, name)
}

/// A minute at `v` m/s with a 20 Hz vibration of amplitude `amplitude_mps2`.
fn shaken_run(v: f64, amplitude_mps2: f64, name: &str) -> RunLog {
    let n = 6000;
    let time_s: Vec<f64> = (0..n).map(|i| f64::from(i) / 100.0).collect();
    let az: Vec<f64> = time_s
        .iter()
        .map(|t| {
            9.81 + amplitude_mps2 * (2.0 * std::f64::consts::PI * 20.0 * t).sin()
                + 0.02 * (2.0 * std::f64::consts::PI * 1.3 * t).sin()
        })
        .collect();
    let wheel_t: Vec<f64> = (0..=400).map(|i| f64::from(i) * 0.15).collect();
    RunLog {
        name: name.into(),
        az: CsvColumns { source: name.into(), time_s, signals: vec![az], signal_names: vec!["az".into()] },
        track: SpeedTrack::new(&wheel_t, &vec![v; wheel_t.len()], &vec![0.0; wheel_t.len()]),
    }
}

#[test]
fn a_slope_that_does_not_rise_is_not_taken_beyond_the_recorded_speeds() {
    use lqri_replay::validate::slope_beyond;
    // Vibration that falls as the robot speeds up: r as v^-2 through the medians.
    let falling: Vec<RunLog> =
        [0.3, 0.6].iter().map(|&v| shaken_run(v, 0.3 / v, &format!("f-{v}"))).collect();
    let falling = RecordedGround::from_runs("falling", &falling).unwrap();
    let rising: Vec<RunLog> = [0.3, 0.6].iter().map(|&v| synthetic_run(v, &format!("r-{v}"))).collect();
    let rising = RecordedGround::from_runs("rising", &rising).unwrap();
    // Its own slope is refused for the others' rising one, else the measure's default.
    let with_others = slope_beyond(&falling, &[&rising], Measure::Ratio).unwrap();
    assert!((with_others - 2.0).abs() < 0.05, "{with_others}");
    assert_eq!(slope_beyond(&falling, &[], Measure::Ratio).unwrap(), Measure::Ratio.default_slope());
    assert_eq!(slope_beyond(&falling, &[], Measure::Iso2631).unwrap(), Measure::Iso2631.default_slope());
    // A rising one is its own; with no slope anywhere, none.
    assert!((slope_beyond(&rising, &[&falling], Measure::Ratio).unwrap() - 2.0).abs() < 0.05);
    assert!(slope_beyond(&falling.without(1), &[], Measure::Ratio).is_err());
}

#[test]
fn on_a_ground_with_a_known_law_the_held_out_speeds_are_predicted() {
    let runs: Vec<RunLog> = [0.3, 0.5, 0.8].iter().map(|&v| synthetic_run(v, &format!("at-{v}"))).collect();
    let g = RecordedGround::from_runs("synthetic", &runs).unwrap();
    assert_eq!(g.speeds.len(), 3);
    let v = leave_one_out(std::slice::from_ref(&g), lqri_core::Measure::Ratio).unwrap();
    assert_eq!(v.held_out.len(), 3);
    for h in &v.held_out {
        // r ∝ v² exactly; the slope the others give is 2 to within the low tone's share.
        assert!((h.slope_beyond - 2.0).abs() < 0.05, "slope {}", h.slope_beyond);
        assert!((h.factor - 1.0).abs() < 0.05, "{} m/s: ×{}", h.speed_mps, h.factor);
        assert!(h.within);
    }
    assert!(v.passes);
    assert_eq!(v.held_out.iter().filter(|h| h.interpolated).count(), 1);
    // In a_w: the medians are of a_w (m/s², a tone's amplitude grows as the speed), and the
    // plant, which scales the vibration as √r, predicts them too.
    let a = leave_one_out(&[g], lqri_core::Measure::Iso2631).unwrap();
    assert_eq!(a.measure, "iso2631");
    for (h, r) in a.held_out.iter().zip(&v.held_out) {
        assert!(
            h.recorded_r_median > 100.0 * r.recorded_r_median,
            "a_w {} against r {}",
            h.recorded_r_median,
            r.recorded_r_median
        );
        assert!((h.factor - 1.0).abs() < 0.05 && h.within, "{} m/s: ×{}", h.speed_mps, h.factor);
    }
}

#[test]
fn a_ground_with_no_steady_speed_is_refused_by_name() {
    let mut run = synthetic_run(0.4, "turning");
    let times: Vec<f64> = (0..=400).map(|i| f64::from(i) * 0.15).collect();
    run.track = SpeedTrack::new(&times, &vec![0.4; times.len()], &vec![0.5; times.len()]);
    let e = RecordedGround::from_runs("spinning", &[run]).unwrap_err().to_string();
    assert!(e.contains("spinning") && e.contains("no speed with at least 10"), "{e}");
    // A speed log whose stamps do not reach the IMU's windows says so.
    let mut run = synthetic_run(0.4, "elsewhere");
    let times: Vec<f64> = (0..=400).map(|i| 1e4 + f64::from(i) * 0.15).collect();
    run.track = SpeedTrack::new(&times, &vec![0.4; times.len()], &vec![0.0; times.len()]);
    let e = RecordedGround::from_runs("late", &[run]).unwrap_err().to_string();
    assert!(e.contains("with no speed sample in them (do the IMU's and the speed's stamps overlap?)"), "{e}");
}

#[test]
fn a_robot_at_constant_speed_covers_the_path_in_its_time() {
    let g = ground("ice");
    let mut plant = ReplayPlant::new(&g, Measure::Ratio, 2.0, 1).unwrap();
    let vehicle = lqri_sim::vehicle::VehicleParams::preset("husky").unwrap();
    let mut c = ControllerConfig { mode: Mode::OpenLoop, ..ControllerConfig::default() };
    c.vehicle.track_width_m = vehicle.track_width_m;
    c.regulator.v_lim_mps = vehicle.max_speed_mps;
    c.regulator.v0_mps = 0.5;
    c.ratio.fs_hz = plant.fs_hz();
    c.tracking.waypoints = vec![[20.0, 0.0]];
    let run = lqri_replay::closed_loop::drive("ice", &mut plant, &c, &vehicle, 120.0).unwrap();
    let t = run.reached_at_s.expect("arrives");
    // 40 s at 0.5 m/s, plus the start (1 m/s² at most) and the slow-down at the waypoint.
    assert!((40.0..44.0).contains(&t), "{t} s");
    assert!(run.windows.len() >= 39, "{} windows", run.windows.len());
}

#[test]
fn a_drivers_removed_gravity_is_put_back_and_other_scales_are_refused() {
    let g = lqri_core::config::STANDARD_GRAVITY_MPS2;
    let shifted = |f: fn(f64, f64) -> f64| {
        let mut runs = builtin::runs("sandy-loam").unwrap();
        for run in &mut runs {
            run.az.signals.iter_mut().flatten().for_each(|a| *a = f(*a, g));
        }
        runs
    };
    let original = RecordedGround::from_runs("s", &builtin::runs("sandy-loam").unwrap()).unwrap();
    // Gravity removed by the driver: the plant's windows are the original's (r's DC is gravity).
    let removed = RecordedGround::from_runs("s", &shifted(|a, g| a - g)).unwrap();
    for (a, b) in original.speeds.iter().zip(&removed.speeds) {
        assert_eq!(a.ratios.len(), b.ratios.len());
        assert!(
            a.ratios.iter().zip(&b.ratios).all(|(x, y)| (x - y).abs() <= 1e-9 * x),
            "{} m/s",
            a.speed_mps
        );
    }
    // In g: neither +g nor 0, refused by name.
    let e = RecordedGround::from_runs("s", &shifted(|a, g| a / g)).unwrap_err().to_string();
    assert!(e.contains("mean vertical acceleration"), "{e}");
}

#[test]
fn a_reading_beyond_the_imus_range_is_dropped_with_its_window_and_counted() {
    let original = RecordedGround::from_runs("s", &builtin::runs("sandy-loam").unwrap()).unwrap();
    let mut runs = builtin::runs("sandy-loam").unwrap();
    // One reading of 500 m/s² (51 g) in the middle of the first run.
    let z = &mut runs[0].az.signals[0];
    let middle = z.len() / 2;
    z[middle] = 500.0;
    let spiked = RecordedGround::from_runs("s", &runs).unwrap();
    assert_eq!((original.beyond_range_samples, spiked.beyond_range_samples), (0, 1));
    let windows = |g: &RecordedGround| g.speeds.iter().map(|s| s.windows()).sum::<usize>();
    // Its window is lost to the grid, as a non-finite sample's is.
    // Its window is lost to the grid, as a non-finite sample's is, and counted so.
    assert_eq!(windows(&spiked) + 1, windows(&original));
    assert_eq!(spiked.irregular_windows, original.irregular_windows + 1);
    // No played sample is the spike: the loops hold recorded vibration only.
    assert!(spiked.speeds.iter().flat_map(|s| s.stretches.iter().flatten()).all(|a| a.abs() < 100.0));
}
