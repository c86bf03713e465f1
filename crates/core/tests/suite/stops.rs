//! What a stop does to the limit: a robot that stands (at a goal, while Nav2 pauses) shows
//! nothing of the ground at speed, so the limit holds; the anti-windup bounds only what the
//! robot could have shown. Both laws.
// A test file: clippy.toml lets tests unwrap and index, and this marks its helpers as tests
// too (clippy counts only `#[test]` functions and `cfg(test)` items: rust-clippy#13981).
#![cfg(test)]

use lqri_core::regulator::{RegulatorConfig, RegulatorLaw, SpeedRegulator, WindowSpeeds};

fn regulators() -> [SpeedRegulator; 2] {
    [RegulatorLaw::Paper, RegulatorLaw::ScaleFree].map(|law| {
        let config = RegulatorConfig { law, ..RegulatorConfig::default() };
        SpeedRegulator::new(&config, 1.0).unwrap()
    })
}

/// Drives `reg` steadily at its limit on ground of ratio `r` for `windows` windows.
fn cruise(reg: &mut SpeedRegulator, r: f64, windows: usize) -> f64 {
    for _ in 0..windows {
        let v = reg.v_max_mps();
        reg.update(r, Some(WindowSpeeds::steady(v)));
    }
    reg.v_max_mps()
}

#[test]
fn standing_on_calm_ground_holds_the_limit() {
    for mut reg in regulators() {
        let law = reg.config().law;
        let v = cruise(&mut reg, 0.12, 10);
        // Ten windows standing, the IMU reading only its noise (r far below r0): the limit
        // used to fall to the floor plus the headroom (0.2 m/s).
        for _ in 0..10 {
            assert_eq!(reg.update(0.001, Some(WindowSpeeds::steady(0.0))), v, "{law:?}");
        }
        // Creeping at 0.04 m/s, under half the floor, is standing too.
        assert_eq!(reg.update(0.001, Some(WindowSpeeds { min_mps: 0.0, peak_mps: 0.04 })), v, "{law:?}");
        // Starting again: the window of the start (0 to 0.5 m/s) does not pull it down.
        assert!(reg.update(0.05, Some(WindowSpeeds { min_mps: 0.0, peak_mps: 0.5 })) >= v, "{law:?}");
    }
}

#[test]
fn standing_while_shaken_far_beyond_r0_still_lowers_the_limit() {
    // An odometry that says the robot stands while it drives on rough ground must not keep
    // the limit up.
    for mut reg in regulators() {
        let v = cruise(&mut reg, 0.1, 5);
        let after = reg.update(0.5, Some(WindowSpeeds::steady(0.0)));
        assert!(after < v, "{:?}: {v} -> {after}", reg.config().law);
    }
}

#[test]
fn a_robot_that_cannot_reach_the_limit_still_does_not_wind_it_up() {
    // Nav2 drives steadily at 0.3 m/s on smooth ground: the limit comes to 0.3 plus the
    // headroom, not up to V_lim.
    for mut reg in regulators() {
        for _ in 0..30 {
            reg.update(0.01, Some(WindowSpeeds::steady(0.3)));
        }
        let headroom = reg.config().windup_headroom_mps;
        assert!(
            (reg.v_max_mps() - (0.3 + headroom)).abs() < 1e-9,
            "{:?}: {}",
            reg.config().law,
            reg.v_max_mps()
        );
        // Accelerating windows bound a rise by their peak plus the headroom.
        let v = reg.v_max_mps();
        let risen = reg.update(0.01, Some(WindowSpeeds { min_mps: 0.1, peak_mps: 0.35 }));
        assert!(risen <= (0.35 + headroom).max(v) + 1e-12, "{risen}");
        // With no measured speed, the limit may not rise.
        let v = reg.v_max_mps();
        assert!(reg.update(0.001, None) <= v + 1e-12);
    }
}
