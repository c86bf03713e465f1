//! The simulation loop: physics on its own fixed clock (≥ 1 kHz), the IMU and the controller
//! on theirs (60 Hz and 100 Hz by default, not multiples of each other), events taken in time
//! order. The controller is the core's `LqriController`, exactly as on a robot.

use lqri_core::MeasureMeter;
use lqri_core::ratio::WindowEnd;
use lqri_core::{Counts, DiffDrive, DriveState, LqriController, Mode, Pose2, WheelSpeeds};

use crate::error::SimError;
use crate::imu::{Imu, Physics};
use crate::scenario::Resolved;
use crate::terrain::RoadProfile;
use crate::world::World;

pub use crate::vehicle::G_MPS2;

/// Terrain grid spacing, m.
const DX_M: f64 = 0.0025;

/// One controller tick of a run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Row {
    /// Time, s.
    pub t_s: f64,
    /// Pose in the odometry frame.
    pub pose: Pose2,
    /// Commanded body speed `(v_L + v_R)/2`, m/s.
    pub cmd_speed_mps: f64,
    /// Commanded yaw rate `(v_R − v_L)/w`, rad/s.
    pub cmd_yaw_rate_radps: f64,
    /// Measured body speed, m/s.
    pub speed_mps: f64,
    /// Measured yaw rate, rad/s.
    pub yaw_rate_radps: f64,
    /// Speed limit `V_max`, m/s.
    pub v_max_mps: f64,
    /// The last IMU sample's vertical acceleration, m/s².
    pub az_mps2: f64,
    /// `r` of a window that ended since the previous tick.
    pub r: Option<f64>,
    /// Distance travelled, m.
    pub distance_m: f64,
    /// Index of the surface under the vehicle.
    pub surface: usize,
    /// The controller's state and counters after the tick; `None` where no controller drives
    /// (a constant speed).
    pub status: Option<(DriveState, Counts)>,
}

/// One IMU sample as the controller received it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ImuRecord {
    /// Time, s.
    pub t_s: f64,
    /// Body-frame linear acceleration `[x, y, z]`, m/s², gravity, noise and bias included.
    pub accel_mps2: [f64; 3],
    /// Body-frame angular velocity, rad/s, right-handed about x forward, y left and z up
    /// (REP 103: the roll rate left side up, minus the nose-up pitch rate, the yaw rate to the
    /// left); no noise modelled.
    pub gyro_radps: [f64; 3],
}

/// One completed ratio window.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WindowRecord {
    /// Time of the window's last sample, s.
    pub t_s: f64,
    /// Its ratio.
    pub r: f64,
    /// `V_max` after the regulator's update, m/s.
    pub v_max_mps: f64,
    /// Mean measured speed over the window's samples, m/s.
    pub speed_mps: f64,
    /// Distance travelled at its end, m.
    pub distance_m: f64,
    /// Index of the surface at its end.
    pub surface: usize,
}

/// A finished run.
#[derive(Debug, Clone, PartialEq)]
pub struct RunResult {
    /// The scenario's name.
    pub name: String,
    /// Closed or open loop.
    pub mode: Mode,
    /// Integral gain used.
    pub ki: f64,
    /// One row per controller tick.
    pub rows: Vec<Row>,
    /// One record per completed window.
    pub windows: Vec<WindowRecord>,
    /// Every IMU sample.
    pub imu: Vec<ImuRecord>,
    /// When the last waypoint was reached, s.
    pub reached_at_s: Option<f64>,
    /// Surface names, by index.
    pub surfaces: Vec<String>,
    /// Surface start distances, m.
    pub surface_starts_m: Vec<f64>,
}

/// What commands the wheels of a run: the LQR-I controller, or a constant speed.
pub trait Driver {
    /// An IMU sample at `t_s`; what became of a window it completed.
    fn push_imu(&mut self, t_s: f64, accel_mps2: [f64; 3]) -> Option<WindowEnd>;
    /// The limit a completed window is recorded with, m/s.
    fn window_limit_mps(&self) -> f64;
    /// A tick at `t_s` with the robot at `pose` and `speed_mps`: the wheel command, `V_max`,
    /// and whether it has arrived, with the controller's state and counters if one drives.
    fn tick(&mut self, t_s: f64, pose: Pose2, speed_mps: f64) -> Tick;
    /// Length of terrain the run drives, m, for `resolved` (beyond it the terrain repeats).
    fn profile_length_m(&self, resolved: &Resolved) -> f64;
}

/// What a driver did in one tick.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tick {
    /// The wheel command.
    pub wheels: WheelSpeeds,
    /// The speed limit `V_max`, m/s.
    pub v_max_mps: f64,
    /// Every waypoint reached.
    pub arrived: bool,
    /// The controller's state and counters; `None` where no controller drives.
    pub status: Option<(DriveState, Counts)>,
}

/// The LQR-I controller (closed or open loop, as configured) drives as on a robot.
impl Driver for LqriController {
    fn push_imu(&mut self, t_s: f64, accel_mps2: [f64; 3]) -> Option<WindowEnd> {
        LqriController::push_imu(self, t_s, accel_mps2)
    }

    fn window_limit_mps(&self) -> f64 {
        self.target_limit_mps()
    }

    fn tick(&mut self, t_s: f64, pose: Pose2, speed_mps: f64) -> Tick {
        self.update_pose(t_s, pose);
        self.update_speed(t_s, speed_mps);
        let out = LqriController::tick(self, t_s);
        let s = out.status;
        Tick {
            wheels: out.wheels,
            v_max_mps: s.v_max_mps,
            arrived: s.state == DriveState::Arrived,
            status: Some((s.state, s.counts)),
        }
    }

    fn profile_length_m(&self, resolved: &Resolved) -> f64 {
        path_profile_length_m(resolved)
    }
}

/// Both wheels at a constant speed, with a meter of the configured measure listening (terrain
/// curves, the benchmark's oracle).
pub struct ConstantSpeed {
    /// The wheel speed command, m/s.
    pub speed_mps: f64,
    /// The meter.
    pub meter: MeasureMeter,
    /// Length of terrain to generate, m; beyond it the terrain repeats. `None`: as long as the
    /// run needs. Give [`path_profile_length_m`] to drive the very ground a controller's run
    /// of the same scenario drives, over and over.
    pub profile_length_m: Option<f64>,
}

impl Driver for ConstantSpeed {
    fn push_imu(&mut self, _t_s: f64, accel_mps2: [f64; 3]) -> Option<WindowEnd> {
        self.meter.push_accel(accel_mps2)
    }

    fn window_limit_mps(&self) -> f64 {
        self.speed_mps
    }

    fn tick(&mut self, _t_s: f64, _pose: Pose2, _speed_mps: f64) -> Tick {
        Tick {
            wheels: WheelSpeeds { left_mps: self.speed_mps, right_mps: self.speed_mps },
            v_max_mps: self.speed_mps,
            arrived: false,
            status: None,
        }
    }

    fn profile_length_m(&self, resolved: &Resolved) -> f64 {
        self.profile_length_m
            .unwrap_or_else(|| (self.speed_mps.abs() * resolved.scenario.time_limit_s + 5.0).max(20.0))
    }
}

/// Runs a resolved scenario with its controller.
pub fn simulate(resolved: &Resolved) -> Result<RunResult, SimError> {
    let mut controller = LqriController::new(&resolved.scenario.controller.validate()?);
    run_with(resolved, &mut controller)
}

/// The profile a scenario drives on.
pub fn profile_for(resolved: &Resolved, length_m: f64) -> Result<RoadProfile, SimError> {
    RoadProfile::generate(
        &resolved.segments,
        length_m,
        DX_M,
        resolved.vehicle.contact_patch_m,
        resolved.scenario.seed,
    )
}

/// Length of terrain generated for a controller's run of `resolved`: its path plus 10 m, m.
pub fn path_profile_length_m(resolved: &Resolved) -> f64 {
    (path_length_m(resolved) + 10.0).max(20.0)
}

fn path_length_m(resolved: &Resolved) -> f64 {
    let mut here = [0.0, 0.0];
    let mut total = 0.0;
    for w in &resolved.scenario.controller.tracking.waypoints {
        total += (w[0] - here[0]).hypot(w[1] - here[1]);
        here = *w;
    }
    total
}

/// Most rows or samples a run reserves room for at its start; a longer run grows as it goes.
const MAX_RESERVED: usize = 360_000;

fn reserve(wanted: usize) -> usize {
    wanted.min(MAX_RESERVED)
}

/// Runs a resolved scenario with `driver` commanding the wheels.
pub fn run_with(resolved: &Resolved, driver: &mut dyn Driver) -> Result<RunResult, SimError> {
    let sc = &resolved.scenario;
    let profile = profile_for(resolved, driver.profile_length_m(resolved))?;
    let mut run = RunResult {
        name: sc.name.clone(),
        mode: sc.controller.mode,
        ki: sc.controller.regulator.ki,
        // Reserved for the run's length, up to an hour at 100 Hz: the validated maxima (a day
        // at 10 kHz) would reserve about 97 GB before the first step.
        rows: Vec::with_capacity(reserve((sc.time_limit_s / sc.controller.lqr.dt_s) as usize + 1)),
        windows: Vec::new(),
        imu: Vec::with_capacity(reserve((sc.time_limit_s * resolved.vehicle.imu.rate_hz) as usize + 1)),
        reached_at_s: None,
        surfaces: profile.surface_names().to_vec(),
        surface_starts_m: profile.surface_starts_m().to_vec(),
    };
    let world = World::new(&resolved.vehicle, profile, sc.physics_hz, sc.seed)?;
    let mut physics = Physics::new(world, Imu::new(&resolved.vehicle, sc.seed), sc.physics_hz);
    // The command is read back as a twist on the controller's geometry, as it was computed.
    let w = sc.controller.vehicle.track_width_m;
    let command_geometry = DiffDrive::new(w)
        .map_err(|e| SimError::range("controller.vehicle.track_width_m", w, e.to_string()))?;
    let mut rec = Recorder::new(command_geometry);
    let ctrl_hz = 1.0 / sc.controller.lqr.dt_s;
    let mut next_tick = 0u64;
    let mut command = WheelSpeeds::ZERO;
    let steps = (sc.time_limit_s * sc.physics_hz).ceil() as u64;
    let mut end_s = sc.time_limit_s;
    let mut samples = Vec::with_capacity(16);
    for _ in 0..steps {
        if physics.time_s() >= end_s {
            break;
        }
        let t1 = physics.next_time_s();
        samples.clear();
        physics.step(command, &mut samples);
        // The step's IMU samples and controller ticks, in time order (a sample first on a tie).
        let mut due = samples.iter().peekable();
        loop {
            let t_tick = next_tick as f64 / ctrl_hz;
            match due.peek() {
                Some(s) if s.t_s <= t_tick => {
                    rec.on_imu(driver, **s, &physics.world, &mut run);
                    due.next();
                }
                _ if t_tick <= t1 => {
                    command = rec.on_tick(driver, t_tick, &physics.world, &mut run);
                    if let Some(t) = run.reached_at_s.filter(|&t| t == t_tick) {
                        end_s = end_s.min(t + sc.after_arrival_s);
                    }
                    next_tick += 1;
                }
                _ => break,
            }
        }
    }
    Ok(run)
}

/// What a run records between events: the last sample's `a_z`, a ratio waiting for its tick,
/// the speeds of the window being filled.
struct Recorder {
    command_geometry: DiffDrive,
    last_az: f64,
    pending_r: Option<f64>,
    window_speed_sum: f64,
    window_speed_n: u32,
}

impl Recorder {
    fn new(command_geometry: DiffDrive) -> Self {
        Self { command_geometry, last_az: G_MPS2, pending_r: None, window_speed_sum: 0.0, window_speed_n: 0 }
    }

    /// An IMU sample: recorded, given to the driver, and a completed window recorded.
    fn on_imu(&mut self, driver: &mut dyn Driver, sample: ImuRecord, world: &World, run: &mut RunResult) {
        let (t_imu, a) = (sample.t_s, sample.accel_mps2);
        self.last_az = a[2];
        run.imu.push(sample);
        self.window_speed_sum += world.speed_mps();
        self.window_speed_n += 1;
        let end = driver.push_imu(t_imu, a);
        if let Some(WindowEnd::Ratio(r)) = end {
            let v_max_mps = driver.window_limit_mps();
            run.windows.push(WindowRecord {
                t_s: t_imu,
                r,
                v_max_mps,
                speed_mps: self.window_speed_sum / f64::from(self.window_speed_n.max(1)),
                distance_m: world.distance_m,
                surface: world.profile.surface_index(world.distance_m),
            });
            self.pending_r = Some(r);
        }
        if end.is_some() {
            (self.window_speed_sum, self.window_speed_n) = (0.0, 0);
        }
    }

    /// A controller tick: the driver's command (returned) and the row recorded; the arrival
    /// noted in `run.reached_at_s`.
    fn on_tick(
        &mut self,
        driver: &mut dyn Driver,
        t_tick: f64,
        world: &World,
        run: &mut RunResult,
    ) -> WheelSpeeds {
        let Tick { wheels: cmd, v_max_mps, arrived, status } =
            driver.tick(t_tick, world.pose, world.speed_mps());
        if arrived && run.reached_at_s.is_none() {
            run.reached_at_s = Some(t_tick);
        }
        let cmd_twist = self.command_geometry.twist(cmd);
        run.rows.push(Row {
            t_s: t_tick,
            pose: world.pose,
            cmd_speed_mps: cmd_twist.linear_mps,
            cmd_yaw_rate_radps: cmd_twist.angular_radps,
            speed_mps: world.speed_mps(),
            yaw_rate_radps: world.yaw_rate_radps(),
            v_max_mps,
            az_mps2: self.last_az,
            r: self.pending_r.take(),
            distance_m: world.distance_m,
            surface: world.profile.surface_index(world.distance_m),
            status,
        });
        cmd
    }
}
