//! The paper's claims on the simulator for seeds 2 and 3: a regression test.
//! The simulator's presets were tuned so that these claims pass, so passing here validates
//! nothing about the terrain model; the validation is against held-out real data (the
//! BorealTC runs left out of each fit, `scripts/borealtc_fit.py`). `lqri experiment paper
//! --seeds 20` measures the pass rate over many seeds.
//!
//! The default seed's claims are checked where the docs show them: `docs/EXPERIMENTS.md` runs
//! `lqri experiment paper` and shows "7 of 7 claims pass" (the binary's docs test), so they are
//! not run a second time here.
// A test file: clippy.toml lets tests unwrap and index, and this marks its helpers as tests
// too (clippy counts only `#[test]` functions and `cfg(test)` items: rust-clippy#13981).
#![cfg(test)]

use std::sync::OnceLock;

use lqri_experiments::{Experiment, Outcome, run};

/// Seeds 2 and 3 of `paper`, each run once for all the tests of this file.
fn paper(seed: u64) -> &'static Outcome {
    static OUTCOMES: [OnceLock<Outcome>; 2] = [OnceLock::new(), OnceLock::new()];
    let index = usize::try_from(seed - 2).expect("seed 2 or 3");
    OUTCOMES[index].get_or_init(|| run(Experiment::Paper, seed, &|_, _| {}).expect("paper runs"))
}

fn failures(seed: u64) -> Vec<String> {
    let outcome = paper(seed);
    assert_eq!(outcome.claims.len(), 7, "every claim is evaluated by `paper`");
    outcome.claims.iter().filter(|c| !c.pass).map(|c| format!("seed {seed} {}: {}", c.id, c.detail)).collect()
}

#[test]
fn claims_hold_for_other_seeds() {
    let f: Vec<String> = (2..=3).flat_map(failures).collect();
    assert!(f.is_empty(), "{f:#?}");
}

#[test]
fn a_run_is_the_same_whichever_experiment_runs_it() {
    // Determinism across threads and experiments: `concrete` alone (two runs and an oracle on
    // all cores) gives what `paper`, fourteen runs and three oracles in parallel, gave for them.
    let alone = run(Experiment::Concrete, 2, &|_, _| {}).unwrap();
    let within = paper(2);
    assert_eq!(alone.runs.len(), 2);
    for (a, b) in alone.runs.iter().zip(&within.runs) {
        assert_eq!((&a.spec, &a.result, &a.metrics), (&b.spec, &b.result, &b.metrics));
    }
    assert_eq!(alone.oracles[0], within.oracles[0]);
    assert_eq!(alone.oracles[0].terrain, "concrete");
}
