//! The fit inverts the simulator, real runs reduce to the same groups as `lqri analyze`
//! would give, and the shipped Husky presets predict the committed BorealTC excerpt.

use lqri_testing::assert_close;
use std::path::PathBuf;

use lqri_fit::{FitSettings, ModelSettings, fit_surface, groups, load_run, observe, simulated_group};
use lqri_sim::presets;
use lqri_sim::scenario::{SurfaceRef, VehicleRef};
use lqri_sim::terrain::{Roughness, Surface};

fn fixture(name: &str) -> String {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../logs/tests/fixtures/borealtc")
        .join(name)
        .display()
        .to_string()
}

fn excerpt() -> String {
    format!("{},{}", fixture("sandy_loam_imu_06_excerpt.csv"), fixture("sandy_loam_pro_06_excerpt.csv"))
}

fn husky() -> VehicleRef {
    VehicleRef::Preset("husky".into())
}

#[test]
fn the_excerpt_is_one_steady_group_with_analyze_s_ratios() {
    let run = load_run(&excerpt()).unwrap();
    let windows = observe(&run.az, &run.track, None).unwrap();
    assert_eq!(windows.len(), 12);
    let analysis =
        lqri_logs::analyze(&run.az, &[1.0], &lqri_core::ratio::RatioConfig::default(), None).unwrap();
    for (w, a) in windows.iter().zip(&analysis.windows) {
        assert_eq!(w.r, a.r);
        assert!(w.r_low > 0.0 && w.r + w.r_low <= 1.0);
    }
    let g = groups(&windows);
    assert_eq!(g.len(), 1, "{g:?}");
    // Every row of the wheel file has velL = velR = 0.5511811023622047 m/s (`cut -d, -f4,5
    // sandy_loam_pro_06_excerpt.csv | sort -u`): each window's mean, and their median, is that.
    assert_close!(g[0].speed_mps, 0.5511811023622047, 1e-12, "{}", g[0].speed_mps);
    // Every window of the excerpt drives straight at 0.551 m/s except, at most, the first.
    assert!(g[0].windows >= 10);
}

#[test]
fn a_fit_recovers_the_surface_that_made_the_data() {
    let truth = Surface {
        name: "truth".into(),
        roughness: Roughness::level(2e-4),
        features: vec![],
        lug_relief_m: 8e-5,
    };
    // "Measured" with another seed than the fit's: the fit must not rely on the realisation.
    let measured_with = ModelSettings { duration_s: 30.0, seed: 7 };
    let measured: Vec<_> =
        [0.3, 0.6].iter().map(|&v| simulated_group(&husky(), &truth, v, &measured_with).unwrap()).collect();
    let settings = FitSettings { name: "fitted".into(), model: ModelSettings { duration_s: 30.0, seed: 1 } };
    let result = fit_surface(&husky(), &[("synthetic".into(), measured.clone())], &settings).unwrap();
    for g in &result.groups {
        let ratio = g.fitted.r_median / g.measured.r_median;
        assert!((0.85..1.18).contains(&ratio), "{g:?}");
    }
    let s = &result.surface;
    assert_close!(s.lug_relief_m / 8e-5, 1.0, 0.3, "relief {}", s.lug_relief_m);
    assert!((s.roughness.gd_n0() / 2e-4).ln().abs() < 1.5f64.ln() * 2.0, "G_d {}", s.roughness.gd_n0());
    // Between and beyond the fitted speeds the fitted surface predicts the truth.
    for v in [0.45, 0.9] {
        let want = simulated_group(&husky(), &truth, v, &measured_with).unwrap().r_median;
        let got = simulated_group(&husky(), s, v, &settings.model).unwrap().r_median;
        assert!((got / want).ln().abs() < 1.25f64.ln(), "at {v} m/s: {got} vs {want}");
    }
}

#[test]
fn the_sandy_loam_preset_predicts_the_excerpt() {
    let run = load_run(&excerpt()).unwrap();
    let g = &groups(&observe(&run.az, &run.track, None).unwrap())[0];
    let surface = presets::surface("sandy-loam").unwrap();
    let predicted = simulated_group(&husky(), &surface, g.speed_mps, &ModelSettings::default()).unwrap();
    let ratio = predicted.r_median / g.r_median;
    assert!((1.0 / 1.5..1.5).contains(&ratio), "predicted {} vs measured {}", predicted.r_median, g.r_median);
}

#[test]
fn every_fitted_preset_parses_validates_and_grows_with_speed() {
    for name in ["asphalt", "flooring", "ice", "sandy-loam", "snow"] {
        let s = presets::surface(name).unwrap();
        assert_eq!(s.name, name);
        s.validate(name).unwrap();
        let settings = ModelSettings { duration_s: 20.0, seed: 1 };
        let slow = simulated_group(&husky(), &s, 0.25, &settings).unwrap().r_median;
        let fast = simulated_group(&husky(), &s, 0.8, &settings).unwrap().r_median;
        assert!(fast > slow && slow > 0.0, "{name}: {slow} at 0.25 m/s, {fast} at 0.8 m/s");
    }
}

#[test]
fn bad_runs_are_named() {
    let e = load_run("a.csv,b.csv,c.csv").unwrap_err().to_string();
    assert!(e.contains("expected IMU.csv,WHEELS.csv"), "{e}");
    let e = load_run(&fixture("sandy_loam_imu_06_excerpt.csv")).unwrap_err().to_string();
    assert!(e.contains("not an MCAP file"), "{e}");
    let e = load_run("missing_imu.csv,missing_pro.csv").unwrap_err().to_string();
    assert!(e.contains("missing_imu.csv"), "{e}");
    let settings = FitSettings { name: "x".into(), model: ModelSettings::default() };
    let e = fit_surface(&husky(), &[("empty".into(), vec![])], &settings).unwrap_err().to_string();
    assert!(e.contains("no steady straight driving"), "{e}");
}

#[test]
fn the_oracle_streamed_and_stopped_past_its_crossing_is_the_whole_curves() {
    let (vehicle, surface) = (VehicleRef::Preset("jackal".into()), SurfaceRef::Preset("concrete".into()));
    let settings = lqri_sim::constant::CurveSettings { duration_s: 12.0, ..Default::default() };
    let speeds = lqri_fit::curve::curve_speeds(1.0);
    let whole = lqri_fit::curve::curve(&vehicle, &surface, &speeds, &settings).unwrap();
    // A set point crossed mid-curve, one below the first point, one never reached.
    let middle = whole[6].r_median;
    for r0 in [middle, whole[0].r_median * 0.5, 2.0] {
        let stopped = lqri_fit::curve::oracle_speed_on(&vehicle, &surface, &speeds, &settings, r0).unwrap();
        assert_eq!(stopped, lqri_fit::curve::oracle_speed(&whole, r0), "r0 {r0}");
    }
    assert!(lqri_fit::curve::oracle_speed(&whole, middle).is_some_and(|v| v < 0.5), "a mid-curve crossing");
}
