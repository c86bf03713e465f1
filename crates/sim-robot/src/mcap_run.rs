//! A simulated run as ROS 2 messages in an MCAP file: `/imu/data`, `/odom`, `/cmd_vel` and
//! `/lqri/status`, under an optional topic prefix, and a metadata record `lqri` saying what
//! wrote it. Simulated time 0 is [`SIM_EPOCH_S`] on the files' clock: a file's times are
//! plausible dates to every tool that shows them, and the same on every run (a simulation
//! is a function of its configuration and seed).

use std::collections::BTreeMap;
use std::io::{Seek, Write};

use lqri_core::DriveState;
use lqri_files::to_ns;
use lqri_files::{FileError, Ros2McapWriter};
use lqri_msgs::{Header, Imu, Odometry, Status, Time, Twist, Vector3};
use lqri_sim::RunResult;

use crate::messages::{imu_message, odometry_message};

/// Simulated time 0 in the files, s since the Unix epoch: 2025-01-01T00:00:00Z.
pub const SIM_EPOCH_S: u32 = 1_735_689_600;

/// The stamp of simulated time `t_s`, exact to the nanosecond of `t_s` (the epoch is added
/// to the whole seconds, not to a float that would round it).
pub fn sim_stamp(t_s: f64) -> Time {
    let t = Time::from_seconds(t_s);
    Time { sec: t.sec.saturating_add(SIM_EPOCH_S as i32), nanosec: t.nanosec }
}

/// The MCAP log time of simulated time `t_s`, ns.
pub fn sim_log_ns(t_s: f64) -> u64 {
    u64::from(SIM_EPOCH_S) * 1_000_000_000 + to_ns(t_s)
}

fn header(t_s: f64, frame: &str) -> Header {
    Header { stamp: sim_stamp(t_s), frame_id: frame.to_owned() }
}

/// Writes `run`'s messages, topics under `prefix` (empty, or `/name`).
pub fn write_run<W: Write + Seek>(
    mcap: &mut Ros2McapWriter<W>,
    run: &RunResult,
    prefix: &str,
) -> Result<(), FileError> {
    let imu_topic = mcap.topic::<Imu>(&format!("{prefix}/imu/data"))?;
    let odom_topic = mcap.topic::<Odometry>(&format!("{prefix}/odom"))?;
    let cmd_topic = mcap.topic::<Twist>(&format!("{prefix}/cmd_vel"))?;
    let status_topic = mcap.topic::<Status>(&format!("{prefix}/lqri/status"))?;
    let (mut i, mut last_r) = (0, f64::NAN);
    for row in &run.rows {
        // IMU samples up to this tick first, so the file is in time order.
        while let Some(s) = run.imu.get(i).filter(|s| s.t_s <= row.t_s) {
            mcap.write(imu_topic, sim_log_ns(s.t_s), &imu_message(sim_stamp(s.t_s), s))?;
            i += 1;
        }
        let t = sim_log_ns(row.t_s);
        let odom = odometry_message(sim_stamp(row.t_s), row.pose, row.speed_mps, row.yaw_rate_radps);
        mcap.write(odom_topic, t, &odom)?;
        let cmd = Twist {
            linear: Vector3 { x: row.cmd_speed_mps, ..Vector3::default() },
            angular: Vector3 { z: row.cmd_yaw_rate_radps, ..Vector3::default() },
        };
        mcap.write(cmd_topic, t, &cmd)?;
        last_r = row.r.unwrap_or(last_r);
        let arrived = run.reached_at_s.is_some_and(|a| row.t_s >= a);
        // The controller's own state and counters; a run no controller drove (a constant
        // speed) has none to count, and is tracking until it arrives.
        let (state, counts) = row.status.unwrap_or((
            if arrived { DriveState::Arrived } else { DriveState::Tracking },
            lqri_core::Counts::default(),
        ));
        let status = Status {
            header: header(row.t_s, ""),
            ratio: last_r,
            v_max: row.v_max_mps,
            mode: run.mode.as_str().into(),
            state: lqri_node::task::state_text(state).into(),
            surface: run.surfaces.get(row.surface).cloned().unwrap_or_default(),
            rejected_imu_samples: counts.rejected_imu,
            rejected_poses: counts.rejected_pose,
            discarded_windows: counts.discarded_windows,
            warning: String::new(),
            // The run's rows keep the regulator's measure, not the person's exposure:
            // `lqri analyze --measure iso2631` takes it from the file's IMU.
            a_w_mps2: f64::NAN,
            vdv_ms175: 0.0,
            comfort_class: String::new(),
        };
        mcap.write(status_topic, t, &status)?;
    }
    Ok(())
}

/// Writes `runs` to the MCAP file `path`; with several runs each goes under `/<run name>`.
/// `about` goes into the metadata record `lqri` (what was run, its configuration), with the
/// version and the time origin.
pub fn write_file(
    path: &std::path::Path,
    runs: &[&RunResult],
    mut about: BTreeMap<String, String>,
) -> Result<(), FileError> {
    about.insert("version".into(), env!("CARGO_PKG_VERSION").into());
    about.insert("time_origin_s".into(), SIM_EPOCH_S.to_string());
    let name = path.display().to_string();
    let io = |error| FileError::Io { file: name.clone(), error };
    lqri_files::write_atomic(
        path,
        |partial| {
            let file = std::fs::File::create(partial).map_err(io)?;
            let mut mcap = Ros2McapWriter::new(std::io::BufWriter::new(file), &name)?;
            mcap.metadata("lqri", about.clone())?;
            for run in runs {
                let prefix =
                    if runs.len() == 1 { String::new() } else { format!("/{}", run.name.replace('-', "_")) };
                write_run(&mut mcap, run, &prefix)?;
            }
            mcap.finish()
        },
        io,
    )
}
