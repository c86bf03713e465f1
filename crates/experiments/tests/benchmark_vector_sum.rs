//! `experiment benchmark --measure iso2631 --vector-sum`: the tuning, the controller and so the
//! runs and the oracle (which take the controller's settings) all measure the total.

use lqri_core::comfort::AwAxes;
use lqri_core::regulator::RegulatorLaw;
use lqri_experiments::benchmark::{self, BenchMeasure, BenchVehicle};

#[test]
fn the_benchmark_tunes_and_regulates_the_vector_sum_when_asked() {
    let health = [1.4, 1.4, 1.0];
    let husky = BenchVehicle::Husky;
    let summed = BenchMeasure { aw_factors: Some(health), ..BenchMeasure::iso2631(0.5) };
    let tuned = benchmark::tune(husky, summed).unwrap();
    assert_eq!(tuned.aw_factors, Some(health));
    let c = benchmark::controller(husky, RegulatorLaw::ScaleFree, &tuned).unwrap();
    assert_eq!((c.ratio.aw_axes, c.ratio.aw_factors), (AwAxes::VectorSum, health));
    assert_eq!(c.imu.signals.len(), 3, "x, y and z are read");
    c.validate().unwrap();
    // The same tuning logs: each window's total is at least its vertical, so the speed at which
    // the fit puts 0.5 m/s² is no faster.
    let vertical = benchmark::tune(husky, BenchMeasure::iso2631(0.5)).unwrap();
    assert_eq!(vertical.aw_factors, None);
    assert!(tuned.v0_mps <= vertical.v0_mps, "{} against {}", tuned.v0_mps, vertical.v0_mps);
    let c = benchmark::controller(husky, RegulatorLaw::ScaleFree, &vertical).unwrap();
    assert_eq!(c.ratio.aw_axes, AwAxes::Vertical);
    // Factors with the paper's r sum nothing, and are not reported as if they had.
    let ratio = BenchMeasure { aw_factors: Some(health), ..BenchMeasure::RATIO };
    let tuned = benchmark::tune(husky, ratio).unwrap();
    assert_eq!(tuned.aw_factors, None);
    let c = benchmark::controller(husky, RegulatorLaw::ScaleFree, &tuned).unwrap();
    assert_eq!(c.ratio.aw_axes, AwAxes::Vertical);
}
