//! A real IMU's timing on the node's task (mock clock): stamps jittered by up to half a
//! period change nothing the robot does (`lqri_core::grid`).

use lqri_core::ControllerConfig;
use lqri_node::NodeMode;

use crate::common::{Bench, node};

#[test]
fn an_imu_whose_stamps_jitter_by_half_a_period_drives_as_a_regular_one() {
    // 40 s straight at 0.8 m/s on ground shaking with the speed; the same samples, stamped
    // regularly and off by up to half a period.
    let config = node(ControllerConfig::default(), NodeMode::Track);
    let run = |jitter: f64| {
        let mut bench = Bench::new(&config);
        bench.stamp_jitter_periods = jitter;
        let outs: Vec<_> = (0..4000).map(|_| bench.step(0.8, |_| 8.0)).collect();
        let health = bench.task.health(bench.t_s, 0);
        let value = |key: &str| health.values.iter().find(|(k, _)| *k == key).map(|(_, v)| v.clone());
        (outs, value("completed_windows"), value("discarded_windows"))
    };
    let (regular, done, dropped) = run(0.0);
    let (jittered, jittered_done, jittered_dropped) = run(0.499);
    assert_eq!(done.as_deref(), Some("40"));
    assert_eq!((jittered_done, jittered_dropped), (done, dropped.clone()));
    assert_eq!(dropped.as_deref(), Some("0"));
    for (a, b) in regular.iter().zip(&jittered) {
        assert_eq!((a.state, a.status.v_max_mps, a.command), (b.state, b.status.v_max_mps, b.command));
    }
}
