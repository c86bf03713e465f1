//! The campaign as CI runs it: every fault kind, both robots, both modes, no invariant broken.
//! (`lqri experiment faults` runs 1000 by default; the README has its table.)

use lqri_core::Pose2;
use lqri_faults::{FaultKind, RunMode, campaign, nav2::Nav2};
use lqri_testing::assert_close;

#[test]
fn a_campaign_breaks_no_invariant_and_covers_every_fault() {
    // 12 runs of each kind at least: run `id` has kind `id mod 23` first.
    let c = campaign(12 * FaultKind::ALL.len(), 7, None, &|| {}).unwrap();
    let by_kind = c.by_kind();
    for kind in FaultKind::ALL {
        let k = &by_kind[&kind];
        assert!(k.runs >= 12, "{kind:?}: {} runs", k.runs);
    }
    assert_eq!(c.violations_total, 0, "{}", c.table());
    // Silences past the timeout stop the robot within the timeout plus one tick.
    for r in &c.runs {
        if let Some(d) = r.max_stop_delay_s {
            assert!(d <= 0.5 + 0.01 + 1e-9, "run {}: {d}", r.plan.id);
        }
    }
    // Misconfigured gravity ends stopped and named; configured, it drives.
    let gravity: Vec<_> =
        c.runs.iter().filter(|r| r.plan.faults.iter().any(|f| f.kind == FaultKind::GravityRemoved)).collect();
    assert!(gravity.iter().any(|r| r.final_state == "stopped: imu-gravity"));
    assert!(gravity.iter().any(|r| r.reached));
    assert!(c.runs.iter().any(|r| r.plan.mode == RunMode::Limit && r.reached));
}

#[test]
fn the_nav2_stand_in_reads_zero_as_no_limit_and_an_absolute_limit_as_its_speed() {
    let pose = Pose2::default();
    let mut nav2 = Nav2::new(lqri_faults::plan::Nav2Kind::Rpp, [10.0, 0.0], 0.5, 2.0);
    assert_close!(nav2.twist(&pose).linear_mps, 0.5, 1e-12);
    nav2.set_speed_limit(0.2);
    assert_close!(nav2.twist(&pose).linear_mps, 0.2, 1e-12);
    // Regulated Pure Pursuit takes an absolute limit as its desired speed, even above base.
    nav2.set_speed_limit(0.8);
    assert_close!(nav2.twist(&pose).linear_mps, 0.8, 1e-12);
    nav2.set_speed_limit(0.0);
    assert_close!(nav2.twist(&pose).linear_mps, 0.5, 1e-12);
    // DWB ignores a limit at or above its base speed and keeps the one before.
    let mut dwb = Nav2::new(lqri_faults::plan::Nav2Kind::Dwb, [10.0, 0.0], 0.5, 2.0);
    dwb.set_speed_limit(0.01);
    dwb.set_speed_limit(0.5);
    assert_close!(dwb.twist(&pose).linear_mps, 0.01, 1e-12);
    dwb.set_speed_limit(0.3);
    assert_close!(dwb.twist(&pose).linear_mps, 0.3, 1e-12);
}
