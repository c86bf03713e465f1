//! The physical world of a run: the terrain under the wheels, the body on its tyres, the
//! wheels and the pose, stepped on the physics clock.

use lqri_core::{DiffDrive, Pose2, Twist2, WheelSpeeds};

use crate::error::SimError;
use crate::roll::{RollInput, RollModel, RollState};
use crate::terrain::{RoadProfile, Side};
use crate::tread::LugTables;
use crate::vehicle::{BodyInput, BodyModel, BodyState, Contact, G_MPS2, VehicleParams, WheelDrive};

/// The physical world: terrain, body, wheels, pose and IMU.
pub(crate) struct World {
    pub(crate) profile: RoadProfile,
    body: BodyModel,
    drive: WheelDrive,
    half_base_m: f64,
    /// The wheels' geometry: wheel speeds to body twist.
    geometry: DiffDrive,
    imu_x_m: f64,
    imu_height_m: f64,
    /// The body's roll (`None`: a vehicle with no roll inertia), its state and input.
    roll: Option<RollModel>,
    roll_x: RollState,
    roll_w: RollInput,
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
            imu_height_m: vehicle.imu_height_m,
            roll: RollModel::new(vehicle, dt_s)?,
            roll_x: RollState::zeros(),
            roll_w: RollInput::zeros(),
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
        world.roll_w = world.roll_input(0.0);
        world.roll_x = RollModel::equilibrium(&world.roll_w, vehicle.track_width_m);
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
            for ((u, du), (s, rear)) in
                [(&mut uf, &mut duf), (&mut ur, &mut dur)].into_iter().zip([(s_f, false), (s_r, true)])
            {
                let relief = self.profile.lug_relief_m(s);
                if relief > 0.0 {
                    let (h, dh) = lugs.axle(rear, self.rolled_m, speeds);
                    *u += relief * h;
                    *du += relief * dh;
                }
            }
        }
        BodyInput::new(uf, duf, ur, dur, a_x)
    }

    /// The tracks' height difference, left less right, averaged over the axles, and its rate
    /// at body speed `v` (lugs included: each wheel has its own phase).
    fn roll_input(&self, v_mps: f64) -> RollInput {
        if self.roll.is_none() {
            return RollInput::zeros();
        }
        let speeds = [self.wheels.left_mps, self.wheels.right_mps];
        let mut w = RollInput::zeros();
        for (s, rear) in
            [(self.distance_m + self.half_base_m, false), (self.distance_m - self.half_base_m, true)]
        {
            let (zl, sl) = self.profile.height_and_slope(Side::Left, s);
            let (zr, sr) = self.profile.height_and_slope(Side::Right, s);
            let (mut d, mut dd) = (zl - zr, (sl - sr) * v_mps);
            if let Some(lugs) = &self.lugs {
                let relief = self.profile.lug_relief_m(s);
                if relief > 0.0 {
                    let [(hl, dhl), (hr, dhr)] = lugs.wheels(rear, self.rolled_m, speeds);
                    d += relief * (hl - hr);
                    dd += relief * (dhl - dhr);
                }
            }
            w += RollInput::new(0.5 * d, 0.5 * dd);
        }
        w
    }

    /// The body's roll over one step to the inputs at speed `v`: `(ψ, ψ̈)`, rad and rad/s².
    fn step_roll(&mut self, v_mps: f64) -> (f64, f64) {
        let w1 = self.roll_input(v_mps);
        let Some(roll) = &self.roll else { return (0.0, 0.0) };
        let (x, psi_dd) = roll.step(&self.roll_x, &self.roll_w, &w1);
        (self.roll_x, self.roll_w) = (x, w1);
        (x.x, psi_dd)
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
        let [left_m, right_m] = &mut self.rolled_m;
        *left_m += self.wheels.left_mps * self.dt_s;
        *right_m += self.wheels.right_mps * self.dt_s;
        let mut w_old = self.w;
        // The longitudinal acceleration (input 5, `a_x`) is held over the step, not averaged.
        w_old.a = a_x;
        self.w = self.road_input(v, a_x);
        let step = self.body.step(&self.x, self.contact, &w_old, &self.w);
        (self.x, self.contact) = (step.x, step.contact);
        let (z_dd, phi_dd) = (step.z_dd_mps2, step.phi_dd_radps2);
        let phi = self.x.z;
        let (psi, psi_dd) = self.step_roll(v);
        // Specific force in the body frame (small angles; pitch φ nose up, roll ψ left side
        // up): gravity's components unless the driver removes them, and the IMU's own motion
        // at its height above the centre of mass (nose up swings it back, left up to the right).
        let g = G_MPS2 * self.gravity_scale;
        let h = self.imu_height_m;
        let raw =
            [a_x + g * phi - h * phi_dd, v * omega + g * psi - h * psi_dd, g + z_dd + self.imu_x_m * phi_dd];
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

    /// The body's roll rate `ψ̇` (left side up), rad/s.
    pub(crate) fn roll_rate_radps(&self) -> f64 {
        self.roll_x.y
    }

    /// The body's pitch rate `φ̇`, rad/s.
    pub(crate) fn pitch_rate_radps(&self) -> f64 {
        self.x.w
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
