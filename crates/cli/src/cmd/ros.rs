//! `lqri node` and `lqri sim-robot`: the controller as a ROS 2 node, and the simulator as a
//! stand-in robot for it.

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::AtomicBool;

use anyhow::Context;
use clap::{Args, ValueEnum};
use lqri_node::{CmdType, NodeConfig, NodeMode, SystemClock};
use lqri_sim_robot::RobotOptions;

use crate::failure::{Classify, Failure};

/// `--mode`.
#[derive(Debug, Clone, Copy, ValueEnum)]
pub enum ModeArg {
    /// Track the waypoints; publish the limited command.
    Track,
    /// Publish V_max as a Nav2 SpeedLimit; no tracking.
    Limit,
}

/// `--cmd-type`.
#[derive(Debug, Clone, Copy, ValueEnum)]
pub enum CmdTypeArg {
    /// geometry_msgs/msg/TwistStamped on Jazzy and later, geometry_msgs/msg/Twist on Humble
    /// and Iron, from ROS_DISTRO (Twist without it).
    Auto,
    /// geometry_msgs/msg/Twist (Humble, Iron).
    Twist,
    /// geometry_msgs/msg/TwistStamped (Jazzy and later).
    TwistStamped,
}

/// Flags shared by both commands: they override the configuration file, and ROS arguments
/// (`--ros-args -r __ns:=/NS -p NAME:=VALUE --params-file FILE.yaml`) override them.
#[derive(Debug, Args)]
pub struct RosFlags {
    /// Node configuration (TOML: [ros] and [controller]), or a controller configuration alone
    /// (`lqri config`, `lqri tune`) with the default [ros] [default: a stock Clearpath J100's
    /// topics and track width].
    #[arg(long)]
    config: Option<PathBuf>,
    /// Namespace of the topics: NS/platform/sensors/imu_0/data, NS/platform/odom/filtered,
    /// NS/cmd_vel, NS/speed_limit (the same as `--ros-args -r __ns:=/NS`).
    #[arg(long, value_name = "NS")]
    namespace: Option<String>,
    /// Message type of the command [default: auto, the type ROS_DISTRO's robots take].
    #[arg(long, value_enum)]
    cmd_type: Option<CmdTypeArg>,
}

/// Flags of `lqri node`.
#[derive(Debug, Args)]
pub struct NodeArgs {
    #[command(flatten)]
    ros: RosFlags,
    /// Track waypoints (publish cmd_vel) or limit (publish a Nav2 SpeedLimit).
    #[arg(long, value_enum)]
    mode: Option<ModeArg>,
    /// One waypoint X,Y in metres in the odometry frame (replaces the configuration's).
    #[arg(long, value_name = "X,Y", allow_hyphen_values = true)]
    goal: Option<String>,
    /// Print the node configuration it would run (the defaults, the file, the flags and the
    /// ROS arguments), validated, as TOML, and stop without starting DDS.
    #[arg(long)]
    print_config: bool,
    /// Record every message the node takes and sends to this new MCAP file (with the
    /// configuration in its metadata); `lqri analyze` and `lqri tune` read it.
    #[arg(long, value_name = "FILE.mcap")]
    record: Option<PathBuf>,
    /// Stop once the goal is reached (track mode), as on SIGINT: a final zero command, the
    /// report, and a complete recording. For a run recorded to be tuned on.
    #[arg(long)]
    exit_on_arrival: bool,
}

/// Flags of `lqri sim-robot`.
#[derive(Debug, Args)]
pub struct SimRobotArgs {
    #[command(flatten)]
    ros: RosFlags,
    /// Scenario (TOML) whose vehicle and terrain the robot has [default: the paper's Jackal on
    /// concrete].
    #[arg(long)]
    scenario: Option<PathBuf>,
    /// Stop publishing the IMU after this many seconds (to see a controller's watchdog act).
    #[arg(long, value_name = "S", allow_negative_numbers = true)]
    mute_imu_after_s: Option<f64>,
}

fn load_config(flags: &RosFlags) -> Result<NodeConfig, Failure> {
    let mut config = match &flags.config {
        Some(path) => read_config(path)?,
        None => NodeConfig::default(),
    };
    if let Some(ns) = &flags.namespace {
        config.ros.namespace = ns.clone();
    }
    if let Some(t) = flags.cmd_type {
        config.ros.cmd_type = match t {
            CmdTypeArg::Auto => CmdType::Auto,
            CmdTypeArg::Twist => CmdType::Twist,
            CmdTypeArg::TwistStamped => CmdType::TwistStamped,
        };
    }
    Ok(config)
}

/// The ROS arguments applied to `config`, after the file and the flags; what they say is
/// told on stderr as `who: …`.
fn apply_ros_args(
    config: &mut NodeConfig,
    ros_args: &[String],
    who: &str,
) -> Result<lqri_node::RosArgs, Failure> {
    let parsed = lqri_node::RosArgs::parse(ros_args).usage()?;
    if ros_args.is_empty() {
        return Ok(parsed);
    }
    // A file is read as a --config file is, and fails with its code: 1 when it cannot be
    // read, 2 when it is too large, empty or not UTF-8.
    let read_code = std::cell::Cell::new(crate::failure::EXIT_DATA);
    let read = |path: &Path| {
        crate::config_file::read_text(path).map_err(|f| {
            read_code.set(f.code);
            f.to_string()
        })
    };
    let notes = parsed.apply(config, &read).map_err(|e| match e {
        lqri_node::ParamError::Read(_) => Failure { code: read_code.get(), error: e.into() },
        e => crate::failure::usage_error(e),
    })?;
    for note in notes {
        crate::failure::note(&format!("{who}: {note}"));
    }
    Ok(parsed)
}

/// A node configuration (`[ros]` and `[controller]`), or a bare controller configuration
/// (what `lqri config` and `lqri tune` write), which runs with the node's default wiring.
/// Whatever the file leaves out is the node's default, not the controller library's: a stock
/// J100's track width, and no waypoint (the robot waits for a goal).
pub fn read_config(path: &Path) -> Result<NodeConfig, Failure> {
    use crate::config_file::{parse_text, read_text};
    let text = read_text(path)?;
    let tables: toml::Table = parse_text(path, &text)?;
    // Read as written first, so that an error names its line.
    if lqri_node::config::is_node_file(&tables) {
        parse_text::<NodeConfig>(path, &text)?;
    } else {
        parse_text::<lqri_core::ControllerConfig>(path, &text)?;
    }
    NodeConfig::on_defaults(tables)
        .map_err(|e| anyhow::anyhow!("{}: {}", path.display(), e.message()))
        .usage()
}

/// SIGINT and SIGTERM set the returned flag: the one flag of the process, its handlers
/// registered on the first call. `main` calls it first thing for a node, so that a signal that
/// comes while the configuration is read (a launch file stopped at once) ends the node as
/// any other does, rather than kill it by the default action before a handler exists.
pub fn shutdown_flag() -> Result<Arc<AtomicBool>, Failure> {
    static FLAG: std::sync::OnceLock<Arc<AtomicBool>> = std::sync::OnceLock::new();
    if let Some(flag) = FLAG.get() {
        return Ok(Arc::clone(flag));
    }
    let flag = Arc::new(AtomicBool::new(false));
    for signal in [signal_hook::consts::SIGINT, signal_hook::consts::SIGTERM] {
        signal_hook::flag::register(signal, Arc::clone(&flag))
            .map_err(|e| anyhow::anyhow!("cannot handle signal {signal}: {e}"))
            .data()?;
    }
    Ok(Arc::clone(FLAG.get_or_init(|| flag)))
}

/// SROS2 asked for by the environment: this node has no DDS security, so it refuses rather
/// than run unsecured where security was asked for.
fn refuse_security() -> Result<(), Failure> {
    let asked = std::env::var("ROS_SECURITY_ENABLE").is_ok_and(|v| v.trim().eq_ignore_ascii_case("true"));
    if asked {
        return Err(crate::failure::usage_error(
            "ROS_SECURITY_ENABLE=true: this node has no SROS2 security; refused rather than run unsecured",
        ));
    }
    Ok(())
}

fn domain() -> Result<u16, Failure> {
    refuse_security()?;
    lqri_node::dds::domain_from_env().usage()
}

/// The last layer ([`NodeConfig::settle`]): a bad field is a usage error naming the file it
/// came from (or the node configuration).
fn settle(config: &mut NodeConfig, file: Option<&Path>) -> Result<(), Failure> {
    config
        .settle()
        .with_context(|| file.map_or("the node configuration".to_owned(), |p| p.display().to_string()))
        .usage()?;
    Ok(())
}

/// The node's own flags and its ROS arguments applied to `config`; a flag that would be
/// ignored (limit mode drives no path) is a usage error.
fn node_flags(
    args: &NodeArgs,
    config: &mut NodeConfig,
    ros_args: &[String],
) -> Result<lqri_node::RosArgs, Failure> {
    if let Some(m) = args.mode {
        config.ros.mode = match m {
            ModeArg::Track => NodeMode::Track,
            ModeArg::Limit => NodeMode::Limit,
        };
    }
    if let Some(goal) = &args.goal {
        let xy = crate::parse::parse_numbers(goal, "--goal")?;
        let [x, y] = xy.as_slice() else {
            return Err(crate::failure::usage_error(format!(
                "--goal {goal}: give two numbers, X,Y in metres (e.g. --goal 5,0), not {}",
                xy.len()
            )));
        };
        config.controller.tracking.waypoints = vec![[*x, *y]];
    }
    let ros = apply_ros_args(config, ros_args, "lqri node")?;
    if config.ros.mode == NodeMode::Limit && args.exit_on_arrival {
        return Err(crate::failure::usage_error(
            "--exit-on-arrival is for track mode: in limit mode the node drives to no goal",
        ));
    }
    if args.goal.is_some() && config.ros.mode == NodeMode::Limit {
        return Err(crate::failure::usage_error(
            "--goal is for track mode: in limit mode Nav2 drives, and the node publishes only its speed limit",
        ));
    }
    Ok(ros)
}

/// Runs `lqri node`.
pub fn node(args: &NodeArgs, ros_args: &[String]) -> Result<String, Failure> {
    let mut config = load_config(&args.ros)?;
    let ros = node_flags(args, &mut config, ros_args)?;
    settle(&mut config, args.ros.config.as_deref())?;
    if args.print_config {
        if args.record.is_some() {
            return Err(crate::failure::usage_error(
                "--record records a running node; --print-config starts none: give one of them",
            ));
        }
        // The configuration the node would run, after the file and the flags, validated.
        return toml::to_string(&config).data();
    }
    // The recording is opened as a new file: an existing one (an input above all) is refused.
    if let Some(path) = &args.record
        && !path.extension().is_some_and(|e| e.eq_ignore_ascii_case("mcap"))
    {
        return Err(crate::failure::usage_error(format!(
            "--record {}: give a file named *.mcap",
            path.display()
        )));
    }
    if (config.controller.vehicle.track_width_m - lqri_node::J100_TRACK_WIDTH_M).abs() > 1e-9 {
        crate::failure::note(&format!(
            "lqri node: controller.vehicle.track_width_m = {} m (a stock J100 turns with {} m: docs/ROS2.md)",
            config.controller.vehicle.track_width_m,
            lqri_node::J100_TRACK_WIDTH_M
        ));
    }
    super::config::measure_warnings(&config.controller);
    let shutdown = shutdown_flag()?;
    let logger = lqri_node::log::logger_name(&config.ros.namespace, &config.ros.node_name);
    let options = lqri_node::controller_node::RunOptions {
        record: args.record.as_deref(),
        log: ros.log_settings(&logger),
        exit_on_arrival: args.exit_on_arrival,
    };
    let report = lqri_node::controller_node::run(&config, domain()?, &SystemClock::new(), &shutdown, options)
        .data()?;
    let c = report.counts;
    let mut out = format!(
        "lqri node stopped after {} ticks: {} IMU and {} odometry messages, {} undecodable; last state {}\n\
         IMU samples rejected {}, gaps {}; windows completed {}, discarded {}; poses rejected {}; goals refused {}\n",
        report.ticks,
        report.imu_messages,
        report.odom_messages,
        report.bad_messages,
        report.last_state,
        c.rejected_imu,
        c.imu_gaps,
        c.completed_windows,
        c.discarded_windows,
        c.rejected_pose,
        report.goals_refused,
    );
    if let Some(r) = &report.record {
        outln!(out, "recorded {} messages to {} ({} dropped)", r.written, r.file, r.dropped);
        if let Some(e) = &r.error {
            // The report is the evidence: it goes to stdout as always, and the exit code says.
            let _ = std::io::Write::write_all(
                &mut std::io::stdout().lock(),
                lqri_core::error::terminal_safe(&out).as_bytes(),
            );
            return Err(anyhow::anyhow!(
                "recording {}: {e}; the recording stopped there (its file holds the chunks written before, without a summary)",
                r.file
            ))
            .data();
        }
    }
    Ok(out)
}

/// Runs `lqri sim-robot`.
pub fn sim_robot(args: &SimRobotArgs, ros_args: &[String]) -> Result<String, Failure> {
    let mut config = load_config(&args.ros)?;
    apply_ros_args(&mut config, ros_args, "lqri sim-robot")?;
    // The stand-in robot takes the command type a robot of ROS_DISTRO takes, as the node sends.
    config.ros.cmd_type = config.ros.cmd_type.resolve(std::env::var("ROS_DISTRO").ok().as_deref()).0;
    // A bad field is a usage error here as it is for the node (it used to exit 1).
    settle(&mut config, args.ros.config.as_deref())?;
    let scenario = match &args.scenario {
        Some(path) => super::simulate::load_scenario(path)?,
        None => super::simulate::default_scenario(),
    };
    let resolved = scenario.resolve().usage()?;
    if let Some(m) = args.mute_imu_after_s
        && !(m.is_finite() && m >= 0.0)
    {
        return Err(lqri_core::ConfigError::new("--mute-imu-after-s", m, "a time of at least 0 s")).usage();
    }
    let options = RobotOptions { mute_imu_after_s: args.mute_imu_after_s, ..RobotOptions::default() };
    let shutdown = shutdown_flag()?;
    let report = lqri_sim_robot::run(
        &resolved,
        &config,
        &options,
        domain()?,
        &SystemClock::new(),
        &shutdown,
        &mut |e| crate::failure::note(&format!("lqri sim-robot: {e}")),
    )
    .data()?;
    Ok(format!(
        "lqri sim-robot stopped at ({:.3}, {:.3}) m: {} IMU messages published, {} commands received\n",
        report.position_m[0], report.position_m[1], report.imu_messages, report.commands
    ))
}
