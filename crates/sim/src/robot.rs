//! The simulator as a robot driven from outside: wheel commands in, IMU samples and odometry
//! out, advanced to whatever time the caller's clock says. A ROS 2 stand-in robot is built
//! on it; a run's own controller loop is in [`crate::run`].

use lqri_core::{Pose2, Twist2, WheelSpeeds};

use crate::error::SimError;
use crate::imu::{Imu, Physics};
use crate::run::{ImuRecord, path_profile_length_m, profile_for};
use crate::scenario::Resolved;
use crate::world::World;

/// A simulated robot on a scenario's terrain.
pub struct Robot {
    physics: Physics,
    max_speed_mps: f64,
}

/// What the odometry reports.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Odometry {
    /// Time, s.
    pub t_s: f64,
    /// Pose in the start frame.
    pub pose: Pose2,
    /// Forward speed, m/s.
    pub speed_mps: f64,
    /// Yaw rate, rad/s.
    pub yaw_rate_radps: f64,
}

impl Robot {
    /// The robot of `resolved` at rest at the origin, time 0. The terrain covers the path of
    /// the scenario's waypoints plus 10 m, and repeats beyond.
    pub fn new(resolved: &Resolved) -> Result<Self, SimError> {
        let profile = profile_for(resolved, path_profile_length_m(resolved))?;
        let sc = &resolved.scenario;
        let world = World::new(&resolved.vehicle, profile, sc.physics_hz, sc.seed)?;
        Ok(Self {
            physics: Physics::new(world, Imu::new(&resolved.vehicle, sc.seed), sc.physics_hz),
            max_speed_mps: resolved.vehicle.max_speed_mps,
        })
    }

    /// Simulated time, s.
    pub fn time_s(&self) -> f64 {
        self.physics.time_s()
    }

    /// Advances the physics to `t_s` with the wheels commanded to `command` (clamped to the
    /// vehicle's top speed), appending the IMU samples taken meanwhile to `imu`.
    pub fn advance(&mut self, t_s: f64, command: WheelSpeeds, imu: &mut Vec<ImuRecord>) {
        let clamp =
            |v: f64| if v.is_finite() { v.clamp(-self.max_speed_mps, self.max_speed_mps) } else { 0.0 };
        let command = WheelSpeeds { left_mps: clamp(command.left_mps), right_mps: clamp(command.right_mps) };
        while self.physics.next_time_s() <= t_s {
            self.physics.step(command, imu);
        }
    }

    /// The wheel speeds for a body twist (`v`, m/s; `ω`, rad/s) on this vehicle's track.
    pub fn wheels_for(&self, v_mps: f64, omega_radps: f64) -> WheelSpeeds {
        self.physics.world.geometry().wheels(Twist2 { linear_mps: v_mps, angular_radps: omega_radps })
    }

    /// The odometry now.
    pub fn odometry(&self) -> Odometry {
        Odometry {
            t_s: self.time_s(),
            pose: self.physics.world.pose,
            speed_mps: self.physics.world.speed_mps(),
            yaw_rate_radps: self.physics.world.yaw_rate_radps(),
        }
    }

    /// Name of the surface under the robot.
    pub fn surface(&self) -> &str {
        let names = self.physics.world.profile.surface_names();
        names
            .get(self.physics.world.profile.surface_index(self.physics.world.distance_m))
            .map_or("", String::as_str)
    }
}
