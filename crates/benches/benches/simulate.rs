//! Criterion benchmarks of the simulator: the paper's 15 m closed-loop run on concrete (about
//! 28 s of driving, terrain generation included), and terrain generation alone.
// A benchmark, not library code: a failed set-up may panic, as in a test.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::indexing_slicing, clippy::panic)]

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use lqri_core::Mode;
use lqri_sim::run::profile_for;
use lqri_sim::{Scenario, simulate};

fn paper_run(c: &mut Criterion) {
    let resolved =
        Scenario::paper("bench", &[(0.0, "concrete")], Mode::ClosedLoop, 4.0, 1).resolve().expect("valid");
    c.bench_function("paper_run_concrete_closed_loop", |b| b.iter(|| black_box(simulate(&resolved))));
    c.bench_function("terrain_25m", |b| b.iter(|| black_box(profile_for(&resolved, 25.0))));
}

criterion_group!(benches, paper_run);
criterion_main!(benches);
