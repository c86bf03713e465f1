//! The simulation loop: physics on its own fixed clock (≥ 1 kHz), the IMU and the controller
//! on theirs (60 Hz and 100 Hz by default, not multiples of each other), events taken in time
//! order. The controller is the core's `LqriController`, exactly as on a robot.

use lqri_core::ratio::{RatioMeter, WindowEnd};
use lqri_core::{DiffDrive, DriveState, LqriController, Mode, Pose2, Twist2, WheelSpeeds};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};

use crate::error::SimError;
use crate::scenario::Resolved;
use crate::terrain::RoadProfile;
use crate::tread::LugTables;
use crate::vehicle::{BodyInput, BodyModel, BodyState, Contact, VehicleParams, WheelDrive};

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
}

/// One IMU sample as the controller received it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ImuRecord {
    /// Time, s.
    pub t_s: f64,
    /// Body-frame linear acceleration `[x, y, z]`, m/s², gravity, noise and bias included.
    pub accel_mps2: [f64; 3],
    /// Body-frame angular velocity `[roll, pitch, yaw]` rates, rad/s (no noise modelled).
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

/// The physical world: terrain, body, wheels, pose and IMU.
pub(crate) struct World {
    pub(crate) profile: RoadProfile,
    body: BodyModel,
    drive: WheelDrive,
    half_base_m: f64,
    /// The wheels' geometry: wheel speeds to body twist.
    geometry: DiffDrive,
    imu_x_m: f64,
    dt_s: f64,
    pub(crate) x: BodyState,
    contact: Contact,
    w: BodyInput,
    pub(crate) pose: Pose2,
    /// `(cos θ, sin θ)`, advanced by rotation rather than recomputed each step.
    heading: (f64, f64),
    pub(crate) distance_m: f64,
    /// Distance each side's wheels have rolled (left, right), m: the phase of their lugs.
    rolled_m: [f64; 2],
    lugs: Option<LugTables>,
    wheels: WheelSpeeds,
    pub(crate) accel: [f64; 3],
    pub(crate) prev_accel: [f64; 3],
    alias_alpha: Option<f64>,
    /// Gravity in the published acceleration: 1 (included) or 0 (removed by the driver).
    gravity_scale: f64,
}

impl World {
    pub(crate) fn new(
        vehicle: &VehicleParams,
        profile: RoadProfile,
        physics_hz: f64,
        seed: u64,
    ) -> Result<Self, SimError> {
        let dt_s = 1.0 / physics_hz;
        let body = BodyModel::new(vehicle, dt_s)?;
        let mut world = Self {
            profile,
            drive: WheelDrive::new(vehicle, dt_s),
            half_base_m: vehicle.wheelbase_m / 2.0,
            geometry: DiffDrive::new(vehicle.track_width_m).map_err(|e| {
                SimError::range("vehicle.track_width_m", vehicle.track_width_m, e.to_string())
            })?,
            imu_x_m: vehicle.imu_offset_x_m,
            dt_s,
            x: BodyState::zeros(),
            contact: Contact::BOTH,
            w: BodyInput::zeros(),
            pose: Pose2::default(),
            heading: (1.0, 0.0),
            distance_m: 0.0,
            rolled_m: [0.0; 2],
            lugs: LugTables::new(&vehicle.tread, seed),
            wheels: WheelSpeeds::ZERO,
            accel: [0.0, 0.0, G_MPS2 * gravity_scale_of(vehicle)],
            prev_accel: [0.0, 0.0, G_MPS2 * gravity_scale_of(vehicle)],
            alias_alpha: vehicle
                .imu
                .anti_alias
                .then(|| 1.0 - (-std::f64::consts::TAU * 0.4 * vehicle.imu.rate_hz * dt_s).exp()),
            gravity_scale: gravity_scale_of(vehicle),
            body,
        };
        world.w = world.road_input(0.0, 0.0);
        world.x = world.body.equilibrium(&world.w, vehicle.wheelbase_m);
        Ok(world)
    }

    /// Axle heights and their rates at body speed `v` (mean of left and right tracks).
    fn road_input(&self, v_mps: f64, a_x: f64) -> BodyInput {
        let axle = |s: f64| {
            let (z, slope) = self.profile.axle_height_and_slope(s);
            (z, slope * v_mps)
        };
        let (s_f, s_r) = (self.distance_m + self.half_base_m, self.distance_m - self.half_base_m);
        let (mut uf, mut duf) = axle(s_f);
        let (mut ur, mut dur) = axle(s_r);
        if let Some(lugs) = &self.lugs {
            let speeds = [self.wheels.left_mps, self.wheels.right_mps];
            // Each axle follows the mean of its two hubs.
            let hubs = |first: usize| {
                (0..2).fold((0.0, 0.0), |(z, dz), side| {
                    let (h, slope) = lugs.at(first + side, self.rolled_m[side]);
                    (z + 0.5 * h, dz + 0.5 * slope * speeds[side])
                })
            };
            for ((u, du), (s, first)) in
                [(&mut uf, &mut duf), (&mut ur, &mut dur)].into_iter().zip([(s_f, 0), (s_r, 2)])
            {
                let relief = self.profile.lug_relief_m(s);
                if relief > 0.0 {
                    let (h, dh) = hubs(first);
                    *u += relief * h;
                    *du += relief * dh;
                }
            }
        }
        BodyInput::new(uf, duf, ur, dur, a_x)
    }

    pub(crate) fn step(&mut self, command: WheelSpeeds) {
        let v_old = self.speed_mps();
        self.wheels = WheelSpeeds {
            left_mps: self.drive.step(self.wheels.left_mps, command.left_mps),
            right_mps: self.drive.step(self.wheels.right_mps, command.right_mps),
        };
        let Twist2 { linear_mps: v, angular_radps: omega } = self.geometry.twist(self.wheels);
        let a_x = (v - v_old) / self.dt_s;
        let turn = omega * self.dt_s;
        let (cos_mid, sin_mid) = rotate(self.heading, 0.5 * turn);
        self.pose.x_m += v * cos_mid * self.dt_s;
        self.pose.y_m += v * sin_mid * self.dt_s;
        self.pose.theta_rad += turn;
        self.heading = rotate(self.heading, turn);
        self.distance_m += v * self.dt_s;
        self.rolled_m[0] += self.wheels.left_mps * self.dt_s;
        self.rolled_m[1] += self.wheels.right_mps * self.dt_s;
        let mut w_old = self.w;
        w_old[4] = a_x;
        self.w = self.road_input(v, a_x);
        let step = self.body.step(&self.x, self.contact, &w_old, &self.w);
        (self.x, self.contact) = (step.x, step.contact);
        let (z_dd, phi_dd) = (step.z_dd_mps2, step.phi_dd_radps2);
        let phi = self.x[2];
        // Gravity's body-frame components (small pitch), unless the driver removes them.
        let g = G_MPS2 * self.gravity_scale;
        let raw = [a_x - g * phi, v * omega, g + z_dd + self.imu_x_m * phi_dd];
        self.prev_accel = self.accel;
        match self.alias_alpha {
            Some(alpha) => {
                for (a, r) in self.accel.iter_mut().zip(raw) {
                    *a += alpha * (r - *a);
                }
            }
            None => self.accel = raw,
        }
    }

    pub(crate) fn speed_mps(&self) -> f64 {
        self.geometry.twist(self.wheels).linear_mps
    }

    pub(crate) fn yaw_rate_radps(&self) -> f64 {
        self.geometry.twist(self.wheels).angular_radps
    }

    /// The wheels' geometry.
    pub(crate) fn geometry(&self) -> DiffDrive {
        self.geometry
    }
}

fn gravity_scale_of(vehicle: &VehicleParams) -> f64 {
    match vehicle.imu.gravity {
        lqri_core::Gravity::Included => 1.0,
        lqri_core::Gravity::Removed => 0.0,
    }
}

/// `(cos, sin)` of an angle advanced by `delta` rad: a short series for the small steps of a
/// physics tick (error below 1e-16 for |δ| < 0.01), a full evaluation otherwise.
fn rotate((c, s): (f64, f64), delta: f64) -> (f64, f64) {
    let (sd, cd) = if delta.abs() < 0.01 {
        let d2 = delta * delta;
        (delta * (1.0 - d2 / 6.0 * (1.0 - d2 / 20.0)), 1.0 - d2 / 2.0 * (1.0 - d2 / 12.0))
    } else {
        delta.sin_cos()
    };
    let (c2, s2) = (c * cd - s * sd, s * cd + c * sd);
    // Keep the pair on the unit circle against slow rounding drift.
    let norm = 1.5 - 0.5 * (c2 * c2 + s2 * s2);
    (c2 * norm, s2 * norm)
}

/// The IMU's sampling: interpolation between physics steps, then bias and white noise.
pub(crate) struct Imu {
    rate_hz: f64,
    next: u64,
    bias: [f64; 3],
    noise: Option<Normal<f64>>,
    rng: ChaCha8Rng,
}

impl Imu {
    pub(crate) fn new(vehicle: &VehicleParams, seed: u64) -> Self {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        rng.set_stream(u64::MAX - 1);
        let bias_dist = Normal::new(0.0, vehicle.imu.bias_std_mps2).ok();
        let mut bias = [0.0; 3];
        for b in &mut bias {
            *b = bias_dist.map_or(0.0, |d| d.sample(&mut rng));
        }
        Self {
            rate_hz: vehicle.imu.rate_hz,
            next: 0,
            bias,
            noise: Normal::new(0.0, vehicle.imu.noise_std_mps2).ok(),
            rng,
        }
    }

    pub(crate) fn next_time_s(&self) -> f64 {
        self.next as f64 / self.rate_hz
    }

    /// The sample at `t_s`, between physics steps at `t0` and `t1`.
    pub(crate) fn sample(&mut self, t_s: f64, t0: f64, t1: f64, a0: &[f64; 3], a1: &[f64; 3]) -> [f64; 3] {
        let f = ((t_s - t0) / (t1 - t0)).clamp(0.0, 1.0);
        let mut out = [0.0; 3];
        for (i, o) in out.iter_mut().enumerate() {
            let noise = self.noise.map_or(0.0, |n| n.sample(&mut self.rng));
            *o = a0[i] + (a1[i] - a0[i]) * f + self.bias[i] + noise;
        }
        self.next += 1;
        out
    }
}

/// How the wheels are commanded.
pub enum Driver {
    /// The LQR-I controller (closed or open loop, as configured).
    Controller(Box<LqriController>),
    /// Both wheels at a constant speed, m/s, with a ratio meter listening (terrain curves).
    Constant {
        /// The wheel speed command, m/s.
        speed_mps: f64,
        /// The meter.
        meter: Box<RatioMeter>,
        /// Length of terrain to generate, m; beyond it the terrain repeats. `None`: as long as
        /// the run needs. Give [`path_profile_length_m`] to drive the very ground a
        /// controller's run of the same scenario drives, over and over.
        profile_length_m: Option<f64>,
    },
}

/// Runs a resolved scenario with its controller.
pub fn simulate(resolved: &Resolved) -> Result<RunResult, SimError> {
    let controller = LqriController::new(&resolved.scenario.controller.validate()?);
    run_with(resolved, Driver::Controller(Box::new(controller)))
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

/// Runs a resolved scenario with `driver` commanding the wheels.
pub fn run_with(resolved: &Resolved, mut driver: Driver) -> Result<RunResult, SimError> {
    let sc = &resolved.scenario;
    let length = match &driver {
        Driver::Controller(_) => path_profile_length_m(resolved),
        Driver::Constant { profile_length_m: Some(l), .. } => *l,
        Driver::Constant { speed_mps, .. } => (speed_mps.abs() * sc.time_limit_s + 5.0).max(20.0),
    };
    let profile = profile_for(resolved, length)?;
    let surfaces = profile.surface_names().to_vec();
    let surface_starts_m = profile.surface_starts_m().to_vec();
    let mut world = World::new(&resolved.vehicle, profile, sc.physics_hz, sc.seed)?;
    let mut imu = Imu::new(&resolved.vehicle, sc.seed);
    let ctrl_hz = 1.0 / sc.controller.lqr.dt_s;
    // The command is read back as a twist on the controller's geometry, as it was computed.
    let w = sc.controller.vehicle.track_width_m;
    let command_geometry = DiffDrive::new(w)
        .map_err(|e| SimError::range("controller.vehicle.track_width_m", w, e.to_string()))?;
    let (mode, ki) = (sc.controller.mode, sc.controller.regulator.ki);
    let mut next_tick = 0u64;
    let mut command = WheelSpeeds::ZERO;
    let steps = (sc.time_limit_s * sc.physics_hz).ceil() as u64;
    let mut rows = Vec::with_capacity((sc.time_limit_s * ctrl_hz) as usize + 1);
    let mut windows = Vec::new();
    let mut imu_records = Vec::with_capacity((sc.time_limit_s * resolved.vehicle.imu.rate_hz) as usize + 1);
    let mut reached_at_s = None;
    let mut end_s = sc.time_limit_s;
    let (mut last_az, mut pending_r) = (G_MPS2, None);
    let (mut window_speed_sum, mut window_speed_n) = (0.0, 0u32);

    for k in 0..steps {
        let t0 = k as f64 / sc.physics_hz;
        let t1 = (k + 1) as f64 / sc.physics_hz;
        if t0 >= end_s {
            break;
        }
        world.step(command);
        loop {
            let t_imu = imu.next_time_s();
            let t_tick = next_tick as f64 / ctrl_hz;
            if t_imu.min(t_tick) > t1 {
                break;
            }
            if t_imu <= t_tick {
                let a = imu.sample(t_imu, t0, t1, &world.prev_accel, &world.accel);
                last_az = a[2];
                imu_records.push(ImuRecord {
                    t_s: t_imu,
                    accel_mps2: a,
                    gyro_radps: [0.0, world.x[3], world.yaw_rate_radps()],
                });
                window_speed_sum += world.speed_mps();
                window_speed_n += 1;
                let end = match &mut driver {
                    Driver::Controller(c) => c.push_imu(t_imu, a),
                    Driver::Constant { meter, .. } => meter.push(&[a[2]]),
                };
                if let Some(WindowEnd::Ratio(r)) = end {
                    let v_max_mps = match &driver {
                        Driver::Controller(c) => c.target_limit_mps(),
                        Driver::Constant { speed_mps, .. } => *speed_mps,
                    };
                    windows.push(WindowRecord {
                        t_s: t_imu,
                        r,
                        v_max_mps,
                        speed_mps: window_speed_sum / f64::from(window_speed_n.max(1)),
                        distance_m: world.distance_m,
                        surface: world.profile.surface_index(world.distance_m),
                    });
                    pending_r = Some(r);
                }
                if end.is_some() {
                    (window_speed_sum, window_speed_n) = (0.0, 0);
                }
            } else {
                let (cmd, v_max_mps) = match &mut driver {
                    Driver::Controller(c) => {
                        c.update_pose(t_tick, world.pose);
                        c.update_speed(t_tick, world.speed_mps());
                        let out = c.tick(t_tick);
                        if out.status.state == DriveState::Arrived && reached_at_s.is_none() {
                            reached_at_s = Some(t_tick);
                            end_s = end_s.min(t_tick + sc.after_arrival_s);
                        }
                        (out.wheels, out.status.v_max_mps)
                    }
                    Driver::Constant { speed_mps, .. } => {
                        (WheelSpeeds { left_mps: *speed_mps, right_mps: *speed_mps }, *speed_mps)
                    }
                };
                command = cmd;
                let cmd_twist = command_geometry.twist(cmd);
                rows.push(Row {
                    t_s: t_tick,
                    pose: world.pose,
                    cmd_speed_mps: cmd_twist.linear_mps,
                    cmd_yaw_rate_radps: cmd_twist.angular_radps,
                    speed_mps: world.speed_mps(),
                    yaw_rate_radps: world.yaw_rate_radps(),
                    v_max_mps,
                    az_mps2: last_az,
                    r: pending_r.take(),
                    distance_m: world.distance_m,
                    surface: world.profile.surface_index(world.distance_m),
                });
                next_tick += 1;
            }
        }
    }
    Ok(RunResult {
        name: sc.name.clone(),
        mode,
        ki,
        rows,
        windows,
        imu: imu_records,
        reached_at_s,
        surfaces,
        surface_starts_m,
    })
}
