//! `lqri experiment`: the paper's experiments on the simulator, with figures and the claims.

use std::io::IsTerminal;
use std::path::PathBuf;

use anyhow::Context;
use clap::Args;
use lqri_experiments::{Experiment, output};

use crate::failure::{Classify, Failure, usage_error};

/// Flags of `lqri experiment`.
#[derive(Debug, Args)]
pub struct ExperimentArgs {
    /// concrete, grass, mulch, concrete-mulch, ki-sweep, or paper (all of them).
    name: String,
    /// Folder for figures, CSV series and report.md [default: out/NAME].
    #[arg(long)]
    out: Option<PathBuf>,
    /// Seed of every run.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// One JSON object on stdout instead of the table.
    #[arg(long)]
    json: bool,
}

/// Runs `lqri experiment`.
pub fn run(args: &ExperimentArgs) -> Result<String, Failure> {
    let experiment = Experiment::from_name(&args.name).ok_or_else(|| {
        let known: Vec<&str> = Experiment::ALL.iter().map(|e| e.name()).collect();
        usage_error(format!("unknown experiment `{}`: known are {}", args.name, known.join(", ")))
    })?;
    let bar = std::io::stderr().is_terminal().then(|| {
        let bar = indicatif::ProgressBar::new(0);
        bar.set_style(
            indicatif::ProgressStyle::with_template("{prefix} [{bar:30}] {pos}/{len} runs {elapsed}")
                .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
        );
        bar.set_prefix(format!("experiment {}", experiment.name()));
        bar
    });
    let progress = |done: usize, total: usize| {
        if let Some(b) = &bar {
            b.set_length(total as u64);
            b.set_position(done as u64);
        }
    };
    let outcome = lqri_experiments::run(experiment, args.seed, &progress).usage()?;
    if let Some(b) = &bar {
        b.finish_and_clear();
    }
    let dir = args.out.clone().unwrap_or_else(|| PathBuf::from("out").join(experiment.name()));
    output::write_all(&outcome, &dir).with_context(|| format!("writing {}", dir.display())).data()?;
    if args.json {
        return output::to_json(&outcome).data().map(|mut s| {
            s.push('\n');
            s
        });
    }
    let mut out = output::claims_table(&outcome);
    outln!(out, "wrote figures, CSV series and report.md to {}", dir.display());
    Ok(out)
}
