//! A scenario: vehicle, terrain sequence, controller configuration (waypoints and mode
//! inside), seed and time limits. A run is a pure function of it.

use lqri_core::{ControllerConfig, Mode};
use serde::{Deserialize, Serialize};

use crate::error::SimError;
use crate::presets;
use crate::terrain::Surface;
use crate::vehicle::VehicleParams;

/// A vehicle by preset name or in full.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(untagged)]
pub enum VehicleRef {
    /// `jackal` or `husky`.
    Preset(String),
    /// Every parameter given.
    Params(Box<VehicleParams>),
}

impl VehicleRef {
    /// The vehicle's parameters: the preset's, or those given (not yet validated).
    pub fn params(&self) -> Result<VehicleParams, SimError> {
        match self {
            VehicleRef::Preset(name) => VehicleParams::preset(name),
            VehicleRef::Params(p) => Ok((**p).clone()),
        }
    }
}

/// A surface by preset name or in full.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(untagged)]
pub enum SurfaceRef {
    /// A preset (`concrete`, `grass`, `mulch`, `iso-a` … `iso-h`).
    Preset(String),
    /// A surface given in full.
    Inline(Surface),
}

/// A name or a table, told apart before the table is read, so that a table's error names its
/// missing or bad field (serde's untagged enums say only "did not match any variant"), and a
/// value TOML cannot read (a number that overflows) is said as TOML says it.
fn table_as<'de, D: serde::Deserializer<'de>, T: serde::de::DeserializeOwned>(
    d: D,
    what: &str,
) -> Result<Result<String, T>, D::Error> {
    use serde::de::Error;
    match toml::Value::deserialize(d)? {
        toml::Value::String(n) => Ok(Ok(n)),
        table @ toml::Value::Table(_) => serde_path_to_error::deserialize(table).map(Err).map_err(|e| {
            let path = e.path().to_string();
            let field = if path == "." { what.to_owned() } else { format!("{what}.{path}") };
            D::Error::custom(format!("{field}: {}", e.into_inner().message().trim()))
        }),
        _ => Err(D::Error::custom(format!("{what}: expected a preset name or a table"))),
    }
}

impl<'de> Deserialize<'de> for VehicleRef {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        Ok(match table_as::<D, VehicleParams>(d, "vehicle")? {
            Ok(name) => VehicleRef::Preset(name),
            Err(params) => VehicleRef::Params(Box::new(params)),
        })
    }
}

impl<'de> Deserialize<'de> for SurfaceRef {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        Ok(match table_as::<D, Surface>(d, "surface")? {
            Ok(name) => SurfaceRef::Preset(name),
            Err(surface) => SurfaceRef::Inline(surface),
        })
    }
}

/// Where a surface begins.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TerrainSegment {
    /// Distance travelled at which this surface begins, m (the first begins at 0).
    pub from_m: f64,
    /// The surface.
    pub surface: SurfaceRef,
}

/// Everything a run depends on.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    /// Name shown in outputs.
    #[serde(default = "default_name")]
    pub name: String,
    /// Seed of every random draw (terrain, IMU noise and bias).
    #[serde(default = "default_seed")]
    pub seed: u64,
    /// Longest simulated time, s.
    #[serde(default = "default_time_limit")]
    pub time_limit_s: f64,
    /// Time simulated after the last waypoint is reached, s.
    #[serde(default = "default_after_arrival")]
    pub after_arrival_s: f64,
    /// Physics rate, Hz (≥ 1 kHz).
    #[serde(default = "default_physics_hz")]
    pub physics_hz: f64,
    /// The vehicle.
    #[serde(default = "default_vehicle")]
    pub vehicle: VehicleRef,
    /// Surfaces along the path, in order of `from_m`.
    pub terrain: Vec<TerrainSegment>,
    /// The controller; its `ratio.fs_hz` must be the vehicle's IMU rate.
    #[serde(default)]
    pub controller: ControllerConfig,
}

fn default_name() -> String {
    "scenario".into()
}
fn default_seed() -> u64 {
    1
}
fn default_time_limit() -> f64 {
    120.0
}
fn default_after_arrival() -> f64 {
    5.0
}
fn default_physics_hz() -> f64 {
    1000.0
}
fn default_vehicle() -> VehicleRef {
    VehicleRef::Preset("jackal".into())
}

/// A scenario with its presets looked up and every field validated.
#[derive(Debug, Clone, PartialEq)]
pub struct Resolved {
    /// The scenario as given.
    pub scenario: Scenario,
    /// The vehicle's parameters.
    pub vehicle: VehicleParams,
    /// The surfaces and their start distances.
    pub segments: Vec<(f64, Surface)>,
}

impl Scenario {
    /// The paper's set-up (SPEC §9): a Jackal, 15 m straight to one waypoint, `V0 = 1`,
    /// `V_lim = 2`, `r0 = 0.1`, on `surfaces` (start distance, preset name).
    pub fn paper(name: &str, surfaces: &[(f64, &str)], mode: Mode, ki: f64, seed: u64) -> Self {
        let mut controller = ControllerConfig { mode, ..ControllerConfig::paper() };
        controller.regulator.ki = ki;
        controller.tracking.waypoints = vec![[15.0, 0.0]];
        Self {
            name: name.into(),
            seed,
            time_limit_s: default_time_limit(),
            after_arrival_s: default_after_arrival(),
            physics_hz: default_physics_hz(),
            vehicle: default_vehicle(),
            terrain: surfaces
                .iter()
                .map(|(from_m, s)| TerrainSegment {
                    from_m: *from_m,
                    surface: SurfaceRef::Preset((*s).into()),
                })
                .collect(),
            controller,
        }
    }

    /// Looks up presets and validates everything, naming the first field at fault.
    pub fn resolve(&self) -> Result<Resolved, SimError> {
        let vehicle = self.vehicle.params()?;
        vehicle.validate("vehicle")?;
        let segments = self
            .terrain
            .iter()
            .map(|seg| {
                let surface = match &seg.surface {
                    SurfaceRef::Preset(name) => presets::surface(name)?,
                    SurfaceRef::Inline(s) => s.clone(),
                };
                Ok((seg.from_m, surface))
            })
            .collect::<Result<Vec<_>, SimError>>()?;
        crate::surface::validate_segments(&segments)?;
        if !(self.time_limit_s.is_finite() && self.time_limit_s > 0.0 && self.time_limit_s <= 86_400.0) {
            return Err(SimError::range("time_limit_s", self.time_limit_s, "(0, 86400] s"));
        }
        if !(self.after_arrival_s.is_finite() && (0.0..=3600.0).contains(&self.after_arrival_s)) {
            return Err(SimError::range("after_arrival_s", self.after_arrival_s, "[0, 3600] s"));
        }
        if !(self.physics_hz.is_finite() && (1000.0..=100_000.0).contains(&self.physics_hz)) {
            return Err(SimError::range("physics_hz", self.physics_hz, "[1000, 100000] Hz"));
        }
        self.controller.validate()?;
        if self.controller.ratio.fs_hz != vehicle.imu.rate_hz {
            return Err(SimError::range(
                "controller.ratio.fs_hz",
                self.controller.ratio.fs_hz,
                format!("the vehicle's IMU rate, vehicle.imu.rate_hz = {} Hz", vehicle.imu.rate_hz),
            ));
        }
        let mut scenario = self.clone();
        if scenario.name.trim().is_empty() {
            scenario.name = self.derived_name();
        }
        Ok(Resolved { scenario, vehicle, segments })
    }

    /// The name of a scenario that gives none: its vehicle, surfaces and mode
    /// (`husky-sandy_loam-closed-loop`), so that its outputs say what ran. The template
    /// `lqri simulate --print-scenario` writes leaves the name empty: a copy edited to another
    /// robot or ground used to keep the template's `concrete-closed-loop`.
    fn derived_name(&self) -> String {
        let vehicle = match &self.vehicle {
            VehicleRef::Preset(name) => name.as_str(),
            // A [vehicle] table (or file) by its own name, as a surface table is.
            VehicleRef::Params(p) if !p.name.trim().is_empty() => p.name.trim(),
            VehicleRef::Params(_) => "vehicle",
        };
        let surfaces: Vec<&str> = self
            .terrain
            .iter()
            .map(|seg| match &seg.surface {
                // A surface file (`sandy.toml`) by its stem.
                SurfaceRef::Preset(name) => {
                    std::path::Path::new(name).file_stem().and_then(|s| s.to_str()).unwrap_or(name)
                }
                SurfaceRef::Inline(s) => s.name.as_str(),
            })
            .collect();
        format!("{vehicle}-{}-{}", surfaces.join("-"), self.controller.mode.as_str())
    }

    /// [`Scenario::resolve`] with the controller's `ratio.fs_hz` set to the vehicle's IMU rate
    /// first (for scenarios made in code, where the rate follows the vehicle).
    pub fn resolve_with_imu_rate(&self) -> Result<Resolved, SimError> {
        let vehicle = self.vehicle.params()?;
        let mut scenario = self.clone();
        scenario.controller.ratio.fs_hz = vehicle.imu.rate_hz;
        scenario.resolve()
    }

    /// The scenario as TOML with comments, for a user to start from. Parsing it gives the
    /// same scenario back.
    pub fn to_commented_toml(&self) -> Result<String, SimError> {
        let mut out = format!(
            "# An lqri simulation scenario. A run is a pure function of this file.\n\n\
             # Name shown in outputs, and of the files: empty names the run after its vehicle, surfaces\n\
             # and mode (jackal-concrete-closed-loop).\nname = {}\n\
             # Seed of every random draw (terrain, IMU noise and bias).\nseed = {}\n\
             # Longest simulated time, s.\ntime_limit_s = {:?}\n\
             # Time simulated after the last waypoint is reached, s.\nafter_arrival_s = {:?}\n\
             # Physics rate, Hz (>= 1000; the IMU and the controller run on their own clocks).\nphysics_hz = {:?}\n\
             # The vehicle (below): a preset (\"jackal\", \"husky\") or a [vehicle] table with every parameter.\n",
            toml_text(&self.name)?,
            self.seed,
            self.time_limit_s,
            self.after_arrival_s,
            self.physics_hz,
        );
        out += "\n# Surfaces along the path ([[terrain]] tables in order of from_m). `surface` is a preset\n\
                 # (concrete, grass, mulch; asphalt, flooring, ice, sandy-loam, snow; iso-a ... iso-h)\n\
                 # or a table with name, lug_relief_m, roughness = { class or\n\
                 # gd_n0_m3, waviness } and features = [{ kind = \"joints\" | \"bumps\", ... }].\n";
        #[derive(Serialize)]
        struct VehicleAndTerrain<'a> {
            vehicle: &'a VehicleRef,
            terrain: &'a [TerrainSegment],
        }
        out += &toml::to_string(&VehicleAndTerrain { vehicle: &self.vehicle, terrain: &self.terrain })
            .map_err(|e| SimError::field("scenario", e.to_string()))?;
        out += "\n";
        out += "# The controller (see `lqri config --print-default`); ratio.fs_hz must equal the IMU rate.\n";
        out += "[controller]\n";
        for line in self.controller.to_commented_toml().lines() {
            match line.strip_prefix('[') {
                Some(table) => out += &format!("[controller.{table}\n"),
                None => {
                    out += line;
                    out.push('\n');
                }
            }
        }
        Ok(out)
    }
}

/// TOML text of a value: a table as `key = value` lines, anything else as a bare value.
fn toml_text<T: Serialize>(v: &T) -> Result<String, SimError> {
    let value = toml::Value::try_from(v).map_err(|e| SimError::field("scenario", e.to_string()))?;
    match value {
        toml::Value::Table(t) => toml::to_string(&t).map_err(|e| SimError::field("scenario", e.to_string())),
        other => Ok(other.to_string()),
    }
}
