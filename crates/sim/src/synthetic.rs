//! The benchmark's plant, as cheap as a plant can be: eq. 2 (the core's model) integrated at
//! the tick rate, and a vertical acceleration carrying a 15 Hz vibration that grows with
//! speed, plus small deterministic noise. `lqri bench` times the controller against it; the
//! physics of [`crate::run`] would dominate the time measured.

use lqri_core::{DiffDrive, Pose2, WheelSpeeds};

/// A robot on eq. 2 with a synthetic IMU.
#[derive(Debug, Clone, PartialEq)]
pub struct SyntheticRobot {
    /// Pose in the start frame.
    pub pose: Pose2,
    speed_mps: f64,
    noise_state: u64,
}

impl Default for SyntheticRobot {
    fn default() -> Self {
        Self { pose: Pose2::default(), speed_mps: 0.0, noise_state: 0x9e37_79b9_7f4a_7c15 }
    }
}

impl SyntheticRobot {
    /// The vertical acceleration at `t_s`, m/s²: gravity, `8·v·sin(2π·15 Hz·t)`, and noise
    /// uniform in ±0.05.
    pub fn az(&mut self, t_s: f64) -> f64 {
        // xorshift64: deterministic small sensor noise without an RNG.
        self.noise_state ^= self.noise_state << 13;
        self.noise_state ^= self.noise_state >> 7;
        self.noise_state ^= self.noise_state << 17;
        let noise = (self.noise_state >> 11) as f64 / (1u64 << 53) as f64 - 0.5;
        9.81 + 8.0 * self.speed_mps * (std::f64::consts::TAU * 15.0 * t_s).sin() + 0.1 * noise
    }

    /// One Euler step of `dt_s` with the wheels at `wheels` on `model`.
    pub fn drive(&mut self, model: &DiffDrive, wheels: WheelSpeeds, dt_s: f64) {
        let d = model.state_derivative(self.pose.theta_rad, wheels);
        self.pose.x_m += d.x * dt_s;
        self.pose.y_m += d.y * dt_s;
        self.pose.theta_rad += d.z * dt_s;
        self.speed_mps = wheels.body_speed_mps();
    }
}
