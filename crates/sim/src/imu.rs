//! The IMU on its own clock, and the physics clock that carries the world and the IMU
//! together: one step of the world, then every IMU sample due by its end.

use lqri_core::WheelSpeeds;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};

use crate::run::ImuRecord;
use crate::vehicle::VehicleParams;
use crate::world::World;

/// The IMU's sampling: interpolation between physics steps, then bias and white noise, then
/// its full scale.
pub(crate) struct Imu {
    rate_hz: f64,
    range_mps2: f64,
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
            range_mps2: vehicle.imu.range_mps2,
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
        for (((o, p), q), b) in out.iter_mut().zip(a0).zip(a1).zip(self.bias) {
            let noise = self.noise.map_or(0.0, |n| n.sample(&mut self.rng));
            *o = (p + (q - p) * f + b + noise).clamp(-self.range_mps2, self.range_mps2);
        }
        self.next += 1;
        out
    }
}

/// The world and its IMU on the physics clock.
pub(crate) struct Physics {
    pub(crate) world: World,
    imu: Imu,
    physics_hz: f64,
    steps: u64,
}

impl Physics {
    pub(crate) fn new(world: World, imu: Imu, physics_hz: f64) -> Self {
        Self { world, imu, physics_hz, steps: 0 }
    }

    /// Time at the start of the next step, s.
    pub(crate) fn time_s(&self) -> f64 {
        self.steps as f64 / self.physics_hz
    }

    /// Time at the end of the next step, s.
    pub(crate) fn next_time_s(&self) -> f64 {
        (self.steps + 1) as f64 / self.physics_hz
    }

    /// One physics step with the wheels commanded to `command`; the IMU samples due by its
    /// end are appended to `samples`, in time order.
    pub(crate) fn step(&mut self, command: WheelSpeeds, samples: &mut Vec<ImuRecord>) {
        let (t0, t1) = (self.time_s(), self.next_time_s());
        self.world.step(command);
        self.steps += 1;
        while self.imu.next_time_s() <= t1 {
            let t = self.imu.next_time_s();
            let a = self.imu.sample(t, t0, t1, &self.world.prev_accel, &self.world.accel);
            samples.push(ImuRecord {
                t_s: t,
                accel_mps2: a,
                // Right-handed about x forward, y left, z up (REP 103): the body's pitch is
                // nose up, a rotation about y taken negative.
                gyro_radps: [
                    self.world.roll_rate_radps(),
                    -self.world.pitch_rate_radps(),
                    self.world.yaw_rate_radps(),
                ],
            });
        }
    }
}
