//! scratch
use lqri_experiments::{Experiment, output::oracle_comparisons, run};
fn main() {
    let a: Vec<String> = std::env::args().collect();
    let e = Experiment::from_name(&a[1]).unwrap();
    let n: u64 = a[2].parse().unwrap();
    let mut fails = std::collections::BTreeMap::<String, u32>::new();
    let t = std::time::Instant::now();
    for seed in 1..=n {
        let o = run(e, seed, &|_, _| {}).unwrap();
        let mut line = format!("seed {seed}:");
        for c in &o.claims {
            if !c.pass {
                *fails.entry(c.id.to_string()).or_default() += 1;
                line += &format!(" {}✗[{}]", c.id, c.detail);
            }
        }
        for c in oracle_comparisons(&o) {
            let tr = c.closed_time_s / c.oracle_time_s - 1.0;
            line += &format!(
                " | {} v*={:.2} t{:+.0}% ex {:.2}/{:.2}",
                c.terrain,
                c.oracle_speed_mps,
                100.0 * tr,
                c.oracle_exceed,
                c.closed_exceed
            );
            if !c.time_ok() {
                *fails.entry(format!("time-{}", c.terrain)).or_default() += 1;
            }
            if !c.exceed_ok() {
                *fails.entry(format!("exceed-{}", c.terrain)).or_default() += 1;
            }
        }
        println!("{line}");
    }
    println!("failures over {n} seeds: {fails:?} in {:?}", t.elapsed());
}
