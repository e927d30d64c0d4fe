//! The Editor's document: the face design, plus what only the Editor keeps
//! (a sketch to trace, the last colour used, mirror links). Plain
//! data: `Clone + PartialEq`, so the history keeps snapshots of it.

use glam::Vec2;

use crate::face::{Color, Design, Motor, Polygon, tfo};
use crate::geometry::signed_area;

/// A reference image over the face (or under it), for tracing (never
/// exported).
#[derive(Debug, Clone, PartialEq)]
pub struct Sketch {
    /// The image file, as the designer named it.
    pub path: String,
    /// Its centre, in face units.
    pub offset: Vec2,
    /// Face units per image pixel.
    pub scale: f32,
    /// 0 (invisible) to 1.
    pub opacity: f32,
    /// Drawn under the face (else over it, at its opacity, for tracing).
    pub under: bool,
}

/// Everything the Editor saves in a `.face` file.
#[derive(Debug, Clone, PartialEq)]
pub struct Doc {
    pub design: Design,
    pub sketch: Option<Sketch>,
    pub last_color: Option<Color>,
    /// What is done to one pupil is done to the other.
    pub mirror_pupils: bool,
    /// Symmetric editing: a control point moved, or a motor's range set,
    /// on one side is moved or set, mirrored, on the other.
    pub symmetric: bool,
    /// Pairs of polygons (by name) linked as mirror images across the
    /// face's vertical axis: what is done to the first is done, mirrored,
    /// to the second, and the other way round.
    pub mirrors: Vec<(String, String)>,
    /// The drawing the design was last imported from, and what the import
    /// recognized (shown for correction; not saved).
    pub import: Option<Imported>,
}

/// An SVG import, as the Editor shows it.
#[derive(Debug, Clone, PartialEq)]
pub struct Imported {
    pub path: String,
    pub report: crate::import::Report,
}

impl Doc {
    pub fn new(design: Design) -> Doc {
        Doc {
            design,
            sketch: None,
            last_color: None,
            mirror_pupils: true,
            symmetric: false,
            mirrors: Vec::new(),
            import: None,
        }
    }

    /// The embedded default face, as the paper's Editor starts.
    pub fn default_face() -> Doc {
        Doc::new(crate::face::Face::default_face().design().clone())
    }

    /// The polygon mirrored with `name`, if any.
    pub fn mirror_of(&self, name: &str) -> Option<&str> {
        self.mirrors.iter().find_map(|(a, b)| match () {
            _ if a == name => Some(b.as_str()),
            _ if b == name => Some(a.as_str()),
            _ => None,
        })
    }

    /// Whether the design is one the Animator accepts and the Editor's own
    /// rules allow; the reason when not.
    pub fn validate(&self) -> Result<(), String> {
        let d = &self.design;
        if d.behind > d.free.len() {
            return Err(format!(
                "{} free polygons are said to be behind the face, but there are {}",
                d.behind,
                d.free.len()
            ));
        }
        for (what, vs) in outlines(d) {
            if vs.len() < 3 {
                return Err(format!("{what} needs at least 3 points, not {}", vs.len()));
            }
        }
        for h in &d.holes {
            if let Some(v) = h
                .polygon
                .vertices
                .iter()
                .find(|v| !contains(&d.face.vertices, **v))
            {
                return Err(format!(
                    "hole {} has a point at ({}, {}) outside the face polygon",
                    described(&h.polygon),
                    v.x,
                    v.y
                ));
            }
        }
        for m in d.motor_list() {
            let l = d.limits(m);
            if l.min >= l.max || l.min.is_nan() || l.max.is_nan() {
                return Err(match m.unit() {
                    crate::face::Unit::Percent => format!(
                        "{m}'s range would be empty: its 0 % end would be at or past its 100 % end"
                    ),
                    crate::face::Unit::Degrees => {
                        format!("{m}'s range {:.1}° to {:.1}° is empty", l.min, l.max)
                    }
                });
            }
        }
        for (upper, lower) in [(Motor::Eru, Motor::Erl), (Motor::Elu, Motor::Ell)] {
            let (u, l) = (d.limits(upper), d.limits(lower));
            // Where the other lid's ends are, in this lid's percent.
            let pct = |m: crate::face::MotorLimits, at: f32| (at - m.min) / (m.max - m.min) * 100.0;
            if u.min < l.min {
                return Err(format!(
                    "the lids could pass each other: {upper} at 0 % would be below {lower} at 0 % \
                     ({:.0} % of {lower}'s range)",
                    pct(l, u.min)
                ));
            }
            if l.max > u.max {
                return Err(format!(
                    "the lids could pass each other: {lower} at 100 % would be above {upper} at \
                     100 % ({:.0} % of {upper}'s range)",
                    pct(u, l.max)
                ));
            }
        }
        // Last, everything the Animator checks when it loads the export.
        tfo::parse_design(&tfo::save(d), "the face")
            .map(|_| ())
            .map_err(|e| match e {
                tfo::TfoError::Invalid { diagnostics, .. } => diagnostics
                    .into_iter()
                    .map(|d| d.message)
                    .collect::<Vec<_>>()
                    .join("; "),
                other => other.to_string(),
            })
    }
}

/// A polygon as messages name it.
pub fn described(p: &Polygon) -> String {
    if p.name.is_empty() {
        "(unnamed)".into()
    } else {
        format!("{:?}", p.name)
    }
}

/// Every outline of the design, with what it is.
fn outlines(d: &Design) -> Vec<(String, &[Vec2])> {
    let mut out: Vec<(String, &[Vec2])> = vec![("the face polygon".into(), &d.face.vertices)];
    out.extend(d.holes.iter().map(|h| {
        (
            format!("hole {}", described(&h.polygon)),
            &h.polygon.vertices[..],
        )
    }));
    out.extend(
        d.free
            .iter()
            .map(|p| (format!("free polygon {}", described(p)), &p.vertices[..])),
    );
    for p in &d.point_attached {
        out.push((format!("point-attached polygon {:?}", p.name), &p.min));
        out.push((format!("point-attached polygon {:?}", p.name), &p.max));
    }
    out.extend(d.feature_attached.iter().map(|p| {
        (
            format!("feature-attached polygon {}", described(&p.polygon)),
            &p.polygon.vertices[..],
        )
    }));
    for (p, side) in d.pupils.iter().zip(["right", "left"]) {
        if let crate::face::PupilShape::Polygon(vs) = &p.shape {
            out.push((format!("the {side} pupil"), vs));
        }
    }
    out
}

/// Whether `p` is inside `outline` or on it (nonzero winding, as drawn).
pub fn contains(outline: &[Vec2], p: Vec2) -> bool {
    let n = outline.len();
    let mut winding = 0;
    for i in 0..n {
        let (a, b) = (outline[i], outline[(i + 1) % n]);
        // On an edge counts as inside (a repeated vertex is no edge: a
        // collapsed polygon contains no point).
        let ab = b - a;
        let ap = p - a;
        if ab.length_squared() > 0.0
            && ab.perp_dot(ap).abs() <= 1e-4 * ab.length().max(1.0)
            && ap.dot(ab) >= 0.0
            && ap.dot(ab) <= ab.length_squared()
        {
            return true;
        }
        if a.y <= p.y {
            if b.y > p.y && ab.perp_dot(ap) > 0.0 {
                winding += 1;
            }
        } else if b.y <= p.y && ab.perp_dot(ap) < 0.0 {
            winding -= 1;
        }
    }
    winding != 0
}

/// The mirror image of an outline across the face's vertical axis (x = 0).
pub fn mirrored(vs: &[Vec2]) -> Vec<Vec2> {
    vs.iter().map(|v| Vec2::new(-v.x, v.y)).collect()
}

/// The area of an outline, for choosing what a click hits (smaller first).
pub fn area(vs: &[Vec2]) -> f32 {
    signed_area(vs).abs()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_default_face_is_valid_and_its_holes_are_inside() {
        let doc = Doc::default_face();
        assert_eq!(doc.validate(), Ok(()));
    }

    #[test]
    fn containment_counts_edges_as_inside() {
        let sq = [
            Vec2::new(0.0, 0.0),
            Vec2::new(2.0, 0.0),
            Vec2::new(2.0, 2.0),
            Vec2::new(0.0, 2.0),
        ];
        assert!(contains(&sq, Vec2::new(1.0, 1.0)));
        assert!(contains(&sq, Vec2::new(2.0, 1.0)));
        assert!(!contains(&sq, Vec2::new(3.0, 1.0)));
        let rev: Vec<Vec2> = sq.iter().rev().copied().collect();
        assert!(contains(&rev, Vec2::new(0.5, 1.5)));
        // A repeated vertex is no edge, and a collapsed polygon (a shut
        // mouth's line while open) holds no point at all.
        let repeated = [sq[0], sq[1], sq[1], sq[2], sq[3]];
        assert!(!contains(&repeated, Vec2::new(3.0, 1.0)));
        assert!(!contains(&[Vec2::new(5.0, 5.0); 6], Vec2::new(1.0, 1.0)));
    }
}
