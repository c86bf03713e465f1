//! Configuration: paper defaults, the commented TOML round trip, unknown fields, validation.

use lqri_core::config::{ControllerConfig, Mode};

fn parse(text: &str) -> Result<ControllerConfig, toml::de::Error> {
    toml::from_str(text)
}

#[test]
fn the_paper_configuration_has_the_papers_values() {
    let c = ControllerConfig::paper();
    assert_eq!(c.mode, Mode::ClosedLoop);
    assert_eq!(c.vehicle.track_width_m, 0.4);
    assert_eq!(c.lqr.q, [[5.0, 0.0, 0.0], [0.0, 5.0, 0.0], [0.0, 0.0, 0.5]]);
    assert_eq!(c.lqr.r, [[1.0, 0.0], [0.0, 1.0]]);
    assert_eq!((c.lqr.horizon, c.lqr.dt_s, c.lqr.relinearize_period_s), (50, 0.01, 5.0));
    assert_eq!((c.ratio.fs_hz, c.ratio.window_s, c.ratio.f_threshold_hz), (60.0, 1.0, 5.0));
    assert_eq!(
        (c.regulator.v0_mps, c.regulator.v_lim_mps, c.regulator.r0, c.regulator.ki),
        (1.0, 2.0, 0.1, 4.0)
    );
    assert_eq!(c.tracking.waypoints, vec![[15.0, 0.0]]);
    assert_eq!((c.tracking.lookahead_m, c.regulator.v_min_mps), (0.0, 0.0));
    assert!(c.regulator.windup_headroom_mps.is_infinite() && c.command.max_accel_mps2.is_infinite());
    c.validate().unwrap();
    // The robot's defaults differ from it only in what the paper does not have.
    let mut d = ControllerConfig::default();
    assert!(d.tracking.lookahead_m > 0.0 && d.regulator.v_min_mps > 0.0);
    assert!(d.regulator.windup_headroom_mps.is_finite() && d.command.max_accel_mps2.is_finite());
    assert_eq!(d.lqr.relinearize_period_s, 0.0);
    d.lqr = c.lqr.clone();
    d.tracking = c.tracking.clone();
    d.regulator = c.regulator;
    d.command = c.command;
    assert_eq!(d, c);
}

#[test]
fn commented_toml_round_trips() {
    assert_eq!(parse(&ControllerConfig::paper().to_commented_toml()).unwrap(), ControllerConfig::paper());
    let mut c = ControllerConfig::default();
    assert_eq!(parse(&c.to_commented_toml()).unwrap(), c);
    c.mode = Mode::OpenLoop;
    c.ratio.fs_hz = 100.0;
    c.ratio.window = lqri_core::ratio::WindowFunction::Hann;
    c.ratio.scaling = lqri_core::ratio::RatioScaling::LiteralEq5;
    c.tracking.waypoints = vec![[1.5, -2.25], [1e-3, 7.0]];
    c.regulator.ki = 2.0;
    assert_eq!(parse(&c.to_commented_toml()).unwrap(), c);
    assert!(c.to_commented_toml().lines().filter(|l| l.starts_with('#')).count() > 20);
}

#[test]
fn partial_files_take_defaults_and_unknown_fields_are_refused() {
    let c = parse("[regulator]\nki = 2.0\n").unwrap();
    assert_eq!(c.regulator.ki, 2.0);
    assert_eq!(c.regulator.r0, 0.1);
    let e = parse("[regulator]\nkii = 2.0\n").unwrap_err().to_string();
    assert!(e.contains("unknown field `kii`"), "{e}");
    let e = parse("[ratio]\nwindow = \"blackman\"\n").unwrap_err().to_string();
    assert!(e.contains("blackman"), "{e}");
    // Arrays of the wrong length are refused, not cut to size.
    let e = parse("[tracking]\nwaypoints = [[1.0, 2.0, 3.0]]\n").unwrap_err().to_string();
    assert!(e.contains("point 0 has 3 numbers"), "{e}");
    let e = parse("[lqr]\nq = [[5.0, 0.0, 0.0, 7.0], [0.0, 5.0, 0.0], [0.0, 0.0, 0.5]]\n")
        .unwrap_err()
        .to_string();
    assert!(e.contains("expected 3 rows of 3 numbers"), "{e}");
    let e = parse("[lqr]\nr = [[1.0, 0.0]]\n").unwrap_err().to_string();
    assert!(e.contains("expected 2 rows of 2 numbers"), "{e}");
}

#[test]
fn validation_names_the_field_and_range() {
    let cases: &[(&str, &str, &str)] = &[
        ("[ratio]\nf_threshold_hz = 31.0\n", "ratio.f_threshold_hz", "(0, 30) Hz"),
        ("[ratio]\nfs_hz = 100.0\nf_threshold_hz = 50.0\n", "ratio.f_threshold_hz", "(0, 50) Hz"),
        ("[ratio]\nwindow_s = 0.333\n", "ratio.window_s", "whole number of samples"),
        ("[regulator]\nr0 = 1.5\n", "regulator.r0", "(0, 1)"),
        ("[regulator]\nv_lim_mps = 0.5\n", "regulator.v_lim_mps", "from v0_mps"),
        ("[regulator]\nki = 0.0\n", "regulator.ki", "above 0"),
        ("[lqr]\nhorizon = 0\n", "lqr.horizon", "1 to"),
        ("[lqr]\nq = [[1.0, 2.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]\n", "lqr.q", "symmetric"),
        ("[lqr]\nq = [[1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, 1.0]]\n", "lqr.q", "semi-definite"),
        ("[lqr]\nr = [[1.0, 0.0], [0.0, 0.0]]\n", "lqr.r", "positive definite"),
        ("[lqr]\ndt_s = -0.01\n", "lqr.dt_s", "[0.0001, 1] s"),
        ("[lqr]\ndt_s = 1e-300\n", "lqr.dt_s", "[0.0001, 1] s"),
        ("[lqr]\nq = [[1e308, 0.0, 0.0], [0.0, 5.0, 0.0], [0.0, 0.0, 0.5]]\n", "lqr.q", "within"),
        ("[vehicle]\ntrack_width_m = 0.0\n", "vehicle.track_width_m", "[0.05, 20] m"),
        ("[vehicle]\ntrack_width_m = 1e-300\n", "vehicle.track_width_m", "[0.05, 20] m"),
        (
            "[imu]\nsignals = [{ axis = \"z\", weight = 0.25 }, { axis = \"x\", weight = 0.25 }, { axis = \"y\", weight = 0.25 }, { axis = \"z\", weight = 0.25 }]\n",
            "imu.signals",
            "one to three",
        ),
        (
            "[imu]\nsignals = [{ axis = \"z\", weight = 0.5 }, { axis = \"z\", weight = 0.5 }]\n",
            "imu.signals[1].axis",
            "not already listed",
        ),
        ("[regulator]\nv_min_mps = 2.0\n", "regulator.v_min_mps", "from 0 to v0_mps"),
        ("[command]\nmax_accel_mps2 = 0.0\n", "command.max_accel_mps2", "at least 0.1"),
        ("[command]\nmax_accel_mps2 = 1e-300\n", "command.max_accel_mps2", "at least 0.1"),
        ("[lqr]\nq = [[0.0, 0.0, 0.0], [0.0, 0.0, 0.0], [0.0, 0.0, 0.5]]\n", "lqr.q", "acts on position"),
        ("[tracking]\nlookahead_m = 11.0\n", "tracking.lookahead_m", "[0, 10] m"),
        ("[tracking]\nreach_tolerance_m = 0.0\n", "tracking.reach_tolerance_m", "above 0 m"),
        ("[watchdog]\nimu_timeout_s = 0.0\n", "watchdog.imu_timeout_s", "(0, 60] s"),
        ("[imu]\nsignals = [{ axis = \"z\", weight = 0.5 }]\n", "imu.signals.weight", "summing to 1"),
    ];
    for (text, field, allowed) in cases {
        let e = parse(text).unwrap().validate().unwrap_err();
        assert_eq!(e.field, *field, "{text}");
        assert!(e.allowed.contains(allowed), "{text}: {e}");
        assert!(e.to_string().starts_with(field), "{e}");
    }
}
