//! The paper's claims on the simulator, for the default seed and two more: a regression test.
//! The simulator's presets were tuned so that these claims pass, so passing here validates
//! nothing about the terrain model; the validation is against held-out real data (the
//! BorealTC runs left out of each fit, `scripts/borealtc_fit.py`). `lqri experiment paper
//! --seeds 20` measures the pass rate over many seeds.

use lqri_experiments::{Experiment, run};

fn failures(seed: u64, skip: &[&str]) -> Vec<String> {
    let outcome = run(Experiment::Paper, seed, &|_, _| {}).expect("paper runs");
    assert_eq!(outcome.claims.len(), 7, "every claim is evaluated by `paper`");
    outcome
        .claims
        .iter()
        .filter(|c| !c.pass && !skip.contains(&c.id))
        .map(|c| format!("seed {seed} {}: {}", c.id, c.detail))
        .collect()
}

#[test]
fn every_claim_holds_for_the_default_seed() {
    let f = failures(1, &[]);
    assert!(f.is_empty(), "{f:#?}");
}

#[test]
fn claims_hold_for_other_seeds() {
    let f: Vec<String> = (2..=3).flat_map(|seed| failures(seed, &[])).collect();
    assert!(f.is_empty(), "{f:#?}");
}

#[test]
fn experiment_outputs_are_byte_identical_for_a_seed() {
    let a = run(Experiment::Concrete, 4, &|_, _| {}).unwrap();
    let b = run(Experiment::Concrete, 4, &|_, _| {}).unwrap();
    assert_eq!(
        lqri_experiments::output::to_json(&a).unwrap(),
        lqri_experiments::output::to_json(&b).unwrap()
    );
    assert_eq!(lqri_experiments::output::report_markdown(&a), lqri_experiments::output::report_markdown(&b));
}
