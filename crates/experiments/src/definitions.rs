//! Which runs each experiment is made of (paper §5; SPEC §9).

use lqri_core::Mode;
use lqri_sim::Scenario;

/// The experiments `lqri experiment` knows.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Experiment {
    /// Fig. 4–5: open and closed loop (K_i = 4) on concrete.
    Concrete,
    /// Fig. 6–7: open and closed loop (K_i = 4) on grass.
    Grass,
    /// Open and closed loop (K_i = 4) on mulch.
    Mulch,
    /// Fig. 8–9: 15 m with a transition from concrete to mulch at 7.5 m; closed loop K_i = 2.
    ConcreteMulch,
    /// Closed loop on concrete with K_i ∈ {1, 2, 4, 8, 16, 32} (the tuning remarks of §4.3).
    KiSweep,
    /// All of the above.
    Paper,
}

/// Gains of the K_i sweep.
pub const KI_SWEEP: [f64; 6] = [1.0, 2.0, 4.0, 8.0, 16.0, 32.0];
/// Distance of the concrete→mulch transition, m.
pub const TRANSITION_M: f64 = 7.5;

impl Experiment {
    /// Every name, in the order `paper` runs them.
    pub const ALL: [Experiment; 6] = [
        Experiment::Concrete,
        Experiment::Grass,
        Experiment::Mulch,
        Experiment::ConcreteMulch,
        Experiment::KiSweep,
        Experiment::Paper,
    ];

    /// The experiment called `name`.
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|e| e.name() == name)
    }

    /// Its command-line name.
    pub fn name(self) -> &'static str {
        match self {
            Experiment::Concrete => "concrete",
            Experiment::Grass => "grass",
            Experiment::Mulch => "mulch",
            Experiment::ConcreteMulch => "concrete-mulch",
            Experiment::KiSweep => "ki-sweep",
            Experiment::Paper => "paper",
        }
    }

    /// The runs, each a paper scenario with `seed`.
    pub fn runs(self, seed: u64) -> Vec<RunSpec> {
        let pair = |surface: &'static str, ki: f64| {
            vec![
                RunSpec::new(&format!("{surface}-open-loop"), &[(0.0, surface)], Mode::OpenLoop, ki, seed),
                RunSpec::new(
                    &format!("{surface}-closed-loop"),
                    &[(0.0, surface)],
                    Mode::ClosedLoop,
                    ki,
                    seed,
                ),
            ]
        };
        match self {
            Experiment::Concrete => pair("concrete", 4.0),
            Experiment::Grass => pair("grass", 4.0),
            Experiment::Mulch => pair("mulch", 4.0),
            Experiment::ConcreteMulch => {
                let surfaces = [(0.0, "concrete"), (TRANSITION_M, "mulch")];
                vec![
                    RunSpec::new("concrete-mulch-open-loop", &surfaces, Mode::OpenLoop, 2.0, seed),
                    RunSpec::new("concrete-mulch-closed-loop", &surfaces, Mode::ClosedLoop, 2.0, seed),
                ]
            }
            Experiment::KiSweep => KI_SWEEP
                .iter()
                .map(|&ki| {
                    RunSpec::new(
                        &format!("ki-sweep-ki{ki}"),
                        &[(0.0, "concrete")],
                        Mode::ClosedLoop,
                        ki,
                        seed,
                    )
                })
                .collect(),
            Experiment::Paper => Self::ALL[..5].iter().flat_map(|e| e.runs(seed)).collect(),
        }
    }

    /// The single surfaces whose oracle speed the experiment compares with.
    pub fn oracle_terrains(self) -> Vec<&'static str> {
        match self {
            Experiment::Concrete | Experiment::KiSweep => vec!["concrete"],
            Experiment::Grass => vec!["grass"],
            Experiment::Mulch => vec!["mulch"],
            Experiment::ConcreteMulch => vec!["concrete", "mulch"],
            Experiment::Paper => vec!["concrete", "grass", "mulch"],
        }
    }
}

/// One run of an experiment.
#[derive(Debug, Clone, PartialEq)]
pub struct RunSpec {
    /// Its name (files are named after it).
    pub name: String,
    /// The scenario.
    pub scenario: Scenario,
}

impl RunSpec {
    fn new(name: &str, surfaces: &[(f64, &str)], mode: Mode, ki: f64, seed: u64) -> Self {
        Self { name: name.to_owned(), scenario: Scenario::paper(name, surfaces, mode, ki, seed) }
    }
}
