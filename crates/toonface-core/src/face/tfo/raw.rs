//! The file's raw structure: TOML parsed into structs that keep the byte
//! span of every value, so syntax, type and unknown-field errors come from
//! the `toml` crate with a position.

use std::collections::BTreeMap;
use std::fmt;

use serde::Deserialize;
use serde::de::{self, Deserializer, SeqAccess, Visitor};
use toml::Spanned;

pub(super) type S<T> = Spanned<T>;

/// An action unit's offsets: motor code to offset.
pub(super) type RawOffsets = BTreeMap<S<String>, S<f64>>;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawFile {
    pub(super) format: S<i64>,
    pub(super) name: S<String>,
    pub(super) canvas: S<RawXy>,
    pub(super) camera: Option<S<f64>>,
    pub(super) points: S<BTreeMap<S<String>, S<RawXy>>>,
    pub(super) motors: S<BTreeMap<S<String>, S<RawMotor>>>,
    pub(super) face: S<RawPolygon>,
    #[serde(default)]
    pub(super) hole: Vec<S<RawHole>>,
    pub(super) pupils: S<RawPupils>,
    #[serde(default)]
    pub(super) free: Vec<S<RawFree>>,
    #[serde(default)]
    pub(super) point_attached: Vec<S<RawPointPolygon>>,
    #[serde(default)]
    pub(super) feature_attached: Vec<S<RawFeaturePolygon>>,
    /// Action units whose offsets replace the scheme's (or add to it):
    /// `12 = { Mrv = 50, Mlv = 50 }`.
    pub(super) facs: Option<S<BTreeMap<S<String>, S<RawOffsets>>>>,
    /// Mouth shapes of speech: `D = { Mb = -50 }`.
    pub(super) visemes: Option<S<BTreeMap<S<String>, S<RawOffsets>>>>,
    /// Expressions added or replaced: `smirk = "R12C+R14"`.
    pub(super) expressions: Option<S<BTreeMap<S<String>, S<String>>>>,
    /// How each feature is drawn: `[mouth] lines = "curve"`.
    pub(super) mouth: Option<S<RawStyle>>,
    pub(super) eye_right: Option<S<RawStyle>>,
    pub(super) eye_left: Option<S<RawStyle>>,
    pub(super) brow_right: Option<S<RawStyle>>,
    pub(super) brow_left: Option<S<RawStyle>>,
    pub(super) nose: Option<S<RawStyle>>,
    /// Only in the Editor's `.face` files: its own settings.
    pub(super) editor: Option<S<toml::Table>>,
}

/// A feature's lines and the line its holes show when closed.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawStyle {
    pub(super) lines: Option<S<String>>,
    pub(super) line_color: Option<S<String>>,
    pub(super) line_width: Option<S<f64>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawMotor {
    pub(super) min: S<f64>,
    pub(super) max: S<f64>,
    pub(super) rest: Option<S<f64>>,
}

pub(super) type RawVertices = S<Vec<S<RawXy>>>;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawPolygon {
    #[serde(default)]
    pub(super) name: String,
    pub(super) color: S<String>,
    pub(super) vertices: RawVertices,
}

/// A free polygon: a polygon and, optionally, `layer = "behind"` (drawn
/// before the face polygon) or `"front"` (the default).
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawFree {
    #[serde(default)]
    pub(super) name: String,
    pub(super) color: S<String>,
    pub(super) layer: Option<S<String>>,
    pub(super) sway: Option<S<RawSway>>,
    pub(super) vertices: RawVertices,
}

/// `sway = { stiffness = 150, damping = 0.3, limit = 40 }`, and optionally
/// `anchor = [x, y]`.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawSway {
    pub(super) stiffness: S<f64>,
    pub(super) damping: S<f64>,
    pub(super) limit: S<f64>,
    pub(super) anchor: Option<S<RawXy>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawHole {
    #[serde(default)]
    pub(super) name: String,
    pub(super) color: S<String>,
    pub(super) feature: Option<S<String>>,
    pub(super) follow: Option<S<String>>,
    pub(super) vertices: RawVertices,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawPupils {
    pub(super) right: S<RawPupil>,
    pub(super) left: S<RawPupil>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawPupil {
    #[serde(default)]
    pub(super) name: String,
    pub(super) color: S<String>,
    pub(super) eyeball: S<f64>,
    pub(super) radius: Option<S<f64>>,
    pub(super) vertices: Option<RawVertices>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawPointPolygon {
    #[serde(default)]
    pub(super) name: String,
    pub(super) color: S<String>,
    pub(super) motor: S<String>,
    pub(super) clip: Option<S<String>>,
    pub(super) sway: Option<S<RawSway>>,
    pub(super) min: RawVertices,
    pub(super) max: RawVertices,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawFeaturePolygon {
    #[serde(default)]
    pub(super) name: String,
    pub(super) color: S<String>,
    pub(super) feature: S<String>,
    pub(super) follow: Option<S<String>>,
    pub(super) clip: Option<S<String>>,
    pub(super) layer: Option<S<String>>,
    pub(super) sway: Option<S<RawSway>>,
    pub(super) vertices: RawVertices,
}

/// `[x, y]`: exactly two numbers.
pub(super) struct RawXy(pub(super) f64, pub(super) f64);

impl<'de> Deserialize<'de> for RawXy {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<RawXy, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = RawXy;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a pair of numbers [x, y]")
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<RawXy, A::Error> {
                let msg = "expected a pair of numbers [x, y]";
                let x = seq
                    .next_element::<f64>()?
                    .ok_or_else(|| de::Error::custom(msg))?;
                let y = seq
                    .next_element::<f64>()?
                    .ok_or_else(|| de::Error::custom(msg))?;
                if seq.next_element::<de::IgnoredAny>()?.is_some() {
                    return Err(de::Error::custom(
                        "expected a pair of numbers [x, y], found more than two",
                    ));
                }
                Ok(RawXy(x, y))
            }
        }
        d.deserialize_seq(V)
    }
}
