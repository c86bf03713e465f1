//! scratch
use lqri_core::Mode;
use lqri_sim::curve::{CurveSettings, curve, oracle_speed};
use lqri_sim::scenario::{SurfaceRef, TerrainSegment, VehicleRef};
use lqri_sim::{RunResult, Scenario, simulate};
fn exceed(r: &RunResult) -> f64 {
    let end = r.reached_at_s.unwrap_or(1e9);
    let w: Vec<_> = r.windows.iter().filter(|w| w.t_s > 5.0 && w.t_s <= end).collect();
    w.iter().filter(|w| w.r > 0.12).count() as f64 / w.len().max(1) as f64
}
fn main() {
    let a: Vec<String> = std::env::args().collect();
    let surf: SurfaceRef = if a[1].contains('=') {
        SurfaceRef::Inline(toml::from_str(&a[1]).unwrap())
    } else {
        SurfaceRef::Preset(a[1].clone())
    };
    let ki: f64 = a.get(2).map(|s| s.parse().unwrap()).unwrap_or(4.0);
    let speeds: Vec<f64> = (2..=20).map(|i| i as f64 * 0.05).collect();
    let veh = VehicleRef::Preset("jackal".into());
    let mut tot = (0.0, 0.0, 0);
    for seed in 1..=8u64 {
        let c = curve(&veh, &surf, &speeds, &CurveSettings { seed, ..Default::default() }).unwrap();
        let vo = oracle_speed(&c, 0.1).unwrap_or(2.0);
        let mut sc = Scenario::paper("x", &[(0.0, "concrete")], Mode::OpenLoop, ki, seed);
        sc.terrain = vec![TerrainSegment { from_m: 0.0, surface: surf.clone() }];
        sc.controller.regulator.v0_mps = vo;
        let o = simulate(&sc.resolve().unwrap()).unwrap();
        sc.controller.mode = Mode::ClosedLoop;
        sc.controller.regulator.v0_mps = 1.0;
        let cl = simulate(&sc.resolve().unwrap()).unwrap();
        sc.controller.mode = Mode::OpenLoop;
        let ol = simulate(&sc.resolve().unwrap()).unwrap();
        let olr: Vec<f64> = ol.windows.iter().filter(|w| w.t_s > 1.5 && w.t_s < 14.0).map(|w| w.r).collect();
        let ol_below = olr.iter().filter(|r| **r < 0.1).count();
        let (to, tc) = (o.reached_at_s.unwrap_or(f64::NAN), cl.reached_at_s.unwrap_or(f64::NAN));
        println!(
            "seed {seed}: oracle v {vo:.3} t {to:.1} ex {:.2} | closed t {tc:.1} ({:+.0}%) ex {:.2} | open below r0: {ol_below}/{} median {:.3}",
            exceed(&o),
            100.0 * (tc / to - 1.0),
            exceed(&cl),
            olr.len(),
            {
                let mut s = olr.clone();
                s.sort_by(f64::total_cmp);
                s[s.len() / 2]
            }
        );
        tot.0 += tc / to;
        tot.1 += exceed(&cl) - exceed(&o);
        tot.2 += 1;
    }
    println!("mean time ratio {:.3}, mean exceed diff {:+.2}", tot.0 / tot.2 as f64, tot.1 / tot.2 as f64);
}
