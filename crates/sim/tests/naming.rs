//! A scenario that gives no name is named after what it runs, so that its files say so.
#![cfg(test)]

use lqri_core::Mode;
use lqri_sim::Scenario;
use lqri_sim::scenario::VehicleRef;
use lqri_sim::vehicle::VehicleParams;

fn named(vehicle: VehicleRef) -> String {
    let mut scenario = Scenario::paper("", &[(0.0, "flooring")], Mode::OpenLoop, 4.0, 1);
    scenario.vehicle = vehicle;
    scenario.resolve_with_imu_rate().expect("valid scenario").scenario.name
}

#[test]
fn a_vehicle_table_names_the_run_by_its_own_name() {
    assert_eq!(named(VehicleRef::Preset("husky".into())), "husky-flooring-open-loop");
    let mut params = VehicleParams::preset("husky").expect("a preset");
    params.name = "husky-a200-lab".into();
    assert_eq!(named(VehicleRef::Params(Box::new(params.clone()))), "husky-a200-lab-flooring-open-loop");
    // A table with no name says only that it is one.
    params.name = " ".into();
    assert_eq!(named(VehicleRef::Params(Box::new(params))), "vehicle-flooring-open-loop");
}
