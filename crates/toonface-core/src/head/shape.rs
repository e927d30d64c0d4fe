//! Head meshes: triangles with a normal and the face's texture coordinate
//! at each vertex.
//!
//! The face is drawn into a square texture, the face's image; where it
//! lands on the head is the texture-coordinate convention: `(0, 0)` is the
//! image's top left, `(1, 1)` its bottom right. A mesh that has no
//! coordinates of its own gets a front projection: the image is laid on
//! the head from straight in front, its square fitted to the head's front
//! ([`Mesh::project_front`]), so the face's outline lands on the face
//! region of an ellipsoid or a head model facing +Z. Points the projection
//! misses (the back of the head) take the image's border in the same
//! direction from its centre: the border holds the background the face is
//! drawn on, and a triangle across the edge of the front stays on it
//! rather than sweeping across the face.

use glam::{Vec2, Vec3};

/// A triangle mesh: three indices per triangle, counter-clockwise seen
/// from outside.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Mesh {
    pub positions: Vec<Vec3>,
    /// Unit normals, one per position.
    pub normals: Vec<Vec3>,
    /// The face image's coordinates, one per position.
    pub uvs: Vec<Vec2>,
    pub indices: Vec<u32>,
}

/// The shapes a head can be.
#[derive(Debug, Clone, PartialEq)]
pub enum Shape {
    /// Radii across, up and front to back (metres).
    Ellipsoid(Vec3),
    /// A vertical cylinder: radius and height (metres), capped.
    Cylinder { radius: f32, height: f32 },
}

/// A head about life size: 9 cm across (each side), 12 cm up, 10 cm deep.
pub const HEAD_RADII: Vec3 = Vec3::new(0.09, 0.12, 0.10);

/// Why a mesh file cannot be a head.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MeshError {
    #[error("{file}: not a Wavefront OBJ mesh: {why}")]
    Obj { file: String, why: String },
    #[error("{file}: {why}")]
    Unusable { file: String, why: String },
}

impl Shape {
    /// The shape as a mesh of about `segments` steps around (at least 8),
    /// with the front projection's coordinates.
    pub fn mesh(&self, segments: u32) -> Mesh {
        let n = segments.max(8);
        let mut mesh = match *self {
            Shape::Ellipsoid(r) => ellipsoid(r, n),
            Shape::Cylinder { radius, height } => cylinder(radius, height, n),
        };
        mesh.project_front();
        mesh
    }
}

/// A UV sphere scaled to `r`: `n` steps around, `n / 2` from pole to pole.
fn ellipsoid(r: Vec3, n: u32) -> Mesh {
    let rings = (n / 2).max(4);
    let mut m = Mesh::default();
    for i in 0..=rings {
        // From the top pole down.
        let theta = std::f32::consts::PI * i as f32 / rings as f32;
        for j in 0..=n {
            let phi = std::f32::consts::TAU * j as f32 / n as f32;
            // phi 0 faces +Z, the front.
            let unit = Vec3::new(
                theta.sin() * phi.sin(),
                theta.cos(),
                theta.sin() * phi.cos(),
            );
            m.positions.push(unit * r);
            // The normal of an ellipsoid: the gradient of its equation.
            m.normals.push((unit / r).normalize_or(Vec3::Y));
        }
    }
    let row = n + 1;
    for i in 0..rings {
        for j in 0..n {
            let (a, b) = (i * row + j, (i + 1) * row + j);
            m.indices.extend([a, b, a + 1, a + 1, b, b + 1]);
        }
    }
    m
}

/// A capped cylinder of `radius` and `height`, centred on the origin.
fn cylinder(radius: f32, height: f32, n: u32) -> Mesh {
    let mut m = Mesh::default();
    let half = height / 2.0;
    for j in 0..=n {
        let phi = std::f32::consts::TAU * j as f32 / n as f32;
        let out = Vec3::new(phi.sin(), 0.0, phi.cos());
        for y in [half, -half] {
            m.positions.push(out * radius + Vec3::Y * y);
            m.normals.push(out);
        }
    }
    for j in 0..n {
        let (a, b) = (2 * j, 2 * j + 2);
        m.indices.extend([a, a + 1, b, b, a + 1, b + 1]);
    }
    // The caps: a centre and a ring each, facing up and down.
    for (y, normal) in [(half, Vec3::Y), (-half, Vec3::NEG_Y)] {
        let centre = m.positions.len() as u32;
        m.positions.push(Vec3::Y * y);
        m.normals.push(normal);
        for j in 0..=n {
            let phi = std::f32::consts::TAU * j as f32 / n as f32;
            m.positions
                .push(Vec3::new(phi.sin(), 0.0, phi.cos()) * radius + Vec3::Y * y);
            m.normals.push(normal);
        }
        for j in 0..n {
            let (a, b) = (centre + 1 + j, centre + 2 + j);
            if normal.y > 0.0 {
                m.indices.extend([centre, a, b]);
            } else {
                m.indices.extend([centre, b, a]);
            }
        }
    }
    m
}

impl Mesh {
    /// A mesh from a Wavefront OBJ file's text (`file` names it in
    /// errors): every object in it, triangulated; its own texture
    /// coordinates (flipped to the image's top-left origin) when every
    /// vertex has one, else the front projection; its normals, else
    /// smooth ones made from the triangles.
    pub fn from_obj(text: &str, file: &str) -> Result<Mesh, MeshError> {
        let options = tobj::LoadOptions {
            single_index: true,
            triangulate: true,
            ..tobj::LoadOptions::default()
        };
        let (models, _) = tobj::load_obj_buf(&mut text.as_bytes(), &options, |_| {
            Err(tobj::LoadError::OpenFileFailed)
        })
        .map_err(|e| MeshError::Obj {
            file: file.to_string(),
            why: e.to_string(),
        })?;
        let mut m = Mesh::default();
        let mut all_uvs = true;
        let mut all_normals = true;
        for model in &models {
            let t = &model.mesh;
            let base = m.positions.len() as u32;
            let count = t.positions.len() / 3;
            m.positions.extend(
                t.positions
                    .chunks_exact(3)
                    .map(|p| Vec3::new(p[0], p[1], p[2])),
            );
            all_uvs &= t.texcoords.len() / 2 == count;
            all_normals &= t.normals.len() / 3 == count;
            m.uvs.extend(
                t.texcoords
                    .chunks_exact(2)
                    .map(|t| Vec2::new(t[0], 1.0 - t[1])),
            );
            m.normals.extend(
                t.normals
                    .chunks_exact(3)
                    .map(|n| Vec3::new(n[0], n[1], n[2]).normalize_or(Vec3::Z)),
            );
            m.indices.extend(t.indices.iter().map(|i| base + i));
        }
        let unusable = |why: &str| MeshError::Unusable {
            file: file.to_string(),
            why: why.to_string(),
        };
        if m.indices.is_empty() {
            return Err(unusable("the mesh has no faces (f lines)"));
        }
        if m.positions.iter().any(|p| !p.is_finite()) {
            return Err(unusable("a vertex is not a finite number"));
        }
        if !all_normals {
            m.smooth_normals();
        }
        if !all_uvs {
            m.project_front();
        }
        Ok(m)
    }

    /// Normals made from the triangles: each vertex's is the sum of its
    /// triangles' (weighted by their area), normalized.
    pub fn smooth_normals(&mut self) {
        let mut sum = vec![Vec3::ZERO; self.positions.len()];
        for t in self.indices.chunks_exact(3) {
            let [a, b, c] = [t[0], t[1], t[2]].map(|i| self.positions[i as usize]);
            let n = (b - a).cross(c - a);
            for &i in t {
                sum[i as usize] += n;
            }
        }
        self.normals = sum.into_iter().map(|n| n.normalize_or(Vec3::Z)).collect();
    }

    /// The front projection: the face image's square laid on the head
    /// from straight in front (+Z), centred on the front's extent and as
    /// large as its smaller side, so a round face lands round. A vertex
    /// that faces away (its normal's z below 0) takes the point of the
    /// image's border in its direction from the centre.
    pub fn project_front(&mut self) {
        // The silhouette's normals are across (z about 0, either side of
        // it by rounding): they are the front's edge.
        let faces_front = |n: &Vec3| n.z >= -1e-4;
        let front = self
            .positions
            .iter()
            .zip(&self.normals)
            .filter(|(_, n)| faces_front(n))
            .map(|(p, _)| *p);
        let (lo, hi) = front.fold((Vec3::MAX, Vec3::MIN), |(lo, hi), p| (lo.min(p), hi.max(p)));
        let centre = ((lo + hi) / 2.0).truncate();
        let side = (hi - lo).truncate().min_element().max(1e-6);
        self.uvs = self
            .positions
            .iter()
            .zip(&self.normals)
            .map(|(p, n)| {
                // The image's y goes down, the head's up.
                let d = (p.truncate() - centre) / side * Vec2::new(1.0, -1.0);
                if !faces_front(n) {
                    let d = if d.length() > 1e-6 { d } else { Vec2::NEG_Y };
                    return Vec2::splat(0.5) + d * (0.5 / d.abs().max_element());
                }
                (Vec2::splat(0.5) + d).clamp(Vec2::ZERO, Vec2::ONE)
            })
            .collect();
    }

    /// The smallest box around the mesh: its lowest and highest corners.
    pub fn bounds(&self) -> (Vec3, Vec3) {
        self.positions
            .iter()
            .fold((Vec3::MAX, Vec3::MIN), |(lo, hi), p| {
                (lo.min(*p), hi.max(*p))
            })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn closed_and_outward(m: &Mesh) {
        assert_eq!(m.positions.len(), m.normals.len());
        assert_eq!(m.positions.len(), m.uvs.len());
        assert!(m.indices.len().is_multiple_of(3));
        assert!(m.indices.iter().all(|&i| (i as usize) < m.positions.len()));
        // Counter-clockwise from outside: each triangle's normal points
        // away from the centre (degenerate ones at the poles aside).
        for t in m.indices.chunks_exact(3) {
            let [a, b, c] = [t[0], t[1], t[2]].map(|i| m.positions[i as usize]);
            let n = (b - a).cross(c - a);
            if n.length() > 1e-9 {
                assert!(
                    n.dot(a + b + c) > 0.0,
                    "a triangle faces inward: {a} {b} {c}"
                );
            }
        }
    }

    #[test]
    fn an_ellipsoid_is_closed_faces_out_and_wears_the_face_in_front() {
        let m = Shape::Ellipsoid(HEAD_RADII).mesh(48);
        closed_and_outward(&m);
        let (lo, hi) = m.bounds();
        assert!((hi - HEAD_RADII).abs().max_element() < 1e-6, "{hi}");
        assert!((lo + HEAD_RADII).abs().max_element() < 1e-6, "{lo}");
        // The tip of the nose (front centre) is the image's centre; the
        // front's widest points are the image's sides.
        let nearest = |p: Vec3| {
            (0..m.positions.len())
                .min_by(|&a, &b| {
                    m.positions[a]
                        .distance(p)
                        .total_cmp(&m.positions[b].distance(p))
                })
                .expect("vertices")
        };
        let front = nearest(Vec3::new(0.0, 0.0, HEAD_RADII.z));
        assert!(
            (m.uvs[front] - Vec2::splat(0.5)).length() < 1e-4,
            "{}",
            m.uvs[front]
        );
        let left = nearest(Vec3::new(HEAD_RADII.x, 0.0, 0.0));
        assert!(
            (m.uvs[left] - Vec2::new(1.0, 0.5)).length() < 1e-3,
            "{}",
            m.uvs[left]
        );
        // Up is up in the image: the image's y goes down.
        let top_front = nearest(Vec3::new(0.0, HEAD_RADII.x * 0.9, HEAD_RADII.z * 0.4));
        assert!(m.uvs[top_front].y < 0.5);
        // The back takes the border (the face's background), in the
        // direction of the point: the back of the left side, the right
        // border.
        let on_border = |uv: Vec2| ((uv - Vec2::splat(0.5)).abs().max_element() - 0.5).abs() < 1e-5;
        let back = nearest(Vec3::new(0.0, 0.0, -HEAD_RADII.z));
        assert!(on_border(m.uvs[back]), "{}", m.uvs[back]);
        let back_left = nearest(Vec3::new(HEAD_RADII.x * 0.7, 0.0, -HEAD_RADII.z * 0.7));
        assert!(
            on_border(m.uvs[back_left]) && m.uvs[back_left].x == 1.0,
            "{}",
            m.uvs[back_left]
        );
        // Normals are unit and outward.
        for (p, n) in m.positions.iter().zip(&m.normals) {
            assert!((n.length() - 1.0).abs() < 1e-4);
            assert!(n.dot(*p) >= -1e-6);
        }
    }

    #[test]
    fn a_cylinder_is_closed_and_faces_out() {
        let m = Shape::Cylinder {
            radius: 0.1,
            height: 0.25,
        }
        .mesh(32);
        closed_and_outward(&m);
        let (lo, hi) = m.bounds();
        assert!((hi.y - 0.125).abs() < 1e-6 && (lo.y + 0.125).abs() < 1e-6);
    }

    const CUBE: &str = "# a unit cube, no normals or coordinates\n\
        v -1 -1 -1\nv 1 -1 -1\nv 1 1 -1\nv -1 1 -1\nv -1 -1 1\nv 1 -1 1\nv 1 1 1\nv -1 1 1\n\
        f 1 4 3 2\nf 5 6 7 8\nf 1 2 6 5\nf 4 8 7 3\nf 1 5 8 4\nf 2 3 7 6\n";

    #[test]
    fn an_obj_file_is_read_triangulated_with_normals_and_the_front_projection() {
        let m = Mesh::from_obj(CUBE, "cube.obj").expect("reads");
        assert_eq!(m.indices.len(), 6 * 2 * 3, "each quad is two triangles");
        closed_and_outward(&m);
        assert_eq!(m.normals.len(), 8);
        // The front face's corners are the image's corners.
        let at = |p: Vec3| m.positions.iter().position(|q| *q == p).expect("vertex");
        assert_eq!(m.uvs[at(Vec3::new(-1.0, 1.0, 1.0))], Vec2::new(0.0, 0.0));
        assert_eq!(m.uvs[at(Vec3::new(1.0, -1.0, 1.0))], Vec2::new(1.0, 1.0));
    }

    #[test]
    fn an_obj_files_own_coordinates_are_kept_top_left_first() {
        let quad =
            "v 0 0 0\nv 1 0 0\nv 1 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nvn 0 0 1\nf 1/1/1 2/2/1 3/3/1\n";
        let m = Mesh::from_obj(quad, "q.obj").expect("reads");
        assert_eq!(
            m.uvs,
            [
                Vec2::new(0.0, 1.0),
                Vec2::new(1.0, 1.0),
                Vec2::new(1.0, 0.0)
            ]
        );
        assert!(m.normals.iter().all(|n| *n == Vec3::Z));
    }

    /// The sample head (faces/heads/head.obj, written by
    /// tools/make_head.py): closed, facing out, life size, its nose in
    /// front, and the face image on its front.
    #[test]
    fn the_sample_head_is_a_head() {
        let text = include_str!("../../../../faces/heads/head.obj");
        let m = Mesh::from_obj(text, "head.obj").expect("reads");
        closed_and_outward(&m);
        let (lo, hi) = m.bounds();
        let size = hi - lo;
        assert!(
            (0.16..0.18).contains(&size.x) && (0.22..0.24).contains(&size.y),
            "{size}"
        );
        // The nose is the frontmost point, near the middle.
        let tip = m
            .positions
            .iter()
            .copied()
            .max_by(|a, b| a.z.total_cmp(&b.z))
            .expect("vertices");
        assert!(tip.x.abs() < 0.005 && tip.y.abs() < 0.03, "{tip}");
        // Its own normals are kept: unit length, outward.
        for (p, n) in m.positions.iter().zip(&m.normals) {
            assert!(
                (n.length() - 1.0).abs() < 1e-3 && n.dot(*p) > 0.0,
                "{p} {n}"
            );
        }
        // The front projection puts the image's centre near the nose.
        let at_tip = m.positions.iter().position(|p| *p == tip).expect("tip");
        assert!(
            (m.uvs[at_tip] - Vec2::splat(0.5)).length() < 0.05,
            "{}",
            m.uvs[at_tip]
        );
    }

    #[test]
    fn a_file_that_is_no_mesh_says_so_with_its_name() {
        for (text, wanted) in [
            (
                "v 0 0 0\nv 1 0 0\n",
                "head.obj: the mesh has no faces (f lines)",
            ),
            ("f 1 2 3\n", "head.obj: not a Wavefront OBJ mesh"),
            (
                "v 0 0 nan\nv 1 0 0\nv 0 1 0\nf 1 2 3\n",
                "head.obj: a vertex is not a finite number",
            ),
        ] {
            let e = Mesh::from_obj(text, "head.obj").expect_err(text);
            assert!(e.to_string().starts_with(wanted), "{text:?}: {e}");
        }
    }
}
