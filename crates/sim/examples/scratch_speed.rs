//! scratch
use lqri_core::Mode;
use lqri_sim::run::profile_for;
use lqri_sim::{Scenario, simulate};
fn main() {
    let surf = std::env::args().nth(1).unwrap_or("concrete".into());
    let sc = Scenario::paper("x", &[(0.0, surf.as_str())], Mode::ClosedLoop, 4.0, 1);
    let res = sc.resolve().unwrap();
    let mut best = f64::MAX;
    let mut bestp = f64::MAX;
    let mut simt = 0.0;
    for _ in 0..30 {
        let t = std::time::Instant::now();
        let _p = profile_for(&res, 25.0).unwrap();
        bestp = bestp.min(t.elapsed().as_secs_f64());
        let t = std::time::Instant::now();
        let r = simulate(&res).unwrap();
        best = best.min(t.elapsed().as_secs_f64());
        simt = r.rows.last().unwrap().t_s;
    }
    println!(
        "{surf}: profile {:.2} ms; run of {simt:.1} s in {:.2} ms: {:.0}x real time",
        bestp * 1e3,
        best * 1e3,
        simt / best
    );
}
