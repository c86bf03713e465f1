//! Limit mode's decisions on a mock clock: the limit published to Nav2, and how fast it acts.

use lqri_core::{ControllerConfig, Pose2};
use lqri_node::NodeMode;
use lqri_node::task::{ImuMsg, Inputs, NodeTask, Notice, OdomMsg};

use crate::common::{Bench, G, TICK_S, node};

#[test]
fn limit_mode_never_tells_nav2_no_limit_at_the_roughest_moment() {
    // The paper's regulator (no floor) on ground so rough that V_max goes to 0: the node used
    // to publish speed_limit = 0.0, which Nav2 reads as NO_SPEED_LIMIT.
    let config = node(ControllerConfig::paper(), NodeMode::Limit);
    let stop = config.ros.stop_limit_mps;
    let mut bench = Bench::new(&config);
    let (mut published, mut at_floor) = (vec![], false);
    for _ in 0..1500 {
        let out = bench.step(0.5, |_| 15.0);
        published.extend(out.speed_limit_mps);
        at_floor |= out.state == "limiting: at floor";
        assert!(out.status.v_max_mps >= 0.0);
    }
    assert!(bench.task.controller().v_max_mps() == 0.0, "V_max reached 0");
    assert!(at_floor, "the floor is a named state");
    assert!(published.len() > 100);
    assert!(
        published.iter().all(|l| l.is_finite() && *l >= stop),
        "{:?}",
        published.iter().copied().fold(f64::INFINITY, f64::min)
    );
}

/// Windows from the first rough one until the published limit is below the speed Nav2
/// drives, after 20 s of smooth ground at that speed.
fn windows_to_act(controller: ControllerConfig) -> f64 {
    let mut bench = Bench::new(&node(controller, NodeMode::Limit));
    let mut limit = f64::NAN;
    for _ in 0..2000 {
        limit = bench.step(0.4, |_| 1.0).speed_limit_mps.unwrap_or(limit);
    }
    let rough_from = bench.t_s;
    for _ in 0..2000 {
        limit = bench.step(0.4, |_| G).speed_limit_mps.unwrap_or(limit);
        if limit < 0.4 {
            return bench.t_s - rough_from;
        }
    }
    f64::INFINITY
}

#[test]
fn limit_mode_uses_odometry_so_the_limit_acts_within_two_windows_of_rough_ground() {
    use lqri_core::regulator::{RegulatorConfig, RegulatorLaw};
    // r = 0.2 = 2·r0 on the rough ground. The paper's regulator without anti-windup has wound
    // up to V_lim = 2 m/s meanwhile and needs four windows of −0.4 m/s to come below 0.4 m/s;
    // with it, the limit waits at 0.4 + 0.1 m/s and one window brings it below.
    let paper_law = RegulatorConfig { law: RegulatorLaw::Paper, ..RegulatorConfig::default() };
    let with = windows_to_act(ControllerConfig { regulator: paper_law, ..ControllerConfig::default() });
    let without = windows_to_act(ControllerConfig {
        regulator: RegulatorConfig::paper(),
        ..ControllerConfig::default()
    });
    eprintln!("rough ground: the limit acts after {with:.2} s with anti-windup, {without:.2} s without");
    assert!(with <= 2.1, "{with} s");
    assert!(without >= 3.9, "{without} s");
    // The scale-free law (the default) from the same 0.5 m/s: ln(0.5/0.4) / ((g/s)·ln 2) =
    // 2.6 windows, so below 0.4 m/s at the end of the third.
    let c = RegulatorConfig::default();
    let windows = (0.5f64 / 0.4).ln() / (c.gain / c.slope * 2f64.ln());
    let scale_free = windows_to_act(ControllerConfig::default());
    assert!(scale_free <= windows.ceil() + 1.1, "{scale_free} s for {windows:.2} windows");
}

#[test]
fn the_published_limit_stays_below_nav2s_base_speed_and_every_fall_goes_out_at_once() {
    // DWB ignores an absolute limit at or above its base speed (keeping the previous one),
    // Regulated Pure Pursuit and MPPI drive faster on one: the limit never reaches it.
    let mut config = node(ControllerConfig::default(), NodeMode::Limit);
    config.ros.nav2_max_speed_mps = 0.4;
    let mut bench = Bench::new(&config);
    let (mut last, mut published) = (f64::NAN, 0);
    for k in 0..3000 {
        let shake = if (k / 500) % 2 == 0 { 1.0 } else { 12.0 };
        let out = bench.step(0.35, |_| shake);
        if let Some(l) = out.speed_limit_mps {
            assert!(l < 0.4 && l >= config.ros.stop_limit_mps, "{l}");
            last = l;
            published += 1;
        }
        // Nav2 never holds a limit above the node's V_max (no hysteresis on a fall).
        if out.state.starts_with("limiting") {
            assert!(
                last <= out.status.v_max_mps.max(config.ros.stop_limit_mps) + 1e-12,
                "tick {k}: {last} > {}",
                out.status.v_max_mps
            );
        }
    }
    assert!(published > 300);
}

#[test]
fn limit_mode_without_odometry_is_told() {
    let config = node(ControllerConfig::default(), NodeMode::Limit);
    let mut task = NodeTask::new(&config).unwrap();
    let told: Vec<String> = (0..400)
        .flat_map(|k| {
            let t = k as f64 * TICK_S;
            let imu = [ImuMsg { stamp_s: 1000.0 + t, accel_mps2: [0.0, 0.0, G + (t * 90.0).sin()] }];
            task.step(t, &Inputs { imu: &imu, ..Inputs::default() })
                .notices
                .iter()
                .map(|n| n.to_string())
                .collect::<Vec<_>>()
        })
        .filter(|n| n.contains("no odometry"))
        .collect();
    assert_eq!(told.len(), 1, "{told:?}");
}

#[test]
fn limit_mode_on_simulated_time_does_not_call_the_first_tick_two_seconds_without_odometry() {
    // A node on /clock starts at 5000 s: odometry's absence is measured from there.
    let config = node(ControllerConfig::default(), NodeMode::Limit);
    let mut task = NodeTask::new(&config).unwrap();
    let imu: [ImuMsg; 0] = [];
    for k in 0..150 {
        let out = task.step(5000.0 + k as f64 * TICK_S, &Inputs { imu: &imu, ..Inputs::default() });
        assert!(!out.notices.iter().any(|n| *n == Notice::NoOdometry), "at tick {k}");
    }
    let out = task.step(5002.1, &Inputs { imu: &imu, ..Inputs::default() });
    assert!(out.notices.iter().any(|n| *n == Notice::NoOdometry), "{:?}", out.notices);
}

#[test]
fn limit_mode_publishes_the_lower_of_its_limit_and_another_sources() {
    use lqri_node::task::LimitMsg;
    let mut config = node(ControllerConfig::default(), NodeMode::Limit);
    config.ros.topics.speed_limit_in = "speed_filter_limit".into();
    config.ros.nav2_max_speed_mps = 2.0;
    config.validate().unwrap();
    let mut bench = Bench::new(&config);
    let step = |bench: &mut Bench, external: Option<LimitMsg>| {
        let imu: Vec<ImuMsg> = Vec::new();
        // A robot driving at 0.8 m/s (a pose that stood still at that speed would be a frozen
        // driver's), so its own limit stays above the other source's.
        let odom = [OdomMsg {
            stamp_s: 1000.0 + bench.t_s,
            pose: Pose2::new(0.8 * bench.t_s, 0.0, 0.0),
            speed_mps: 0.8,
        }];
        let t = bench.t_s;
        bench.t_s += TICK_S;
        let imu_now: Vec<ImuMsg> = (0..1)
            .map(|_| ImuMsg { stamp_s: 1000.0 + t, accel_mps2: [0.0, 0.0, G + 0.01 * (t * 97.0).sin()] })
            .chain(imu)
            .collect();
        bench
            .task
            .step(t, &Inputs { imu: &imu_now, odom: &odom, external_limit: external, ..Inputs::default() })
    };
    let mut last = None;
    for _ in 0..200 {
        last = step(&mut bench, None).speed_limit_mps.or(last);
    }
    let own = last.expect("a limit");
    assert!(own > 0.5, "{own}");
    // A speed zone at 0.2 m/s: the lower one goes out at once.
    let out = step(&mut bench, Some(LimitMsg::Absolute(0.2)));
    assert_eq!(out.speed_limit_mps, Some(0.2));
    assert_eq!(bench.task.external_limit_mps(), Some(0.2));
    // 25 % of Nav2's base speed of 2 m/s.
    let out = step(&mut bench, Some(LimitMsg::Percentage(25.0)));
    assert_eq!(out.speed_limit_mps, Some(0.5));
    // Under the stop limit it is the stop limit, never 0.
    let out = step(&mut bench, Some(LimitMsg::Absolute(0.001)));
    assert_eq!(out.speed_limit_mps, Some(config.ros.stop_limit_mps));
    // 0 is no limit: the node's own again.
    let out = step(&mut bench, Some(LimitMsg::Absolute(0.0)));
    assert!(out.speed_limit_mps.is_some_and(|l| l > 0.5), "{out:?}");
    assert_eq!(bench.task.external_limit_mps(), None);
    // Nonsense is ignored and told.
    let out = step(&mut bench, Some(LimitMsg::Absolute(f64::NAN)));
    assert!(out.notices.iter().any(|n| *n == Notice::BadExternalLimit));
}
