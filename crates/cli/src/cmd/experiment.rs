//! `lqri experiment`: the paper's experiments on the simulator, with figures and the claims.

use std::io::IsTerminal;
use std::path::PathBuf;

use anyhow::Context;
use clap::Args;
use indicatif::ProgressBar;
use lqri_experiments::{Experiment, output};

use crate::failure::{Classify, Failure, usage_error};

/// Flags of `lqri experiment`.
#[derive(Debug, Args)]
pub struct ExperimentArgs {
    /// concrete, grass, mulch, concrete-mulch, ki-sweep, paper (all of them), faults (the
    /// node under injected faults, invariants checked on every tick), benchmark (50 m runs
    /// on every terrain of a vehicle against the oracle), or replay (the same on real
    /// recorded ground).
    pub(crate) name: String,
    /// `replay`: recorded runs of one terrain at constant speeds, as `lqri tune` reads them
    /// (IMU.csv,WHEELS.csv pairs, MCAP files, rosbag2 folders) [default: the built-in
    /// BorealTC runs, one terrain each].
    #[arg(value_name = "LOG")]
    pub(crate) logs: Vec<String>,
    /// `replay`: a terrain label per LOG, in order [default: each LOG its own terrain].
    #[arg(long)]
    pub(crate) label: Vec<String>,
    /// `replay`: a speed to choose the set point for, m/s (repeatable) [default: each
    /// terrain's recorded speeds].
    #[arg(long, value_name = "V")]
    pub(crate) at_speed_mps: Vec<f64>,
    /// Folder for figures, CSV series and report.md [default: out/NAME].
    #[arg(long)]
    pub(crate) out: Option<PathBuf>,
    /// Seed of every run.
    #[arg(long, default_value_t = 1)]
    pub(crate) seed: u64,
    /// Run seeds SEED … SEED+N−1 and report how often each claim and quality bar holds
    /// (the paper's experiments then write no figures; benchmark draws all its runs in one).
    #[arg(long, value_name = "N")]
    pub(crate) seeds: Option<u64>,
    /// One JSON object on stdout instead of the table.
    #[arg(long)]
    pub(crate) json: bool,
    /// Also write every run to one ROS 2 MCAP file, each under /<run name> (with `-` as `_`).
    #[arg(long, value_name = "FILE")]
    pub(crate) mcap: Option<PathBuf>,
    /// `faults`: how many runs [default: 1000].
    #[arg(long, value_name = "N")]
    pub(crate) runs: Option<usize>,
    /// `benchmark`: the robot, jackal or husky.
    #[arg(long)]
    pub(crate) vehicle: Option<String>,
    /// `benchmark`, `replay`: the regulator's law, paper or scale-free [default: scale-free].
    #[arg(long)]
    pub(crate) regulator: Option<String>,
    /// `benchmark`, `replay`: the window measure regulated, ratio (the paper's r) or iso2631
    /// (ISO 2631-1's a_w, m/s²) [default: ratio].
    #[arg(long)]
    pub(crate) measure: Option<String>,
    /// `benchmark`, `replay` with `--measure iso2631`: the set point a_w, m/s², the same for
    /// every robot and terrain, or an ISO 2631-1 Annex C class it keeps the ride within
    /// (not-uncomfortable: 0.315, a-little-uncomfortable: 0.5, fairly-uncomfortable: 0.8,
    /// uncomfortable: 1.25, very-uncomfortable: 2) [default: 0.5].
    #[arg(long, value_name = "A", allow_hyphen_values = true)]
    pub(crate) target_aw_mps2: Option<String>,
    /// `benchmark`, `replay` with `--measure iso2631`: regulate ISO 2631-1's vector sum over
    /// the IMU's (or the recordings') x, y and z (Wd, Wd, Wk) with the factors KX,KY,KZ
    /// [default: 1,1,1, comfort].
    #[arg(long, value_name = "KX,KY,KZ", num_args = 0..=1, default_missing_value = "1,1,1")]
    pub(crate) vector_sum: Option<String>,
}

impl ExperimentArgs {
    /// Whether an option only `benchmark` and `replay` take was given.
    pub(crate) fn has_measure(&self) -> bool {
        self.measure.is_some() || self.target_aw_mps2.is_some() || self.vector_sum.is_some()
    }
}

/// The folder `experiment NAME` writes its files to, checked before any work: `--out`, or
/// `out/NAME` unless `--json` alone says the output is the JSON (then `None`).
pub(crate) fn output_folder(args: &ExperimentArgs, name: &str) -> Result<Option<PathBuf>, Failure> {
    match &args.out {
        Some(given) => crate::failure::require_out_folder(given).map(|()| Some(given.clone())),
        None if args.json => Ok(None),
        None => {
            let default = PathBuf::from("out").join(name);
            crate::failure::require_default_out_folder(&default).map(|()| Some(default))
        }
    }
}

pub(crate) fn progress_bar(what: &str, unit: &str) -> Option<indicatif::ProgressBar> {
    std::io::stderr().is_terminal().then(|| {
        let bar = indicatif::ProgressBar::new(0);
        bar.set_style(
            indicatif::ProgressStyle::with_template(&format!(
                "{{prefix}} [{{bar:30}}] {{pos}}/{{len}} {unit} {{elapsed}}"
            ))
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
        );
        bar.set_prefix(what.to_owned());
        bar
    })
}

/// A run of `total` is `done`: the bar, if there is one, says so.
pub(crate) fn advance(bar: Option<&ProgressBar>, done: usize, total: usize) {
    if let Some(b) = bar {
        b.set_length(total as u64);
        b.set_position(done as u64);
    }
}

/// `lqri experiment faults`.
fn faults(args: &ExperimentArgs) -> Result<String, Failure> {
    let runs = args.runs.unwrap_or(1000);
    if !(1..=100_000).contains(&runs) {
        return Err(lqri_core::ConfigError::new("--runs", runs, "1 to 100000")).usage();
    }
    if args.seeds.is_some()
        || args.mcap.is_some()
        || args.vehicle.is_some()
        || args.regulator.is_some()
        || args.has_measure()
    {
        return Err(usage_error(
            "experiment faults takes --runs, --seed, --json and --out (not --seeds, --mcap, --vehicle, --regulator, \
             --measure, --target-aw-mps2 or --vector-sum)",
        ));
    }
    if let Some(dir) = &args.out {
        crate::failure::require_out_folder(dir)?;
    }
    let bar = progress_bar("experiment faults", "runs");
    if let Some(b) = &bar {
        b.set_length(runs as u64);
    }
    let started = std::time::Instant::now();
    let campaign = lqri_faults::campaign(runs, args.seed, args.out.as_deref(), &|| {
        if let Some(b) = &bar {
            b.inc(1);
        }
    });
    if let Some(b) = &bar {
        b.finish_and_clear();
    }
    let campaign = campaign
        .with_context(|| {
            format!("writing {}", args.out.as_deref().map(|p| p.display().to_string()).unwrap_or_default())
        })
        .data()?;
    if let Some(dir) = &args.out {
        crate::failure::note(&format!("wrote {} run CSV files to {}", campaign.runs.len(), dir.display()));
    }
    let out = if args.json {
        format!("{}\n", serde_json::to_string(&campaign.to_json()).data()?)
    } else {
        let mut t = campaign.table();
        t += &format!("{:.1} s of compute\n", started.elapsed().as_secs_f64());
        t
    };
    if campaign.violations_total > 0 {
        // The report is the evidence: it goes to stdout as always, and the exit code says.
        let _ = std::io::Write::write_all(
            &mut std::io::stdout().lock(),
            lqri_core::error::terminal_safe(&out).as_bytes(),
        );
        return Err(anyhow::anyhow!("{} invariant violations", campaign.violations_total)).data();
    }
    Ok(out)
}

/// Seeds `first` … `first + n − 1` of `--seed first --seeds n`, n from 1 to 1000.
pub(crate) fn seed_range(first: u64, n: u64) -> Result<std::ops::RangeInclusive<u64>, Failure> {
    if !(1..=1000).contains(&n) {
        return Err(lqri_core::ConfigError::new("--seeds", n, "1 to 1000")).usage();
    }
    let Some(last) = first.checked_add(n - 1) else {
        return Err(usage_error(format!(
            "--seed {first} --seeds {n}: the seeds would run past {}; give a smaller --seed",
            u64::MAX
        )));
    };
    Ok(first..=last)
}

/// `--seeds N`: the experiment over seeds SEED … SEED+N−1, and how often each claim and bar
/// holds; `done` hears each finished seed.
fn seeds(
    args: &ExperimentArgs,
    experiment: Experiment,
    n: u64,
    done: &dyn Fn(),
) -> Result<output::Robustness, Failure> {
    if args.mcap.is_some() {
        return Err(usage_error("--mcap records the runs of one seed; give it without --seeds"));
    }
    // The range is checked before anything is sized by it (`--seeds 10⁹` reserved 128 GB).
    let range = seed_range(args.seed, n)?;
    let mut outcomes = Vec::new();
    for seed in range {
        // A built-in experiment that fails is the project's fault, not the user's usage.
        outcomes.push(lqri_experiments::run(experiment, seed, &|_, _| {}).data()?);
        done();
    }
    Ok(output::Robustness::new(&outcomes))
}

/// Runs `lqri experiment`.
pub fn run(args: &ExperimentArgs) -> Result<String, Failure> {
    if args.name != "replay"
        && (!args.logs.is_empty() || !args.label.is_empty() || !args.at_speed_mps.is_empty())
    {
        return Err(usage_error(format!(
            "LOGs, --label and --at-speed-mps are for experiment replay, not {}",
            args.name
        )));
    }
    if args.name == "faults" {
        return faults(args);
    }
    if args.name == "benchmark" {
        return super::benchmark::run(args);
    }
    if args.name == "replay" {
        return super::replay::run(args);
    }

    if args.vehicle.is_some() || args.regulator.is_some() || args.has_measure() {
        return Err(usage_error(
            "--regulator, --measure, --target-aw-mps2 and --vector-sum are for experiment benchmark and replay, \
             --vehicle for benchmark alone",
        ));
    }
    let experiment = Experiment::from_name(&args.name).ok_or_else(|| {
        let known: Vec<&str> = Experiment::ALL.iter().map(|e| e.name()).collect();
        usage_error(format!(
            "unknown experiment `{}`: known are {}, faults, benchmark, replay",
            args.name,
            known.join(", ")
        ))
    })?;
    if args.runs.is_some() {
        return Err(usage_error(format!(
            "--runs is for experiment faults; experiment {} takes --seed, --seeds, --json, --out and --mcap",
            experiment.name()
        )));
    }
    let bar = progress_bar(&format!("experiment {}", experiment.name()), "runs");
    match args.seeds {
        Some(n) => many_seeds(args, experiment, n, bar.as_ref()),
        None => one_seed(args, experiment, bar.as_ref()),
    }
}

/// `--seeds N`: how often each claim and quality bar holds over the seeds.
fn many_seeds(
    args: &ExperimentArgs,
    experiment: Experiment,
    n: u64,
    bar: Option<&ProgressBar>,
) -> Result<String, Failure> {
    seed_range(args.seed, n)?;
    // Before the seeds run: their report goes there.
    if let Some(dir) = &args.out {
        crate::failure::require_out_folder(dir)?;
    }
    if let Some(b) = bar {
        b.set_length(n);
    }
    let summary = seeds(args, experiment, n, &|| {
        if let Some(b) = bar {
            b.inc(1);
        }
    });
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    let summary = summary?;
    let json = format!("{}\n", serde_json::to_string(&summary).data()?);
    if let Some(dir) = &args.out {
        write_seeds_report(dir, experiment, args.seed, n, &summary.table(), &json)?;
    }
    Ok(if args.json { json } else { summary.table() })
}

/// One seed: the claims, figures, CSV series, `report.md`, and the runs as MCAP if asked.
fn one_seed(
    args: &ExperimentArgs,
    experiment: Experiment,
    bar: Option<&ProgressBar>,
) -> Result<String, Failure> {
    let progress = |done: usize, total: usize| {
        if let Some(b) = bar {
            b.set_length(total as u64);
            b.set_position(done as u64);
        }
    };
    // With --json the output is the JSON: files only where --out says.
    let written = output_folder(args, experiment.name())?;
    let write_files = written.is_some();
    let dir = written.unwrap_or_else(|| PathBuf::from("out").join(experiment.name()));
    if let Some(mcap) = &args.mcap {
        crate::failure::require_mcap_name(mcap, &dir)?;
    }
    let outcome = lqri_experiments::run(experiment, args.seed, &progress).data()?;
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    if write_files {
        output::write_all(&outcome, &dir).with_context(|| format!("writing {}", dir.display())).data()?;
        crate::failure::note(&format!("wrote figures, CSV series and report.md to {}", dir.display()));
    }
    if let Some(path) = &args.mcap {
        let runs: Vec<&lqri_sim::RunResult> = outcome.runs.iter().map(|r| &r.result).collect();
        let about = std::collections::BTreeMap::from([
            ("command".to_owned(), format!("lqri experiment {}", experiment.name())),
            ("seed".to_owned(), args.seed.to_string()),
        ]);
        lqri_sim_robot::mcap_run::write_file(path, &runs, about).data()?;
        crate::failure::note(&format!("wrote {}", path.display()));
    }
    if args.json {
        return output::to_json(&outcome).data().map(|mut s| {
            s.push('\n');
            s
        });
    }
    let mut out = output::claims_table(&outcome);
    outln!(
        out,
        "simulated {:.0} s of driving in {:.3} s of compute ({:.0}× real time per core)",
        outcome.simulated_s,
        outcome.compute_s,
        outcome.simulated_s / outcome.compute_s.max(1e-9)
    );
    Ok(out)
}

/// `--seeds N --out DIR`: the table as `DIR/seeds-S-N.md` and the JSON beside it.
fn write_seeds_report(
    dir: &std::path::Path,
    experiment: Experiment,
    first: u64,
    n: u64,
    table: &str,
    json: &str,
) -> Result<(), Failure> {
    std::fs::create_dir_all(dir).with_context(|| format!("{}: cannot create", dir.display())).data()?;
    let stem = dir.join(format!("{}-seeds-{first}-{}", experiment.name(), first + n - 1));
    let md = stem.with_extension("md");
    let text = format!(
        "# lqri experiment {} over seeds {first}–{}\n\n```text\n{table}```\n",
        experiment.name(),
        first + n - 1
    );
    lqri_files::write_text(&md, &text).with_context(|| format!("{}: cannot write", md.display())).data()?;
    let js = stem.with_extension("json");
    lqri_files::write_text(&js, json).with_context(|| format!("{}: cannot write", js.display())).data()?;
    crate::failure::note(&format!("wrote {} and {}", md.display(), js.display()));
    Ok(())
}
