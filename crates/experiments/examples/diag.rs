// Temporary diagnostic: per-run detail of the replay at one terrain and speed.
use lqri_core::Measure;
use lqri_core::regulator::RegulatorLaw;
use lqri_experiments::benchmark::BenchMeasure;
use lqri_experiments::replay::{ReplaySettings, controller, run};
use lqri_replay::{ReplayPlant, builtin, closed_loop};
use lqri_sim::vehicle::VehicleParams;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let terrain = args.get(1).cloned().unwrap_or("asphalt".into());
    let v: f64 = args.get(2).map(|s| s.parse().unwrap()).unwrap_or(0.787);
    let v0: f64 = args.get(3).map(|s| s.parse().unwrap()).unwrap_or(0.5);
    let vlim: f64 = args.get(4).map(|s| s.parse().unwrap()).unwrap_or(1.0);
    let grounds: Vec<_> = builtin::grounds().unwrap().into_iter().filter(|g| g.label == terrain).collect();
    let settings = ReplaySettings {
        at_speeds_mps: &[v],
        law: RegulatorLaw::ScaleFree,
        measure: BenchMeasure { measure: Measure::Ratio, set_point: None },
        seeds: &[2],
    };
    let rep = run(&grounds, &settings, &|_, _| {}).unwrap();
    let sp = &rep.set_points[0];
    let vehicle = VehicleParams::preset("husky").unwrap();
    let mut c = controller(RegulatorLaw::ScaleFree, Measure::Ratio, sp.r0, grounds[0].fs_hz, &vehicle);
    c.regulator.v0_mps = v0;
    c.regulator.v_lim_mps = vlim;
    let mut v_lim_vehicle = vehicle.clone();
    v_lim_vehicle.max_speed_mps = vlim.max(vehicle.max_speed_mps);
    let mut ok = 0;
    let mut diffs = Vec::new();
    let mut prof = vec![(0.0f64, 0.0f64, 0u32); 90];
    let s0: u64 = std::env::var("SEED0").ok().and_then(|x| x.parse().ok()).unwrap_or(2);
    for seed in s0..s0 + 40 {
        let closed = closed_loop::drive(
            "d",
            &mut ReplayPlant::new(&grounds[0], sp.slope_beyond, seed),
            &c,
            &v_lim_vehicle,
            400.0,
        )
        .unwrap();
        let mut open = c.clone();
        open.mode = lqri_core::Mode::OpenLoop;
        open.regulator.v0_mps = v;
        open.regulator.v_lim_mps = vlim.max(v);
        let oracle = closed_loop::drive(
            "d",
            &mut ReplayPlant::new(&grounds[0], sp.slope_beyond, seed),
            &open,
            &v_lim_vehicle,
            400.0,
        )
        .unwrap();
        let mut e: Vec<f64> = oracle.windows.iter().skip(1).map(|x| (x.r / sp.r0).ln()).collect();
        let em = e.iter().sum::<f64>() / e.len() as f64;
        e.sort_by(f64::total_cmp);
        let emed = e[e.len() / 2];
        if std::env::var("ORACLE").is_ok() {
            println!(
                "oracle seed {seed} windows {} mean e {em:+.3} median e {emed:+.3} => const-median law time {:+.3}",
                e.len(),
                (emed / 1.4).exp() - 1.0
            );
        }
        let t = closed.reached_at_s.unwrap();
        let to = oracle.reached_at_s.unwrap();
        let d = t / to - 1.0;
        if d.abs() <= 0.1 {
            ok += 1;
        }
        diffs.push(d);
        let w = &closed.windows;
        if std::env::var("SEED").ok().and_then(|x| x.parse::<u64>().ok()) == Some(seed) {
            let mut prev = v0.ln();
            for (i, x) in w.iter().enumerate() {
                let y = (x.r / sp.r0).ln();
                println!(
                    "{i:3} y {y:+.3} vmax {:.3} dlnv {:+.3} ratio {:+.2} speed {:.3}",
                    x.v_max_mps,
                    x.v_max_mps.ln() - prev,
                    (x.v_max_mps.ln() - prev) / y,
                    x.speed_mps
                );
                prev = x.v_max_mps.ln();
            }
        }
        for (i, x) in w.iter().enumerate().take(90) {
            prof[i].0 += x.v_max_mps.ln();
            prof[i].1 += (x.r / sp.r0).ln();
            prof[i].2 += 1;
        }
        let late: Vec<_> = w.iter().skip(10).collect();
        let at_lim = late.iter().filter(|x| x.v_max_mps >= vlim - 1e-6).count();
        let mean_ln_v = late.iter().map(|x| x.v_max_mps.ln()).sum::<f64>() / late.len() as f64;
        let mean_sp = late.iter().map(|x| x.speed_mps).sum::<f64>() / late.len() as f64;
        let drops = w.windows(2).filter(|p| p[1].v_max_mps < 0.8 * p[0].v_max_mps).count();
        let ys: Vec<f64> = late.iter().map(|x| (x.r / sp.r0).ln()).collect();
        let my = ys.iter().sum::<f64>() / ys.len() as f64;
        let mut s = ys.clone();
        s.sort_by(f64::total_cmp);
        let med = s[s.len() / 2];
        let first10 = w.iter().take(10).map(|x| x.speed_mps).sum::<f64>() / 10.0;
        if std::env::var("QUIET").is_err() {
            println!(
                "seed {seed:2} diff {:+.3} n {} atlim {at_lim} gm_vmax {:.3} mean_speed {:.3} drops>20% {drops} y mean {my:+.3} med {med:+.3} first10 {first10:.3}",
                d,
                w.len(),
                mean_ln_v.exp(),
                mean_sp
            );
        }
    }
    diffs.sort_by(f64::total_cmp);
    for (i, p) in prof.iter().enumerate().step_by(3) {
        if p.2 > 0 {
            println!("w{i:2} vmax {:.3} y {:+.3} n {}", (p.0 / p.2 as f64).exp(), p.1 / p.2 as f64, p.2);
        }
    }
    println!("ok {ok}/40 median {:+.3}", diffs[20]);
}
