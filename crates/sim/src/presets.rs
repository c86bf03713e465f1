//! Named surfaces. The Jackal surfaces (`concrete`, `grass`, `mulch`) are chosen so that, with
//! the paper's `r0 = 0.1`, the paper's behaviour happens (see `lqri terrain curve` and the
//! README's calibration note); `iso-a` … `iso-h` are ISO 8608 classes without features.

use crate::error::SimError;
use crate::terrain::{Feature, IsoClass, Roughness, Surface};

/// Names of every surface preset.
pub const SURFACE_PRESETS: [&str; 11] =
    ["concrete", "grass", "mulch", "iso-a", "iso-b", "iso-c", "iso-d", "iso-e", "iso-f", "iso-g", "iso-h"];

/// The surface preset `name`.
pub fn surface(name: &str) -> Result<Surface, SimError> {
    let s = |roughness, features| Surface { name: name.to_owned(), roughness, features };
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
