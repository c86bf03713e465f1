//! What a surface is: its ISO 8608 roughness, its discrete features (tile joints, stones and
//! roots) and the relief of the lugs it presses into, as a scenario or a fit writes them, and
//! the checks that make a sequence of surfaces one the terrain can be generated from.

use serde::{Deserialize, Serialize};

use crate::error::SimError;

/// ISO 8608's reference spatial frequency `n0`, cycles/m.
pub const ISO_N0_CYCLES_PER_M: f64 = 0.1;

/// ISO 8608 road classes, by their displacement PSD level `G_d(n0)`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[allow(missing_docs)]
pub enum IsoClass {
    A,
    B,
    C,
    D,
    E,
    F,
    G,
    H,
}

impl IsoClass {
    /// Every class, A to H.
    pub const ALL: [IsoClass; 8] = [
        IsoClass::A,
        IsoClass::B,
        IsoClass::C,
        IsoClass::D,
        IsoClass::E,
        IsoClass::F,
        IsoClass::G,
        IsoClass::H,
    ];

    /// `G_d(n0)`, m³ (ISO 8608 class means: 16·4^k × 10⁻⁶).
    pub fn gd_n0_m3(self) -> f64 {
        16e-6 * 4f64.powi(self as i32)
    }

    /// The class letter.
    pub fn letter(self) -> char {
        (b'A' + self as u8) as char
    }
}

/// Random roughness: `G_d(n) = G_d(n0)·(n/n0)^−w`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Roughness {
    /// An ISO 8608 class; or give `gd_n0_m3`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub class: Option<IsoClass>,
    /// `G_d(n0)`, m³, explicitly; or give `class`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gd_n0_m3: Option<f64>,
    /// Waviness `w` of the PSD slope (ISO 8608: 2).
    #[serde(default = "default_waviness")]
    pub waviness: f64,
}

fn default_waviness() -> f64 {
    2.0
}

impl Roughness {
    /// An ISO class with the standard waviness.
    pub fn iso(class: IsoClass) -> Self {
        Self { class: Some(class), gd_n0_m3: None, waviness: 2.0 }
    }

    /// An explicit level with the standard waviness.
    pub fn level(gd_n0_m3: f64) -> Self {
        Self { class: None, gd_n0_m3: Some(gd_n0_m3), waviness: 2.0 }
    }

    /// `G_d(n0)`, m³, once validated.
    pub fn gd_n0(&self) -> f64 {
        self.gd_n0_m3.or(self.class.map(IsoClass::gd_n0_m3)).unwrap_or(0.0)
    }

    /// The displacement PSD `G_d(n)`, m³, at spatial frequency `n` (cycles/m).
    pub fn psd(&self, n_cycles_per_m: f64) -> f64 {
        let x = ISO_N0_CYCLES_PER_M / n_cycles_per_m;
        // ISO 8608's own waviness is 2: skip the general power, which dominates generation.
        let shape = if self.waviness == 2.0 { x * x } else { x.powf(self.waviness) };
        self.gd_n0() * shape
    }

    fn validate(&self, field: &str) -> Result<(), SimError> {
        match (self.class, self.gd_n0_m3) {
            (Some(_), Some(_)) | (None, None) => {
                return Err(SimError::field(field, "exactly one of `class` and `gd_n0_m3`"));
            }
            (None, Some(g)) if !(g.is_finite() && (0.0..=1.0).contains(&g)) => {
                return Err(SimError::range(format!("{field}.gd_n0_m3"), g, "[0, 1] m³"));
            }
            _ => {}
        }
        if !(self.waviness.is_finite() && (0.5..=4.0).contains(&self.waviness)) {
            return Err(SimError::range(format!("{field}.waviness"), self.waviness, "[0.5, 4]"));
        }
        Ok(())
    }
}

/// A discrete feature of a surface.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
pub enum Feature {
    /// Grooves across the path at a fixed spacing (tile or slab joints), on both wheels.
    Joints {
        /// Distance between joints, m.
        spacing_m: f64,
        /// Width of a joint, m.
        width_m: f64,
        /// Depth of a joint, m.
        depth_m: f64,
    },
    /// Random half-cosine bumps (stones, roots), independently on each wheel: a Poisson process
    /// along the path, exponentially distributed heights, uniformly distributed lengths.
    Bumps {
        /// Mean number of bumps per metre per wheel.
        rate_per_m: f64,
        /// Mean height, m.
        mean_height_m: f64,
        /// Shortest bump, m.
        min_length_m: f64,
        /// Longest bump, m.
        max_length_m: f64,
    },
}

impl Feature {
    fn validate(&self, field: &str) -> Result<(), SimError> {
        let positive = |name: &str, v: f64, max: f64| {
            if v.is_finite() && v > 0.0 && v <= max {
                Ok(())
            } else {
                Err(SimError::range(format!("{field}.{name}"), v, format!("(0, {max}]")))
            }
        };
        match *self {
            Feature::Joints { spacing_m, width_m, depth_m } => {
                positive("spacing_m", spacing_m, 100.0)?;
                positive("width_m", width_m, spacing_m)?;
                positive("depth_m", depth_m, 0.5)
            }
            Feature::Bumps { rate_per_m, mean_height_m, min_length_m, max_length_m } => {
                positive("rate_per_m", rate_per_m, 100.0)?;
                positive("mean_height_m", mean_height_m, 0.5)?;
                positive("min_length_m", min_length_m, 10.0)?;
                positive("max_length_m", max_length_m, 10.0)?;
                if max_length_m < min_length_m {
                    return Err(SimError::range(
                        format!("{field}.max_length_m"),
                        max_length_m,
                        format!("at least min_length_m = {min_length_m}"),
                    ));
                }
                Ok(())
            }
        }
    }
}

/// A surface: random roughness plus features.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Surface {
    /// Name shown in outputs.
    pub name: String,
    /// Random roughness.
    pub roughness: Roughness,
    /// Discrete features.
    #[serde(default)]
    pub features: Vec<Feature>,
    /// Amplitude of the hub's motion at the lug frequency on this surface, m, for a vehicle
    /// with a lugged tread ([`crate::tread`]): high on hard ground, 0 where the ground fills
    /// the tread. Vehicles without a tread ignore it.
    #[serde(default)]
    pub lug_relief_m: f64,
}

impl Surface {
    /// Checks every field; `field` names the surface in messages.
    pub fn validate(&self, field: &str) -> Result<(), SimError> {
        self.roughness.validate(&format!("{field}.roughness"))?;
        if !(self.lug_relief_m.is_finite() && (0.0..=0.05).contains(&self.lug_relief_m)) {
            return Err(SimError::range(format!("{field}.lug_relief_m"), self.lug_relief_m, "[0, 0.05] m"));
        }
        for (i, f) in self.features.iter().enumerate() {
            f.validate(&format!("{field}.features[{i}]"))?;
        }
        Ok(())
    }
}

pub(crate) fn validate_segments(segments: &[(f64, Surface)]) -> Result<(), SimError> {
    let Some((first, _)) = segments.first() else {
        return Err(SimError::field("terrain", "at least one surface"));
    };
    if *first != 0.0 {
        return Err(SimError::range("terrain[0].from_m", first, "0 (the first surface starts at the start)"));
    }
    for (i, pair) in segments.windows(2).enumerate() {
        let [(from_m, _), (next_m, _)] = pair else { continue };
        if !(next_m.is_finite() && next_m > from_m) {
            return Err(SimError::range(
                format!("terrain[{}].from_m", i + 1),
                *next_m,
                format!("a finite distance after terrain[{i}].from_m = {from_m}"),
            ));
        }
    }
    for (i, (_, surface)) in segments.iter().enumerate() {
        surface.validate(&format!("terrain[{i}]"))?;
    }
    Ok(())
}
