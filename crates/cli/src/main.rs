//! `lqri`: the LQR-I vibration-aware speed controller on the command line. One module per
//! subcommand under [`cmd`] (experiment, simulate, terrain, analyze, gain, bench, config, node,
//! sim-robot); [`failure`] says whose fault an error is (exit 1 or 2); [`config_file`] reads
//! every TOML input. The work itself is in the library crates.

// `eprintln!` and `println!` panic when their stream cannot be written: stderr goes through
// `failure::note`, stdout through `write_stdout`.
#![deny(clippy::print_stderr, clippy::print_stdout)]

/// Appends a line to a `String` of output (formatting into a `String` cannot fail).
macro_rules! outln {
    ($out:expr, $($arg:tt)*) => {{
        use std::fmt::Write as _;
        let _ = writeln!($out, $($arg)*);
    }};
}

mod cmd;
mod config_file;
mod failure;
mod parse;

use std::process::ExitCode;

use clap::{Parser, Subcommand};
use failure::Failure;

// Counts heap allocations so that `lqri bench` can show the control path makes none; only in
// a build that asks for it (`--features count-allocations`).
#[cfg(feature = "count-allocations")]
#[global_allocator]
static ALLOC: lqri_alloc_counter::CountingAllocator = lqri_alloc_counter::CountingAllocator;

/// LQR-I: vibration-aware speed control for unmanned ground vehicles. The paper's experiments,
/// the benchmark and the fault campaign (experiment), one simulated run (simulate),
/// calibration from a robot's logs (tune), log analysis (analyze), terrain curves and fits
/// (terrain), LQR gains (gain), the controller's cost (bench), configuration (config), the
/// ROS 2 node (node) and a simulated ROS 2 robot (sim-robot).
#[derive(Debug, Parser)]
#[command(name = "lqri", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Print A_d, B_d and the finite-horizon LQR gain K for one heading (applied as
    /// u = K(x_des − x): python-control's u = −K e with e = x − x_des).
    Gain(cmd::gain::GainArgs),
    /// Compute the high-frequency content ratio per window of an IMU log (CSV or MCAP).
    Analyze(cmd::analyze::AnalyzeArgs),
    /// Measure the controller's cost per tick, per window and per gain.
    Bench(cmd::bench::BenchArgs),
    /// Print the default configuration, or check a configuration file.
    Config(cmd::config::ConfigArgs),
    /// Run one scenario on the simulator: CSV series and a figure.
    Simulate(cmd::simulate::SimulateArgs),
    /// Terrain tools: the ratio against speed, the oracle speed, and surfaces fitted to real runs.
    #[command(subcommand)]
    Terrain(cmd::terrain::TerrainCommand),
    /// A controller configuration from a robot's own logs: r against speed, r0 and the slope.
    Tune(cmd::tune::TuneArgs),
    /// Reproduce the paper's experiments on the simulator, with figures and the claims C1–C7.
    Experiment(cmd::experiment::ExperimentArgs),
    /// Run the controller as a ROS 2 node (IMU and odometry in; cmd_vel or a Nav2 speed limit out).
    /// ROS arguments follow `--ros-args`: `-r __ns:=/NS`, `-r FROM:=TO`, `-p NAME:=VALUE`
    /// (the configuration's dotted field names, and use_sim_time), `--params-file FILE.yaml`.
    Node(cmd::ros::NodeArgs),
    /// Run the simulator as a ROS 2 robot (IMU and odometry out; cmd_vel in), in real time.
    /// Takes `--ros-args` as `lqri node` does.
    SimRobot(cmd::ros::SimRobotArgs),
}

fn run(cli: &Cli, ros_args: &[String]) -> Result<String, Failure> {
    if !ros_args.is_empty() && !matches!(cli.command, Command::Node(_) | Command::SimRobot(_)) {
        return Err(failure::usage_error("--ros-args: only lqri node and lqri sim-robot take ROS arguments"));
    }
    match &cli.command {
        Command::Gain(a) => cmd::gain::run(a),
        Command::Analyze(a) => cmd::analyze::run(a),
        Command::Bench(a) => cmd::bench::run(a),
        Command::Config(a) => cmd::config::run(a),
        Command::Simulate(a) => cmd::simulate::run(a),
        Command::Terrain(c) => cmd::terrain::run(c),
        Command::Tune(a) => cmd::tune::run(a),
        Command::Experiment(a) => cmd::experiment::run(a),
        Command::Node(a) => cmd::ros::node(a, ros_args),
        Command::SimRobot(a) => cmd::ros::sim_robot(a, ros_args),
    }
}

/// The command line without its `--ros-args … [--]` blocks, and those blocks' arguments (as
/// rcl splits them: `--ros-args` opens a block, a lone `--` closes it).
fn split_ros_args(args: Vec<std::ffi::OsString>) -> Result<(Vec<std::ffi::OsString>, Vec<String>), Failure> {
    let (mut rest, mut ros, mut inside) = (Vec::new(), Vec::new(), false);
    for arg in args {
        if arg == "--ros-args" {
            inside = true;
        } else if inside && arg == "--" {
            inside = false;
        } else if inside {
            let text = arg
                .into_string()
                .map_err(|a| failure::usage_error(format!("--ros-args: {a:?} is not UTF-8 text")))?;
            ros.push(text);
        } else {
            rest.push(arg);
        }
    }
    Ok((rest, ros))
}

fn main() -> ExitCode {
    // A node's signal handlers before anything else (its errors, if any, come again where
    // the node asks for the flag).
    if std::env::args_os().nth(1).is_some_and(|c| c == "node" || c == "sim-robot") {
        let _ = cmd::ros::shutdown_flag();
    }
    let (argv, ros_args) = match split_ros_args(std::env::args_os().collect()) {
        Ok(split) => split,
        Err(failure) => {
            failure::note(&format!("lqri: {failure}"));
            return ExitCode::from(failure.code);
        }
    };
    let cli = match Cli::try_parse_from(argv) {
        Ok(cli) => cli,
        // Help, the version, or a usage error: clap's text and code, unless the text cannot be
        // written (`lqri --help > /dev/full` said nothing and exited 0).
        // A usage error keeps its code when stderr is gone; help to a reader that went away
        // (`lqri analyze --help | head`) is not an error.
        Err(e) => {
            let code = ExitCode::from(u8::try_from(e.exit_code()).unwrap_or(failure::EXIT_USAGE));
            return match e.print() {
                Ok(()) => code,
                Err(_) if e.use_stderr() => code,
                Err(io) if io.kind() == std::io::ErrorKind::BrokenPipe => code,
                Err(_) => ExitCode::from(failure::EXIT_DATA),
            };
        }
    };
    // A node runs until a signal, often with its output into a pipe: one nobody reads must not
    // keep it from exiting once it stopped (the robot was already told to stop).
    let until_signal = matches!(cli.command, Command::Node(_) | Command::SimRobot(_));
    let result = run(&cli, &ros_args);
    let code = match &result {
        Ok(_) => ExitCode::SUCCESS,
        Err(failure) => ExitCode::from(failure.code),
    };
    let report = move || match result {
        Ok(text) => write_stdout(&text),
        Err(failure) => {
            failure::note(&format!("lqri: {failure}"));
            code
        }
    };
    if until_signal { within(std::time::Duration::from_secs(1), report).unwrap_or(code) } else { report() }
}

/// `f` on a thread of its own, waited for at most `limit` (`None`: it did not finish then,
/// and is left behind as the process exits).
fn within(limit: std::time::Duration, f: impl FnOnce() -> ExitCode + Send + 'static) -> Option<ExitCode> {
    let (tx, rx) = std::sync::mpsc::channel();
    std::thread::Builder::new().spawn(move || tx.send(f())).ok()?;
    rx.recv_timeout(limit).ok()
}

/// Writes the output; a reader that went away (`lqri analyze … | head`) is not an error.
fn write_stdout(text: &str) -> ExitCode {
    use std::io::Write;
    let mut stdout = std::io::stdout().lock();
    // A table names files and labels as given: their control characters are escaped too
    // (JSON escapes its own).
    let text = lqri_core::error::terminal_safe(text);
    match stdout.write_all(text.as_bytes()).and_then(|()| stdout.flush()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => ExitCode::SUCCESS,
        Err(e) => {
            failure::note(&format!("lqri: cannot write the output: {e}"));
            ExitCode::from(failure::EXIT_DATA)
        }
    }
}
