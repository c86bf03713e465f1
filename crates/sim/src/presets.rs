//! Named surfaces. `iso-a` … `iso-h` are ISO 8608 classes without features.
//!
//! The Husky surfaces (`asphalt`, `flooring`, `ice`, `sandy-loam`, `snow`) were fitted by
//! `lqri terrain fit --vehicle husky` to the BorealTC runs (CC0; LaRocque et al., IROS 2024)
//! and are read from `presets/<name>.toml`, whose header comments give the measured and
//! fitted ratio of every run; `scripts/borealtc_fit.py` refits them. They include lug relief,
//! so they are meant for the `husky` vehicle.
//!
//! The Jackal surfaces (`concrete`, `grass`, `mulch`) were chosen so that, with the paper's
//! `r0 = 0.1`, the paper's behaviour happens, and with levels an engineer would find plausible
//! (between ISO classes B and C, a little rougher than a road at the wavelengths a small robot
//! feels). They were tuned against `lqri experiment paper --seeds 20`, in this order:
//! - at 1 m/s open loop, r on concrete stays above r0 in every window (claims C1, C5), and
//!   grass and mulch are at least 1.25× rougher (C1);
//! - the oracle speeds (concrete ≈ 0.6, grass ≈ 0.54, mulch ≈ 0.45 m/s) sit where r still
//!   grows gently with speed: on steeper parts of the curve the paper's K_i = 4 makes the
//!   regulator oscillate;
//! - features are many and small (joints every 0.6 m, 15 tufts or chips per metre): a few
//!   large ones make r heavy-tailed, and the integral regulator, which balances the mean of r
//!   rather than its median, then drives well below the oracle speed.

use crate::error::SimError;
use crate::terrain::{Feature, IsoClass, Roughness, Surface};

/// Names of every surface preset.
pub const SURFACE_PRESETS: [&str; 16] = [
    "concrete",
    "grass",
    "mulch",
    "asphalt",
    "flooring",
    "ice",
    "sandy-loam",
    "snow",
    "iso-a",
    "iso-b",
    "iso-c",
    "iso-d",
    "iso-e",
    "iso-f",
    "iso-g",
    "iso-h",
];

/// The surfaces made for the Jackal: the paper's three.
pub const JACKAL_SURFACES: [&str; 3] = ["concrete", "grass", "mulch"];
/// The surfaces fitted to BorealTC's Husky runs.
pub const HUSKY_SURFACES: [&str; 5] = ["asphalt", "flooring", "ice", "sandy-loam", "snow"];

/// The fitted Husky surfaces, as TOML.
const FITTED: [(&str, &str); 5] = [
    ("asphalt", include_str!("../presets/asphalt.toml")),
    ("flooring", include_str!("../presets/flooring.toml")),
    ("ice", include_str!("../presets/ice.toml")),
    ("sandy-loam", include_str!("../presets/sandy-loam.toml")),
    ("snow", include_str!("../presets/snow.toml")),
];

/// The surface preset `name`.
pub fn surface(name: &str) -> Result<Surface, SimError> {
    if let Some((_, text)) = FITTED.iter().find(|(n, _)| *n == name) {
        // The files are part of the build and checked by the tests: a parse error is a bug.
        return toml::from_str(text).map_err(|e| SimError::field(format!("preset {name}"), e.to_string()));
    }
    let s = |roughness, features| Surface { name: name.to_owned(), roughness, features, lug_relief_m: 0.0 };
    Ok(match name {
        // Tiled concrete: fine roughness and a shallow joint every 0.6 m.
        "concrete" => s(
            Roughness::level(650e-6),
            vec![Feature::Joints { spacing_m: 0.6, width_m: 0.01, depth_m: 0.003 }],
        ),
        // Grass: rougher ground with dense small tufts.
        "grass" => s(
            Roughness::level(1000e-6),
            vec![Feature::Bumps {
                rate_per_m: 15.0,
                mean_height_m: 0.0025,
                min_length_m: 0.06,
                max_length_m: 0.12,
            }],
        ),
        // Mulch: loose wood chips.
        "mulch" => s(
            Roughness::level(1300e-6),
            vec![Feature::Bumps {
                rate_per_m: 15.0,
                mean_height_m: 0.0035,
                min_length_m: 0.05,
                max_length_m: 0.10,
            }],
        ),
        _ => {
            let class = name.strip_prefix("iso-").and_then(|c| {
                IsoClass::ALL.into_iter().find(|k| c.eq_ignore_ascii_case(&k.letter().to_string()))
            });
            match class {
                Some(c) => s(Roughness::iso(c), vec![]),
                None => {
                    return Err(SimError::UnknownPreset {
                        kind: "terrain",
                        name: name.to_owned(),
                        known: SURFACE_PRESETS.join(", "),
                    });
                }
            }
        }
    })
}
