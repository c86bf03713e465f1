//! A run on real ground: the core's controller, exactly as on a robot, drives a kinematic
//! differential-drive robot (each wheel a first-order lag with an acceleration limit, the
//! simulator's [`WheelDrive`]) whose IMU is the replay plant. Physics at 1 kHz; the IMU at the
//! recordings' rate and the controller at its own, events in time order (a sample first on a
//! tie), as in the simulator's loop.

use lqri_core::ratio::WindowEnd;
use lqri_core::{ControllerConfig, DiffDrive, DriveState, LqriController, Pose2, WheelSpeeds};
use lqri_sim::body::WheelDrive;
use lqri_sim::run::{Row, RunResult, WindowRecord};
use lqri_sim::vehicle::VehicleParams;

use crate::error::ReplayError;
use crate::plant::ReplayPlant;

/// The physics' rate, Hz.
pub const PHYSICS_HZ: f64 = 1000.0;

/// The robot's state.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Body {
    pose: Pose2,
    wheels: WheelSpeeds,
    distance_m: f64,
}

/// What a run keeps between events.
struct Drive<'a> {
    controller: LqriController,
    geometry: DiffDrive,
    body: Body,
    command: WheelSpeeds,
    last_az: f64,
    pending_r: Option<f64>,
    speed_sum: f64,
    speed_n: u32,
    run: &'a mut RunResult,
}

impl Drive<'_> {
    /// An IMU sample of `plant` at `t_s`, the robot at `speed_mps`; a completed window recorded.
    fn on_sample(&mut self, plant: &mut ReplayPlant, t_s: f64, speed_mps: f64) {
        // x and y are 0 unless the ground was read for the vector sum.
        let xyz = plant.sample_xyz(speed_mps);
        self.last_az = xyz[2];
        self.speed_sum += speed_mps;
        self.speed_n += 1;
        let end = self.controller.push_imu(t_s, xyz);
        if let Some(WindowEnd::Ratio(r)) = end {
            self.run.windows.push(WindowRecord {
                t_s,
                r,
                v_max_mps: self.controller.target_limit_mps(),
                speed_mps: self.speed_sum / f64::from(self.speed_n.max(1)),
                distance_m: self.body.distance_m,
                surface: 0,
            });
            self.pending_r = Some(r);
        }
        if end.is_some() {
            (self.speed_sum, self.speed_n) = (0.0, 0);
        }
    }

    /// A controller tick at `t_s`: the new command and the row recorded; whether it arrived.
    fn on_tick(&mut self, t_s: f64, speed_mps: f64) -> bool {
        self.controller.update_pose(t_s, self.body.pose);
        self.controller.update_speed(t_s, speed_mps);
        let out = self.controller.tick(t_s);
        self.command = out.wheels;
        let (twist, measured) = (self.geometry.twist(self.command), self.geometry.twist(self.body.wheels));
        self.run.rows.push(Row {
            t_s,
            pose: self.body.pose,
            cmd_speed_mps: twist.linear_mps,
            cmd_yaw_rate_radps: twist.angular_radps,
            speed_mps: measured.linear_mps,
            yaw_rate_radps: measured.angular_radps,
            v_max_mps: out.status.v_max_mps,
            az_mps2: self.last_az,
            r: self.pending_r.take(),
            distance_m: self.body.distance_m,
            surface: 0,
            status: Some((out.status.state, out.status.counts)),
        });
        out.status.state == DriveState::Arrived
    }
}

/// Runs `config` (validated here) on `plant` with `vehicle`'s wheels and track for at most
/// `time_limit_s`; the run's rows and windows as the simulator records them (no IMU record:
/// the samples are the plant's). The run ends at arrival.
pub fn drive(
    name: &str,
    plant: &mut ReplayPlant,
    config: &ControllerConfig,
    vehicle: &VehicleParams,
    time_limit_s: f64,
) -> Result<RunResult, ReplayError> {
    let valid = config.validate().map_err(ReplayError::Setting)?;
    if config.ratio.measure != plant.measure() {
        // The plant's median follows its own measure's curve: read in another, it would not.
        return Err(ReplayError::Setting(lqri_core::ConfigError::new(
            "ratio.measure",
            config.ratio.measure.as_str(),
            format!("the measure the plant follows, {}", plant.measure().as_str()),
        )));
    }
    let geometry = DiffDrive::new(vehicle.track_width_m).map_err(|e| {
        ReplayError::Setting(lqri_core::ConfigError::new(
            "vehicle.track_width_m",
            vehicle.track_width_m,
            e.to_string(),
        ))
    })?;
    let dt = 1.0 / PHYSICS_HZ;
    let wheel = WheelDrive::new(vehicle, dt);
    let (imu_period, tick_period) = (1.0 / plant.fs_hz(), config.lqr.dt_s);
    let mut run = RunResult {
        name: name.into(),
        mode: config.mode,
        ki: config.regulator.ki,
        rows: Vec::new(),
        windows: Vec::new(),
        imu: Vec::new(),
        reached_at_s: None,
        surfaces: vec![name.into()],
        surface_starts_m: vec![0.0],
    };
    let mut d = Drive {
        controller: LqriController::new(&valid),
        geometry,
        body: Body { pose: Pose2::default(), wheels: WheelSpeeds::ZERO, distance_m: 0.0 },
        command: WheelSpeeds::ZERO,
        last_az: plant.sample_xyz(0.0)[2],
        pending_r: None,
        speed_sum: 0.0,
        speed_n: 0,
        run: &mut run,
    };
    let (mut next_sample, mut next_tick) = (0u64, 0u64);
    let clamp =
        |v: f64| if v.is_finite() { v.clamp(-vehicle.max_speed_mps, vehicle.max_speed_mps) } else { 0.0 };
    for step in 0..(time_limit_s * PHYSICS_HZ).ceil() as u64 {
        let t1 = (step + 1) as f64 * dt;
        advance(&mut d.body, &d.geometry, &wheel, d.command, dt, clamp);
        let speed = 0.5 * (d.body.wheels.left_mps + d.body.wheels.right_mps);
        // The step's samples and ticks in time order, a sample first on a tie.
        loop {
            let (t_imu, t_tick) = (next_sample as f64 * imu_period, next_tick as f64 * tick_period);
            if t_imu <= t_tick && t_imu <= t1 {
                d.on_sample(plant, t_imu, speed);
                next_sample += 1;
            } else if t_tick <= t1 {
                next_tick += 1;
                if d.on_tick(t_tick, speed) {
                    run.reached_at_s = Some(t_tick);
                    return Ok(run);
                }
            } else {
                break;
            }
        }
    }
    Ok(run)
}

/// One physics step: each wheel towards its (clamped) command, the pose on the arc they give.
fn advance(
    body: &mut Body,
    geometry: &DiffDrive,
    wheel: &WheelDrive,
    command: WheelSpeeds,
    dt: f64,
    clamp: impl Fn(f64) -> f64,
) {
    body.wheels = WheelSpeeds {
        left_mps: wheel.step(body.wheels.left_mps, clamp(command.left_mps)),
        right_mps: wheel.step(body.wheels.right_mps, clamp(command.right_mps)),
    };
    let twist = geometry.twist(body.wheels);
    let heading = body.pose.theta_rad + 0.5 * twist.angular_radps * dt;
    body.pose.x_m += twist.linear_mps * heading.cos() * dt;
    body.pose.y_m += twist.linear_mps * heading.sin() * dt;
    body.pose.theta_rad += twist.angular_radps * dt;
    body.distance_m += twist.linear_mps.abs() * dt;
}
