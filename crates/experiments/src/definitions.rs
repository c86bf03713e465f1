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
        let pair = |surface: &'static str| {
            [Mode::OpenLoop, Mode::ClosedLoop]
                .map(|mode| RunSpec::new(RunId::Single { surface, mode }, seed))
                .to_vec()
        };
        match self {
            Experiment::Concrete => pair("concrete"),
            Experiment::Grass => pair("grass"),
            Experiment::Mulch => pair("mulch"),
            Experiment::ConcreteMulch => [Mode::OpenLoop, Mode::ClosedLoop]
                .map(|mode| RunSpec::new(RunId::ConcreteMulch { mode }, seed))
                .to_vec(),
            Experiment::KiSweep => {
                KI_SWEEP.iter().map(|&ki| RunSpec::new(RunId::KiSweep { ki: ki as u8 }, seed)).collect()
            }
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

/// Which run of an experiment: the claims find runs by this, not by their file names.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum RunId {
    /// 15 m on one surface, open or closed loop (K_i = 4).
    Single {
        /// The surface preset.
        surface: &'static str,
        /// Open or closed loop.
        mode: Mode,
    },
    /// 15 m from concrete to mulch at 7.5 m (K_i = 2).
    ConcreteMulch {
        /// Open or closed loop.
        mode: Mode,
    },
    /// Closed loop on concrete at one gain of the sweep.
    KiSweep {
        /// K_i.
        ki: u8,
    },
}

impl RunId {
    /// Its name: the run's files are named after it.
    pub fn name(self) -> String {
        match self {
            RunId::Single { surface, mode } => format!("{surface}-{}", mode.as_str()),
            RunId::ConcreteMulch { mode } => format!("concrete-mulch-{}", mode.as_str()),
            RunId::KiSweep { ki } => format!("ki-sweep-ki{ki}"),
        }
    }

    /// Its surfaces, each from where it starts, m.
    fn surfaces(self) -> Vec<(f64, &'static str)> {
        match self {
            RunId::Single { surface, .. } => vec![(0.0, surface)],
            RunId::ConcreteMulch { .. } => vec![(0.0, "concrete"), (TRANSITION_M, "mulch")],
            RunId::KiSweep { .. } => vec![(0.0, "concrete")],
        }
    }

    /// Its mode and gain.
    fn mode_ki(self) -> (Mode, f64) {
        match self {
            RunId::Single { mode, .. } => (mode, 4.0),
            RunId::ConcreteMulch { mode } => (mode, 2.0),
            RunId::KiSweep { ki } => (Mode::ClosedLoop, f64::from(ki)),
        }
    }
}

/// One run of an experiment.
#[derive(Debug, Clone, PartialEq)]
pub struct RunSpec {
    /// Which run it is.
    pub id: RunId,
    /// Its name (files are named after it).
    pub name: String,
    /// The scenario.
    pub scenario: Scenario,
}

impl RunSpec {
    fn new(id: RunId, seed: u64) -> Self {
        let name = id.name();
        let (mode, ki) = id.mode_ki();
        Self { id, scenario: Scenario::paper(&name, &id.surfaces(), mode, ki, seed), name }
    }
}
