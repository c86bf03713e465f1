//! The vehicle's parameters: geometry, mass and tyres, wheel lag, the IMU, and the `jackal`
//! and `husky` presets; its dynamics are in [`crate::body`].

use serde::{Deserialize, Serialize};

pub use crate::body::{BodyInput, BodyModel, BodyState, BodyStep, Contact, G_MPS2, WheelDrive};
use crate::error::SimError;
use crate::tread::Tread;

/// Physical parameters of a vehicle. Presets: [`VehicleParams::jackal`], [`VehicleParams::husky`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct VehicleParams {
    /// Name shown in outputs.
    pub name: String,
    /// Track width `w`, m.
    pub track_width_m: f64,
    /// Wheelbase (front to rear axle), m.
    pub wheelbase_m: f64,
    /// Wheel radius, m.
    pub wheel_radius_m: f64,
    /// Total mass, kg.
    pub mass_kg: f64,
    /// Pitch moment of inertia about the centre of mass, kg·m².
    pub pitch_inertia_kgm2: f64,
    /// Roll moment of inertia about the centre of mass, kg·m² (0: the body does not roll, its
    /// IMU's y then only the turn's).
    #[serde(default)]
    pub roll_inertia_kgm2: f64,
    /// Height of the centre of mass above the axles, m.
    pub cg_height_m: f64,
    /// Vertical stiffness of one axle (two tyres), N/m.
    pub axle_stiffness_n_per_m: f64,
    /// Vertical damping of one axle (two tyres), N·s/m.
    pub axle_damping_ns_per_m: f64,
    /// Length of a tyre's contact patch along the path, m: the terrain is averaged over it.
    pub contact_patch_m: f64,
    /// Wheel speed time constant, s.
    pub wheel_time_constant_s: f64,
    /// Wheel acceleration limit, m/s².
    pub wheel_accel_limit_mps2: f64,
    /// Top speed, m/s.
    pub max_speed_mps: f64,
    /// IMU position ahead of the centre of mass, m.
    pub imu_offset_x_m: f64,
    /// IMU height above the centre of mass, m: pitch and roll accelerations move it fore and
    /// aft and from side to side.
    #[serde(default)]
    pub imu_height_m: f64,
    /// The IMU.
    pub imu: ImuParams,
    /// The tyres' tread (none unless given).
    #[serde(default)]
    pub tread: Tread,
}

/// A body-mounted accelerometer.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ImuParams {
    /// Sampling rate, Hz.
    pub rate_hz: f64,
    /// White noise standard deviation per sample and axis, m/s².
    pub noise_std_mps2: f64,
    /// Standard deviation of the constant bias drawn per run and axis, m/s².
    pub bias_std_mps2: f64,
    /// A first-order anti-aliasing low-pass at 0.4·rate before sampling (cheap IMUs have none).
    #[serde(default)]
    pub anti_alias: bool,
    /// Full scale of each axis, m/s²: a reading beyond it is clipped there, as an
    /// accelerometer saturates (default ±16 g, the controller's `imu.range_mps2`, so that it
    /// sees the saturation).
    #[serde(default = "default_range_mps2")]
    pub range_mps2: f64,
    /// Whether the driver publishes gravity (`included`, raw, the default) or subtracts it
    /// (`removed`, as some drivers do), so that both settings of the controller's
    /// `imu.gravity` can be tried end to end.
    #[serde(default)]
    pub gravity: lqri_core::Gravity,
}

fn default_range_mps2() -> f64 {
    lqri_core::config::DEFAULT_IMU_RANGE_MPS2
}

impl VehicleParams {
    /// Clearpath Jackal with the paper's 60 Hz IMU board. Where each value comes from:
    /// - track width 0.4 m, top speed 2 m/s, IMU at 60 Hz: the paper (§3.1, §5);
    /// - mass 17 kg, wheelbase 0.262 m, wheel radius 0.098 m, body 0.51 × 0.43 × 0.25 m:
    ///   Clearpath's data sheet; pitch inertia of a uniform 0.51 × 0.25 m box; centre of mass
    ///   0.1 m above the axles; IMU 0.1 m ahead of it (a payload-plate mount);
    /// - tyres: a 15 Hz heave mode (SPEC §10's 10–25 Hz for a robot this size) with 25 %
    ///   damping (loaded rubber tyres; with 10 % the window-to-window scatter of r makes the
    ///   regulator wander far more than the paper's figures show); contact patch 2 cm;
    /// - wheels: 80 ms speed lag and a 10 m/s² traction limit (friction ≈ 1 on concrete; the
    ///   Jackal's own velocity controller allows 20 m/s²);
    /// - IMU noise 0.05 m/s² and bias 0.02 m/s²: a low-cost MEMS board;
    /// - roll inertia of a uniform 0.43 × 0.25 m box (the data sheet's width and height); the
    ///   IMU at the centre of mass's height (`imu_height_m` 0: no source gives the board's).
    pub fn jackal() -> Self {
        let mass = 17.0;
        let (k, c) = axle_for_mode(mass, 15.0, 0.25);
        Self {
            name: "jackal".into(),
            track_width_m: 0.4,
            wheelbase_m: 0.262,
            wheel_radius_m: 0.098,
            mass_kg: mass,
            pitch_inertia_kgm2: mass * (0.51f64.powi(2) + 0.25f64.powi(2)) / 12.0,
            roll_inertia_kgm2: mass * (0.43f64.powi(2) + 0.25f64.powi(2)) / 12.0,
            cg_height_m: 0.1,
            axle_stiffness_n_per_m: k,
            axle_damping_ns_per_m: c,
            contact_patch_m: 0.02,
            wheel_time_constant_s: 0.08,
            wheel_accel_limit_mps2: 10.0,
            max_speed_mps: 2.0,
            imu_offset_x_m: 0.1,
            imu_height_m: 0.0,
            imu: ImuParams {
                rate_hz: 60.0,
                noise_std_mps2: 0.05,
                bias_std_mps2: 0.02,
                anti_alias: false,
                range_mps2: default_range_mps2(),
                gravity: lqri_core::Gravity::Included,
            },
            tread: Tread::default(),
        }
    }

    /// Clearpath Husky A200, calibrated on the BorealTC logs (`lqri terrain fit` prints the
    /// measurements; `scripts/borealtc_fit.sh` reruns them). Where each value comes from:
    /// - track 0.555 m, wheelbase 0.512 m, 330 mm tyres (radius 0.165 m), 50 kg, body
    ///   0.99 × 0.67 × 0.39 m, top speed 1.0 m/s: Clearpath's data sheet; pitch inertia of a
    ///   uniform 0.99 × 0.39 m box;
    /// - IMU at 100 Hz, noise 0.06 m/s² (the standard deviation of `az` in the
    ///   stationary seconds of ASPHALT/01, FLOORING/03 and SNOW/06: 0.055–0.066), bias
    ///   0.02 m/s² (their means, 9.776–9.812 m/s², spread about g);
    /// - tread: on asphalt, flooring, ice and snow the spectrum is a series of lines at
    ///   multiples of 17.1 (16.9–17.3) cycles per metre rolled (3.9 Hz at 0.23 m/s, 6.8 at
    ///   0.39, 9.4 at 0.55, 13.4 at 0.79): a lug pitch of 58 mm, about 18 lugs per turn;
    /// - tyres: a 13 Hz heave mode. On ICE/03 and ICE/12 the same frequencies are harmonics 2
    ///   and 4 at 0.39 m/s and 1 and 2 at 0.79 m/s; comparing their powers, the response at
    ///   13.5 Hz is 2.6 times that at 6.75 Hz and 3.8 times that at 27 Hz. That is 83 kN/m per
    ///   tyre, a 1.5 mm static deflection, hence a contact patch of 2√(2Rδ) ≈ 4.5 cm;
    /// - lug harmonics 1–6: the 5th is in the spectrum at 0.23 m/s (20.5 Hz on FLOORING/03),
    ///   and at 0.79 m/s the 4th, 54 Hz, appears folded to 46 Hz (the IMU has no
    ///   anti-aliasing filter);
    /// - damping 40 % and harmonic decay 0.5: chosen on a grid (ζ 0.2–0.4, decay 0.5–1.0, 4 or
    ///   6 harmonics) so that one lug relief per surface gives the measured rise of r with
    ///   speed on asphalt (0.23, 0.47, 0.79 m/s) and ice (0.39, 0.79 m/s) to within a factor
    ///   of 1.25;
    /// - wheels: a 2 m/s² acceleration limit (the fastest change in the wheel files is
    ///   1.84 m/s², averaged over their 0.154 s steps) and a 0.2 s lag (an estimate: the wheel
    ///   files are too coarse to show it).
    ///
    /// - roll inertia of a uniform 0.67 × 0.39 m box (Clearpath's width and height, as the
    ///   pitch inertia takes its length and height); the IMU at the centre of mass's height
    ///   (`imu_height_m` 0: BorealTC does not say where its IMU sits). The roll mode is then
    ///   16.1 Hz with 50 % damping.
    ///
    /// A Husky scenario must set `controller.ratio.fs_hz = 100` and a `V_lim` of at most 1 m/s.
    pub fn husky() -> Self {
        let mass = 50.0;
        let (k, c) = axle_for_mode(mass, 13.0, 0.4);
        Self {
            name: "husky".into(),
            track_width_m: 0.555,
            wheelbase_m: 0.512,
            wheel_radius_m: 0.165,
            mass_kg: mass,
            pitch_inertia_kgm2: mass * (0.99f64.powi(2) + 0.39f64.powi(2)) / 12.0,
            roll_inertia_kgm2: mass * (0.67f64.powi(2) + 0.39f64.powi(2)) / 12.0,
            cg_height_m: 0.15,
            axle_stiffness_n_per_m: k,
            axle_damping_ns_per_m: c,
            contact_patch_m: 0.045,
            wheel_time_constant_s: 0.2,
            wheel_accel_limit_mps2: 2.0,
            max_speed_mps: 1.0,
            imu_offset_x_m: 0.0,
            imu_height_m: 0.0,
            imu: ImuParams {
                rate_hz: 100.0,
                noise_std_mps2: 0.06,
                bias_std_mps2: 0.02,
                anti_alias: false,
                range_mps2: default_range_mps2(),
                gravity: lqri_core::Gravity::Included,
            },
            tread: Tread { lug_pitch_m: 0.058, harmonic_decay: 0.5, harmonics: 6 },
        }
    }

    /// A preset by name (`jackal`, `husky`).
    pub fn preset(name: &str) -> Result<Self, SimError> {
        match name {
            "jackal" => Ok(Self::jackal()),
            "husky" => Ok(Self::husky()),
            _ => Err(SimError::UnknownPreset {
                kind: "vehicle",
                name: name.into(),
                known: "jackal, husky".into(),
            }),
        }
    }

    /// Heave natural frequency `√(2k/m)/2π`, Hz.
    pub fn heave_frequency_hz(&self) -> f64 {
        (2.0 * self.axle_stiffness_n_per_m / self.mass_kg).sqrt() / std::f64::consts::TAU
    }

    /// Checks every field; `prefix` names the table in messages.
    pub fn validate(&self, prefix: &str) -> Result<(), SimError> {
        let check = |name: &str, v: f64, lo: f64, hi: f64, open_lo: bool| {
            let ok = v.is_finite() && if open_lo { v > lo } else { v >= lo } && v <= hi;
            if ok {
                Ok(())
            } else {
                let bracket = if open_lo { "(" } else { "[" };
                Err(SimError::range(format!("{prefix}.{name}"), v, format!("{bracket}{lo}, {hi}]")))
            }
        };
        check("track_width_m", self.track_width_m, 0.0, 10.0, true)?;
        check("wheelbase_m", self.wheelbase_m, 0.0, 10.0, true)?;
        check("wheel_radius_m", self.wheel_radius_m, 0.0, 2.0, true)?;
        check("mass_kg", self.mass_kg, 0.0, 1e5, true)?;
        check("pitch_inertia_kgm2", self.pitch_inertia_kgm2, 0.0, 1e6, true)?;
        if self.roll_inertia_kgm2 != 0.0 {
            // A vanishing inertia is not a rigid body but a model that cannot be stepped.
            check("roll_inertia_kgm2", self.roll_inertia_kgm2, 1e-6, 1e6, false).map_err(|_| {
                SimError::range(
                    format!("{prefix}.roll_inertia_kgm2"),
                    self.roll_inertia_kgm2,
                    "0 (no roll) or [1e-6, 1e6]",
                )
            })?;
        }
        check("cg_height_m", self.cg_height_m, 0.0, 5.0, false)?;
        check("axle_stiffness_n_per_m", self.axle_stiffness_n_per_m, 0.0, 1e9, true)?;
        check("axle_damping_ns_per_m", self.axle_damping_ns_per_m, 0.0, 1e7, false)?;
        check("contact_patch_m", self.contact_patch_m, 0.0, 1.0, false)?;
        check("wheel_time_constant_s", self.wheel_time_constant_s, 0.0, 10.0, true)?;
        check("wheel_accel_limit_mps2", self.wheel_accel_limit_mps2, 0.0, 100.0, true)?;
        check("max_speed_mps", self.max_speed_mps, 0.0, 50.0, true)?;
        check("imu_offset_x_m", self.imu_offset_x_m, -10.0, 10.0, false)?;
        check("imu_height_m", self.imu_height_m, -10.0, 10.0, false)?;
        // At least twice the 10 Hz Nyquist rate of the paper's 5 Hz threshold; at most half
        // the ratio's 10 kHz limit, so a rate measured from the samples stays under it.
        check("imu.rate_hz", self.imu.rate_hz, 20.0, 5_000.0, false)?;
        check("imu.noise_std_mps2", self.imu.noise_std_mps2, 0.0, 10.0, false)?;
        check("imu.bias_std_mps2", self.imu.bias_std_mps2, 0.0, 10.0, false)?;
        check("imu.range_mps2", self.imu.range_mps2, 0.0, 10_000.0, true)?;
        check("tread.lug_pitch_m", self.tread.lug_pitch_m, 0.0, 1.0, false)?;
        check("tread.harmonic_decay", self.tread.harmonic_decay, 0.0, 4.0, false)?;
        let harmonics = self.tread.harmonics as f64;
        check("tread.harmonics", harmonics, 1.0, crate::tread::MAX_HARMONICS as f64, false)?;
        Ok(())
    }
}

/// Axle stiffness and damping giving a heave mode of `f_hz` with damping ratio `zeta` for a
/// body of `mass_kg` on two axles.
pub fn axle_for_mode(mass_kg: f64, f_hz: f64, zeta: f64) -> (f64, f64) {
    let omega = std::f64::consts::TAU * f_hz;
    let k_total = mass_kg * omega * omega;
    let c_total = 2.0 * zeta * (k_total * mass_kg).sqrt();
    (k_total / 2.0, c_total / 2.0)
}
