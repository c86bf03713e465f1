//! scratch
use lqri_core::Mode;
use lqri_sim::{Scenario, simulate};
fn main() {
    let a: Vec<String> = std::env::args().collect();
    let surf = a[1].clone();
    let ki: f64 = a.get(2).map(|s| s.parse().unwrap()).unwrap_or(4.0);
    let seed: u64 = a.get(3).map(|s| s.parse().unwrap()).unwrap_or(1);
    let mode = if ki == 0.0 { Mode::OpenLoop } else { Mode::ClosedLoop };
    let terr: Vec<(f64, &str)> =
        if surf == "cm" { vec![(0.0, "concrete"), (7.5, "mulch")] } else { vec![(0.0, surf.as_str())] };
    let sc = Scenario::paper("x", &terr, mode, ki.max(0.1), seed);
    let t = std::time::Instant::now();
    let r = simulate(&sc.resolve().unwrap()).unwrap();
    let el = t.elapsed();
    for w in &r.windows {
        print!("{:.0}:{:.2}/{:.2}/{:.2} ", w.t_s, w.r, w.speed_mps, w.v_max_mps);
    }
    if std::env::var("DUMP").is_ok() {
        for row in r.rows.iter().take(150).step_by(3) {
            print!("{:.2}:{:.2}:{:.2} ", row.t_s, row.az_mps2, row.speed_mps);
        }
    }
    println!("\nreached {:?} in {:?}", r.reached_at_s, el);
}
#[allow(dead_code)]
fn dump() {}
