//! scratch
use lqri_sim::curve::{CurveSettings, median_ratio};
use lqri_sim::scenario::{SurfaceRef, VehicleRef};
use lqri_sim::vehicle::VehicleParams;
fn main() {
    let args: Vec<String> = std::env::args().collect();
    let surf: SurfaceRef = if args[1].contains('=') {
        SurfaceRef::Inline(toml::from_str(&args[1]).unwrap())
    } else {
        SurfaceRef::Preset(args[1].clone())
    };
    let mut v = VehicleParams::jackal();
    if let Some(p) = args.get(2) {
        v.contact_patch_m = p.parse().unwrap();
    }
    let veh = VehicleRef::Params(Box::new(v));
    for seed in [1u64, 2] {
        for sp in [0.2, 0.3, 0.4, 0.5, 0.6, 0.8, 1.0, 1.2, 1.5, 2.0] {
            let p =
                median_ratio(&veh, &surf, sp, &CurveSettings { seed, ..CurveSettings::default() }).unwrap();
            print!("{sp}:{:.3}[{:.2}-{:.2}] ", p.r_median, p.r_p10, p.r_p90);
        }
        println!();
    }
}
