//! `lqri bench`: the controller's cost per tick, per completed window and per gain, on
//! synthetic input (a robot driving to a 15 m waypoint whose 60 Hz IMU carries a 15 Hz
//! vibration growing with speed).
//!
//! A shadow controller drives the synthetic robot one second at a time; the measured
//! controller then replays that second's 60 IMU samples (each timed; the one that completes
//! a window gives `window_ns`) and 100 pose updates and ticks (timed as one batch; the median
//! batch over 100 gives `tick_ns`). Buffers are sized at start-up, so the number of heap
//! allocations does not depend on `--ticks`; a build with `--features count-allocations`
//! counts them to show it.

use std::hint::black_box;
use std::path::PathBuf;
use std::time::Instant;

use clap::Args;

/// Heap allocations so far, where the build counts them.
fn allocations() -> Option<u64> {
    #[cfg(feature = "count-allocations")]
    return Some(lqri_alloc_counter::allocations());
    #[cfg(not(feature = "count-allocations"))]
    None
}
use lqri_core::model::Pose2;
use lqri_core::ratio::WindowEnd;
use lqri_core::schedule::gain_for;
use lqri_core::{ConfigError, ControllerConfig, DriveState, LqriController, WheelSpeeds};
use lqri_sim::synthetic::SyntheticRobot;
use serde::Serialize;

use crate::config_file;
use crate::failure::{Classify, Failure};

const TICKS_PER_S: usize = 100;
const IMU_PER_S: usize = 60;
const GAIN_SAMPLES: usize = 2000;

/// Flags of `lqri bench`.
#[derive(Debug, Args)]
pub struct BenchArgs {
    /// Controller ticks to run (at 100 Hz of synthetic time).
    #[arg(long, default_value_t = 1_000_000)]
    ticks: u64,
    /// Controller configuration (TOML); the waypoint is replaced by the 15 m run.
    #[arg(long)]
    config: Option<PathBuf>,
    /// One JSON object on stdout.
    #[arg(long)]
    json: bool,
}

#[derive(Serialize)]
struct BenchJson {
    tick_ns: f64,
    /// The same controller with its gain held for the whole run (`relinearize_period_s` at
    /// its most, on the same poses): what following the heading costs is the difference.
    tick_fixed_gain_ns: f64,
    /// Each tick timed on its own (the clock's own cost included): median, 99th percentile
    /// and largest. The largest on a shared machine is the scheduler's.
    tick_single_median_ns: f64,
    tick_p99_ns: f64,
    tick_max_ns: f64,
    gain_path: lqri_core::schedule::GainPath,
    window_ns: f64,
    gain_us: f64,
    ticks: u64,
    windows: usize,
    gain_updates: u64,
    /// `None` (JSON `null`) in a build that does not count them.
    allocations_during_run: Option<u64>,
}

/// Fewest ticks: ten seconds, so that every median has windows to take.
const MIN_TICKS: u64 = 1000;
/// Most ticks: the per-second timings kept stay a few MB.
const MAX_TICKS: u64 = 100_000_000;

/// One second of synthetic driving, as the shadow controller drove it: the poses at each tick
/// and the IMU samples, to be replayed by the measured controller.
struct Second {
    poses: [(f64, Pose2); TICKS_PER_S],
    imu: [(f64, f64); IMU_PER_S],
    ticks: usize,
    samples: usize,
    /// The tick at which the run arrived and started again.
    restart_at: Option<usize>,
}

impl Second {
    fn new() -> Self {
        Self {
            poses: [(0.0, Pose2::default()); TICKS_PER_S],
            imu: [(0.0, 0.0); IMU_PER_S],
            ticks: 0,
            samples: 0,
            restart_at: None,
        }
    }

    /// Second `index`, `ticks` long: the shadow drives the robot (untimed), back to the start
    /// whenever it arrives (without allocating).
    fn drive(
        &mut self,
        index: usize,
        ticks: usize,
        shadow: &mut LqriController,
        robot: &mut SyntheticRobot,
        waypoints: &[[f64; 2]],
    ) -> Result<(), ConfigError> {
        let dt = 1.0 / TICKS_PER_S as f64;
        (self.ticks, self.samples, self.restart_at) = (ticks, 0, None);
        for (k, slot) in self.poses.iter_mut().enumerate().take(ticks) {
            let t = (index * TICKS_PER_S + k) as f64 * dt;
            while self.samples < IMU_PER_S
                && (index * IMU_PER_S + self.samples) as f64 / IMU_PER_S as f64 <= t
            {
                let ti = (index * IMU_PER_S + self.samples) as f64 / IMU_PER_S as f64;
                let az = robot.az(ti);
                if let Some(slot) = self.imu.get_mut(self.samples) {
                    *slot = (ti, az);
                }
                shadow.push_imu(ti, [0.0, 0.0, az]);
                self.samples += 1;
            }
            *slot = (t, robot.pose);
            shadow.update_pose(t, robot.pose);
            let cmd = shadow.tick(t);
            let wheels = if cmd.status.state == DriveState::Arrived {
                robot.pose = Pose2::default();
                shadow.set_waypoints(waypoints)?;
                self.restart_at = Some(k);
                WheelSpeeds::ZERO
            } else {
                cmd.wheels
            };
            robot.drive(shadow.model(), wheels, dt);
        }
        Ok(())
    }

    /// A controller replays the second: each IMU sample timed (the one ending a window into
    /// `window_ns`, if given), then the ticks timed as one batch, whose time, ns, is
    /// returned, or each on its own into `single`.
    fn replay(
        &self,
        measured: &mut LqriController,
        waypoints: &[[f64; 2]],
        mut window_ns: Option<&mut Vec<f64>>,
        mut single: Option<&mut Histogram>,
    ) -> Result<f64, ConfigError> {
        for &(t, az) in self.imu.iter().take(self.samples) {
            let start = Instant::now();
            let end = measured.push_imu(t, [0.0, 0.0, az]);
            let ns = start.elapsed().as_nanos() as f64;
            if let Some(w) = window_ns.as_deref_mut()
                && matches!(end, Some(WindowEnd::Ratio(_)))
            {
                w.push(ns);
            }
        }
        let start = Instant::now();
        for (k, &(t, pose)) in self.poses.iter().take(self.ticks).enumerate() {
            let tick_start = single.is_some().then(Instant::now);
            measured.update_pose(t, pose);
            black_box(measured.tick(t));
            if let (Some(h), Some(s)) = (single.as_deref_mut(), tick_start) {
                h.add(s.elapsed().as_nanos());
            }
            if self.restart_at == Some(k) {
                measured.set_waypoints(waypoints)?;
            }
        }
        Ok(start.elapsed().as_nanos() as f64)
    }
}

/// Tick times in 1 ns bins up to 100 µs, the rest counted beyond with the largest kept:
/// allocated once, so a run of any length adds nothing.
struct Histogram {
    bins: Vec<u64>,
    beyond: u64,
    max_ns: u128,
}

impl Histogram {
    fn new() -> Self {
        Self { bins: vec![0; 100_000], beyond: 0, max_ns: 0 }
    }

    fn add(&mut self, ns: u128) {
        self.max_ns = self.max_ns.max(ns);
        match usize::try_from(ns).ok().and_then(|i| self.bins.get_mut(i)) {
            Some(bin) => *bin += 1,
            None => self.beyond += 1,
        }
    }

    /// The smallest time at or below which a share `q` of the ticks came, ns.
    fn quantile(&self, q: f64) -> f64 {
        let total = self.bins.iter().sum::<u64>() + self.beyond;
        let wanted = (q * total as f64).ceil().max(1.0) as u64;
        let mut seen = 0;
        for (ns, &n) in self.bins.iter().enumerate() {
            seen += n;
            if seen >= wanted {
                return ns as f64;
            }
        }
        self.max_ns as f64
    }
}

/// Runs `lqri bench`.
pub fn run(args: &BenchArgs) -> Result<String, Failure> {
    let mut out = String::new();
    if !(MIN_TICKS..=MAX_TICKS).contains(&args.ticks) {
        return Err(ConfigError::new(
            "--ticks",
            args.ticks,
            format!("{MIN_TICKS} to {MAX_TICKS} ticks (10 s to about 12 days of synthetic driving)"),
        ))
        .usage();
    }
    let mut config: ControllerConfig = config_file::load(args.config.as_deref())?;
    config.tracking.waypoints = vec![[15.0, 0.0]];
    config.ratio.fs_hz = IMU_PER_S as f64;
    let valid =
        config.validate().map_err(|e| anyhow::anyhow!("the benchmark needs a 60 Hz IMU: {e}")).usage()?;
    let waypoints = config.tracking.waypoints.clone();
    let mut shadow = LqriController::new(&valid);
    let mut measured = LqriController::new(&valid);
    let mut held = config.clone();
    held.lqr.relinearize_period_s = 3600.0;
    let held = held.validate().usage()?;
    let mut fixed_gain = LqriController::new(&held);
    let mut timed_singly = LqriController::new(&valid);
    let mut single = Histogram::new();
    let seconds = args.ticks.div_ceil(TICKS_PER_S as u64) as usize;
    let mut batch_ns = Vec::with_capacity(seconds);
    let mut fixed_ns = Vec::with_capacity(seconds);
    let mut window_ns = Vec::with_capacity(seconds);
    let mut second = Second::new();
    let mut robot = SyntheticRobot::default();
    let mut ticks_left = args.ticks;

    let allocations_before = allocations();
    for index in 0..seconds {
        let batch = ticks_left.min(TICKS_PER_S as u64) as usize;
        ticks_left -= batch as u64;
        second.drive(index, batch, &mut shadow, &mut robot, &waypoints).usage()?;
        let ns = second.replay(&mut measured, &waypoints, Some(&mut window_ns), None).usage()?;
        let fixed = second.replay(&mut fixed_gain, &waypoints, None, None).usage()?;
        second.replay(&mut timed_singly, &waypoints, None, Some(&mut single)).usage()?;
        if batch == TICKS_PER_S || batch_ns.is_empty() {
            batch_ns.push(ns / batch as f64);
            fixed_ns.push(fixed / batch as f64);
        }
    }
    let allocations_during_run = allocations().zip(allocations_before).map(|(after, before)| after - before);
    let gain_updates = measured.counts().gain_updates;

    let gain_us = gain_timings(&config, measured.model())?;

    let json = BenchJson {
        tick_ns: lqri_core::stats::median(batch_ns.iter().copied()),
        tick_fixed_gain_ns: lqri_core::stats::median(fixed_ns.iter().copied()),
        tick_single_median_ns: single.quantile(0.5),
        tick_p99_ns: single.quantile(0.99),
        tick_max_ns: single.max_ns as f64,
        gain_path: config.lqr.gain_path(),
        window_ns: lqri_core::stats::median(window_ns.iter().copied()),
        gain_us: lqri_core::stats::median(gain_us.iter().copied()),
        ticks: args.ticks,
        windows: window_ns.len(),
        gain_updates,
        allocations_during_run,
    };
    if args.json {
        outln!(out, "{}", serde_json::to_string(&json).data()?);
    } else {
        print_report(&mut out, &json, seconds, config.lqr.horizon);
    }
    Ok(out)
}

/// The median gain computation, µs, over headings spread around the circle.
fn gain_timings(config: &ControllerConfig, model: &lqri_core::DiffDrive) -> Result<Vec<f64>, Failure> {
    let weights = config.lqr.weights("lqr").usage()?;
    let mut gain_us = Vec::with_capacity(GAIN_SAMPLES);
    for i in 0..GAIN_SAMPLES {
        let theta = (i as f64 * 0.7).sin() * 3.0;
        let start = Instant::now();
        black_box(gain_for(model, &weights, config.lqr.horizon, config.lqr.dt_s, black_box(theta)).data()?);
        gain_us.push(start.elapsed().as_nanos() as f64 / 1000.0);
    }
    Ok(gain_us)
}

/// The report as text.
fn print_report(out: &mut String, json: &BenchJson, seconds: usize, horizon: usize) {
    outln!(
        out,
        "{} ticks ({} s of synthetic driving), {} windows, {} gain updates",
        json.ticks,
        seconds,
        json.windows,
        json.gain_updates
    );
    outln!(out, "median tick:            {:>10.1} ns  (pose update + tick, batches of 100)", json.tick_ns);
    outln!(
        out,
        "  with a held gain:     {:>10.1} ns  (the same, relinearize_period_s = 3600)",
        json.tick_fixed_gain_ns
    );
    outln!(
        out,
        "  timed one by one:     {:>10.1} ns median, {:.1} ns 99th percentile, {:.1} ns largest (the clock's cost included)",
        json.tick_single_median_ns,
        json.tick_p99_ns,
        json.tick_max_ns
    );
    outln!(out, "gain: {}", json.gain_path.describe());
    outln!(
        out,
        "median completed window:{:>10.1} ns  (the IMU sample that ends a window: FFT + regulator)",
        json.window_ns
    );
    outln!(
        out,
        "median gain:            {:>10.2} µs  (eq. 3 + ZOH + {}-step Riccati)",
        json.gain_us,
        horizon
    );
    match json.allocations_during_run {
        Some(n) => outln!(out, "heap allocations during the run: {n}"),
        None => outln!(
            out,
            "heap allocations during the run: not counted (build with --features count-allocations)"
        ),
    }
}
