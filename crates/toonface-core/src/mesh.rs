//! Tessellation: a posed [`Scene`] to triangles the GPU can draw, in the
//! paper's order, each run tagged with how it uses the stencil buffer.
//!
//! Filled polygons go through `lyon_tessellation` (nonzero fill, so concave
//! and self-intersecting polygons fill as designers expect, and collapsed
//! ones simply yield no triangles). Smooth edges come from a thin alpha
//! fringe along each outline (the NanoVG technique): a strip one pixel wide
//! straddling the edge, opaque on the inside and transparent on the outside.
//! On a CPU driver that costs a few hundred extra triangles instead of the
//! 6× that 4× MSAA costs. With MSAA the fringes are left out.
//!
//! Pure: no GPU, window or I/O. Buffers are reused between frames.

use glam::Vec2;
use lyon_tessellation::geom::point;
use lyon_tessellation::path::Path;
use lyon_tessellation::{
    BuffersBuilder, FillOptions, FillRule, FillTessellator, FillVertex, FillVertexConstructor,
    VertexBuffers,
};

use crate::face::{Clip, Color, PolygonKind};
use crate::geometry::{Scene, ScenePolygon, signed_area, winding};

/// One vertex: a position in image pixels and a straight-alpha color.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[repr(C)]
pub struct Vertex {
    pub pos: [f32; 2],
    pub color: [u8; 4],
}

/// How a run of triangles uses the stencil buffer (section 3.2's order).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Stencil {
    /// Holes: drawn, and marked in the stencil buffer.
    Mark,
    /// Pupils: drawn only where a hole is marked.
    InsideHoles,
    /// The face polygon: drawn everywhere except the marked holes, and
    /// marked as face. Also a shut hole's line.
    OutsideHoles,
    /// Polygons that may leave the holes but not the face (a tongue
    /// sticking out): drawn where a hole or the face is marked.
    InsideFace,
    /// Everything else: the stencil is ignored.
    Ignore,
}

impl Stencil {
    /// Every mode, in the drawing order of section 3.2.
    pub const ALL: [Stencil; 5] = [
        Stencil::Mark,
        Stencil::InsideHoles,
        Stencil::OutsideHoles,
        Stencil::InsideFace,
        Stencil::Ignore,
    ];

    /// The mode's place in [`Stencil::ALL`].
    pub fn index(self) -> usize {
        self as usize
    }

    /// The stencil mode that draws polygon `p`.
    pub fn of(p: &ScenePolygon) -> Stencil {
        match (p.kind, p.clip) {
            (PolygonKind::Hole, _) => Stencil::Mark,
            (PolygonKind::Pupil, _) | (_, Clip::Hole) => Stencil::InsideHoles,
            (PolygonKind::Face | PolygonKind::ClosedLine, _) => Stencil::OutsideHoles,
            (_, Clip::Face) => Stencil::InsideFace,
            _ => Stencil::Ignore,
        }
    }
}

/// A run of triangles drawn with one stencil mode.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Draw {
    pub stencil: Stencil,
    /// Whether the run needs blending (fringes, translucent colors); opaque
    /// fills are drawn without, which saves reading the framebuffer.
    pub blend: bool,
    pub first_index: u32,
    pub index_count: u32,
}

/// How edges are smoothed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Edges {
    /// A one-pixel alpha fringe along every outline.
    Fringe,
    /// No fringe (for MSAA, or to see the raw polygons).
    Hard,
}

/// Triangles for one frame.
#[derive(Debug, Default)]
pub struct Mesh {
    pub vertices: Vec<Vertex>,
    pub indices: Vec<u32>,
    pub draws: Vec<Draw>,
    tessellator: Tessellator,
}

#[derive(Default)]
struct Tessellator {
    fill: FillTessellator,
    buffers: VertexBuffers<Vertex, u32>,
}

impl std::fmt::Debug for Tessellator {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("Tessellator")
    }
}

struct WithColor([u8; 4]);

impl FillVertexConstructor<Vertex> for WithColor {
    fn new_vertex(&mut self, v: FillVertex) -> Vertex {
        let p = v.position();
        Vertex {
            pos: [p.x, p.y],
            color: self.0,
        }
    }
}

fn rgba(c: Color) -> [u8; 4] {
    [c.r, c.g, c.b, c.a]
}

impl Mesh {
    /// Rebuilds the mesh for `scene`, reusing this mesh's buffers; a
    /// scene of several faces (a stage) is built face by face, each in the
    /// paper's order with its own hole fringes.
    pub fn build(&mut self, scene: &Scene, edges: Edges) {
        self.vertices.clear();
        self.indices.clear();
        self.draws.clear();
        for range in scene.faces() {
            self.build_face(scene, &scene.polygons[range], edges);
        }
    }

    /// Appends one face's polygons.
    fn build_face(&mut self, scene: &Scene, polygons: &[ScenePolygon], edges: Edges) {
        let face_color = polygons
            .iter()
            .find(|p| p.kind == PolygonKind::Face)
            .map(|p| p.color);
        let mut after_face = None;
        for p in polygons {
            let outline = scene.image(p);
            let stencil = Stencil::of(p);
            let start = self.indices.len();
            self.fill(outline, p.color);
            self.push_draw(stencil, p.color.a < 255, start);
            // A hole's own edge is covered by the face; the face's fringe
            // along the hole smooths it instead (below).
            if edges == Edges::Fringe && p.kind != PolygonKind::Hole {
                let start = self.indices.len();
                self.fringe(outline, p.color);
                self.push_draw(stencil, true, start);
            }
            if p.kind == PolygonKind::Face {
                after_face = Some(self.draws.len());
            }
        }
        // The holes' edges are where the stencil cuts the face: hard. A
        // fringe of face color along each hole, drawn over both, smooths them.
        // Where a hole's edge lies on an earlier hole (a cheek under an eye)
        // the fringe takes that hole's colour; where a later hole covers it,
        // there is no fringe.
        if let (Edges::Fringe, Some(color)) = (edges, face_color) {
            let start = self.indices.len();
            let holes: Vec<(&[Vec2], Color)> = polygons
                .iter()
                .filter(|p| p.kind == PolygonKind::Hole)
                .map(|p| (scene.image(p), p.color))
                .collect();
            for (k, (outline, _)) in holes.iter().enumerate() {
                if holes.len() == 1 {
                    self.fringe(outline, color);
                    continue;
                }
                let under = |mid: Vec2| -> Option<Color> {
                    let covering = |j: usize| j != k && winding(holes[j].0, mid) != 0;
                    if (k + 1..holes.len()).any(covering) {
                        return None;
                    }
                    Some(
                        (0..k)
                            .rev()
                            .find(|&j| covering(j))
                            .map_or(color, |j| holes[j].1),
                    )
                };
                self.fringe_edges(outline, under);
            }
            // Just after the face, before anything drawn over it (a shut
            // mouth's line too, which this would streak).
            let at = after_face.unwrap_or(self.draws.len());
            let count = self.indices.len() - start;
            if count > 0 {
                self.draws.insert(
                    at,
                    Draw {
                        stencil: Stencil::Ignore,
                        blend: true,
                        first_index: start as u32,
                        index_count: count as u32,
                    },
                );
            }
        }
    }

    fn push_draw(&mut self, stencil: Stencil, blend: bool, start: usize) {
        let count = self.indices.len() - start;
        if count == 0 {
            return;
        }
        // Consecutive runs with the same mode that are also contiguous in
        // the index buffer merge into one draw.
        if let Some(last) = self.draws.last_mut()
            && last.stencil == stencil
            && last.blend == blend
            && (last.first_index + last.index_count) as usize == start
        {
            last.index_count += count as u32;
            return;
        }
        self.draws.push(Draw {
            stencil,
            blend,
            first_index: start as u32,
            index_count: count as u32,
        });
    }

    /// Tessellates one polygon's interior.
    fn fill(&mut self, outline: &[Vec2], color: Color) {
        if outline.len() < 3 {
            return;
        }
        let mut builder = Path::builder();
        builder.begin(point(outline[0].x, outline[0].y));
        for v in &outline[1..] {
            builder.line_to(point(v.x, v.y));
        }
        builder.end(true);
        let path = builder.build();
        let t = &mut self.tessellator;
        t.buffers.vertices.clear();
        t.buffers.indices.clear();
        let options = FillOptions::tolerance(0.1).with_fill_rule(FillRule::NonZero);
        let result = t.fill.tessellate_path(
            &path,
            &options,
            &mut BuffersBuilder::new(&mut t.buffers, WithColor(rgba(color))),
        );
        if result.is_err() {
            // lyon gives up only on numerically hopeless input (it never
            // panics); such a polygon is skipped for this frame.
            log::debug!(
                "tessellation failed for a polygon of {} vertices",
                outline.len()
            );
            return;
        }
        let base = self.vertices.len() as u32;
        self.vertices.extend_from_slice(&t.buffers.vertices);
        self.indices
            .extend(t.buffers.indices.iter().map(|i| base + i));
    }

    /// A one-pixel strip straddling the outline: full alpha half a pixel
    /// inside, none half a pixel outside.
    fn fringe(&mut self, outline: &[Vec2], color: Color) {
        let n = outline.len();
        let Some((coverage, side)) = fringe_shape(outline) else {
            return;
        };
        let inner_alpha = (color.a as f32 * coverage).round() as u8;
        // Over a translucent fill the strip's inner half would blend twice
        // (a darker ring); there it starts at the edge and goes out a pixel.
        let inward = if color.a < 255 { 0.0 } else { 1.0 };
        let base = self.vertices.len() as u32;
        let mut emitted = 0u32;
        for i in 0..n {
            let here = outline[i];
            let offset = fringe_offset(outline, i, side);
            let [r, g, b, _] = rgba(color);
            self.vertices.push(Vertex {
                pos: (here - offset * inward).to_array(),
                color: [r, g, b, inner_alpha],
            });
            self.vertices.push(Vertex {
                pos: (here + offset * (2.0 - inward)).to_array(),
                color: [r, g, b, 0],
            });
            emitted += 1;
        }
        for i in 0..emitted {
            let j = (i + 1) % emitted;
            let (a_in, a_out) = (base + 2 * i, base + 2 * i + 1);
            let (b_in, b_out) = (base + 2 * j, base + 2 * j + 1);
            self.indices
                .extend_from_slice(&[a_in, a_out, b_out, a_in, b_out, b_in]);
        }
    }

    /// Like [`Mesh::fringe`] (the strip's geometry is the same), with each
    /// edge's colour chosen by `color_at` from its midpoint, or the edge left
    /// out. The alpha is scaled by the polygon's own coverage.
    fn fringe_edges(&mut self, outline: &[Vec2], mut color_at: impl FnMut(Vec2) -> Option<Color>) {
        let n = outline.len();
        let Some((coverage, side)) = fringe_shape(outline) else {
            return;
        };
        let offset = |i: usize| fringe_offset(outline, i, side);
        for i in 0..n {
            let j = (i + 1) % n;
            let (a, b) = (outline[i], outline[j]);
            let Some(c) = color_at((a + b) * 0.5) else {
                continue;
            };
            let inner_alpha = (c.a as f32 * coverage).round() as u8;
            let [r, g, bl, _] = rgba(c);
            let base = self.vertices.len() as u32;
            let (oa, ob) = (offset(i), offset(j));
            for (p, o) in [(a, oa), (b, ob)] {
                self.vertices.push(Vertex {
                    pos: (p - o).to_array(),
                    color: [r, g, bl, inner_alpha],
                });
                self.vertices.push(Vertex {
                    pos: (p + o).to_array(),
                    color: [r, g, bl, 0],
                });
            }
            let (a_in, a_out, b_in, b_out) = (base, base + 1, base + 2, base + 3);
            self.indices
                .extend_from_slice(&[a_in, a_out, b_out, a_in, b_out, b_in]);
        }
    }

    /// Number of triangles.
    pub fn triangles(&self) -> usize {
        self.indices.len() / 3
    }
}

/// Signed area (positive when clockwise on screen, y down) and perimeter.
fn area_perimeter(outline: &[Vec2]) -> (f32, f32) {
    let n = outline.len();
    let perimeter = (0..n)
        .map(|i| outline[i].distance(outline[(i + 1) % n]))
        .sum();
    (signed_area(outline), perimeter)
}

/// How much a fringe along `outline` shows, and which side is out; `None`
/// when it would show nothing. A polygon thinner than a pixel covers less
/// than its fringe would suggest: the fringe is scaled by its mean width
/// (2·area/perimeter), so a collapsed polygon (a closed eye) leaves no
/// trace. Outward is to the left of each edge for clockwise-on-screen
/// polygons, the right for the other orientation.
fn fringe_shape(outline: &[Vec2]) -> Option<(f32, f32)> {
    if outline.len() < 3 {
        return None;
    }
    let (area, perimeter) = area_perimeter(outline);
    if perimeter <= 0.0 {
        return None;
    }
    let coverage = (2.0 * area.abs() / perimeter).min(1.0);
    let side = if area >= 0.0 { 1.0 } else { -1.0 };
    (coverage >= 1.0 / 255.0).then_some((coverage, side))
}

/// Half a pixel outward from vertex `i` along its miter, longer at corners
/// so the strip stays one pixel wide (within a miter limit).
fn fringe_offset(outline: &[Vec2], i: usize, side: f32) -> Vec2 {
    let n = outline.len();
    let (prev, here, next) = (outline[(i + n - 1) % n], outline[i], outline[(i + 1) % n]);
    let n0 = edge_normal(prev, here, side);
    let n1 = edge_normal(here, next, side);
    let miter = (n0 + n1).normalize_or(n1);
    let scale = 1.0 / miter.dot(n1).max(miter.dot(n0)).max(0.25);
    miter * (0.5 * scale)
}

/// The unit normal of edge a→b on the outward side; zero for a zero edge.
fn edge_normal(a: Vec2, b: Vec2, side: f32) -> Vec2 {
    let d = (b - a).normalize_or_zero();
    // With y down, (d.y, −d.x) points outward for positive (clockwise) area.
    Vec2::new(d.y, -d.x) * side
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::face::Face;
    use crate::geometry::View;
    use crate::geometry::square;

    #[test]
    fn fringe_points_outward_for_either_orientation() {
        for outline in [
            square(10.0, 10.0, 20.0),
            square(10.0, 10.0, 20.0).into_iter().rev().collect(),
        ] {
            let mut m = Mesh::default();
            m.fringe(&outline, Color::rgb(255, 0, 0));
            for pair in m.vertices.chunks(2) {
                let (inner, outer) = (Vec2::from(pair[0].pos), Vec2::from(pair[1].pos));
                let centre = Vec2::new(20.0, 20.0);
                assert!(
                    outer.distance(centre) > inner.distance(centre),
                    "{inner} {outer}"
                );
                assert_eq!(pair[0].color[3], 255);
                assert_eq!(pair[1].color[3], 0);
            }
        }
    }

    #[test]
    fn a_hole_over_an_earlier_hole_is_smoothed_in_that_holes_colour() {
        use crate::face::{Follow, Hole, Polygon};
        let mut d = Face::default_face().design().clone();
        let cheek = Color::rgb(255, 110, 140);
        // Under the right eye's lower part (the eye spans y 46 to 106).
        d.holes.insert(
            0,
            Hole {
                polygon: Polygon {
                    name: "cheek".into(),
                    color: cheek,
                    vertices: (0..64)
                        .map(|k| {
                            let a = std::f32::consts::TAU * k as f32 / 64.0;
                            Vec2::new(-110.0, 35.0) + 25.0 * Vec2::new(a.cos(), a.sin())
                        })
                        .collect(),
                    sway: None,
                    curve: None,
                },
                feature: None,
                follow: Follow::Opening,
            },
        );
        let face = Face::new(d);
        let scene = face.pose(&face.rest(), View::default());
        let mut m = Mesh::default();
        m.build(&scene, Edges::Fringe);
        let eye = scene
            .polygons
            .iter()
            .find(|p| p.kind == PolygonKind::Hole && p.index == 1)
            .expect("the right eye");
        let eye_px: Vec<Vec2> = scene.image(eye).to_vec();
        let cheek_px: Vec<Vec2> = scene
            .image(
                scene
                    .polygons
                    .iter()
                    .find(|p| p.kind == PolygonKind::Hole)
                    .unwrap(),
            )
            .to_vec();
        let skin = face.design().face.color;
        let is = |v: &Vertex, c: Color| v.color[..3] == [c.r, c.g, c.b] && v.color[3] > 0;
        // The eye's edge where it lies on the cheek: cheek-coloured fringe.
        let on_cheek = m
            .vertices
            .iter()
            .filter(|v| is(v, cheek) && winding(&cheek_px, Vec2::from(v.pos)) != 0)
            .count();
        assert!(on_cheek >= 4, "{on_cheek} cheek-coloured fringe vertices");
        // The cheek's edge inside the eye is covered by it: no skin fringe
        // over the cheek in the eye, but for the one edge (two triangles)
        // at each of the two places the outlines cross, which takes the
        // colour of its midpoint's side.
        let skin_inside = m.indices.chunks(3).filter(|t| {
            let vs = [t[0], t[1], t[2]].map(|i| m.vertices[i as usize]);
            let centroid = vs.iter().map(|v| Vec2::from(v.pos)).sum::<Vec2>() / 3.0;
            vs.iter().all(|v| v.color[..3] == [skin.r, skin.g, skin.b])
                && winding(&eye_px, centroid) != 0
                && winding(&cheek_px, centroid) != 0
        });
        let n = skin_inside.count();
        assert!(
            n <= 4,
            "{n} face-coloured fringe triangles over the cheek in the eye"
        );
    }

    #[test]
    fn collapsed_polygons_draw_nothing() {
        let mut m = Mesh::default();
        let line = vec![
            Vec2::new(0.0, 0.0),
            Vec2::new(10.0, 0.0),
            Vec2::new(20.0, 0.0),
        ];
        m.fill(&line, Color::rgb(0, 0, 0));
        m.fringe(&line, Color::rgb(0, 0, 0));
        assert_eq!(m.triangles(), 0);
        let point = vec![Vec2::new(5.0, 5.0); 4];
        m.fill(&point, Color::rgb(0, 0, 0));
        m.fringe(&point, Color::rgb(0, 0, 0));
        assert_eq!(m.triangles(), 0);
    }

    #[test]
    fn self_intersecting_and_degenerate_polygons_do_not_panic() {
        let mut m = Mesh::default();
        let bowtie = vec![
            Vec2::new(0.0, 0.0),
            Vec2::new(10.0, 10.0),
            Vec2::new(10.0, 0.0),
            Vec2::new(0.0, 10.0),
        ];
        m.fill(&bowtie, Color::rgb(0, 0, 0));
        assert!(m.triangles() >= 2);
        let spiky: Vec<Vec2> = (0..50)
            .map(|i| Vec2::new((i * 37 % 11) as f32, (i * 53 % 7) as f32 * 1e-7))
            .collect();
        m.fill(&spiky, Color::rgb(0, 0, 0));
        m.fringe(&spiky, Color::rgb(0, 0, 0));
    }

    #[test]
    fn draws_follow_the_papers_order() {
        let face = Face::default_face();
        let scene = face.pose(&face.rest(), View::default());
        let mut m = Mesh::default();
        m.build(&scene, Edges::Fringe);
        let mut modes: Vec<Stencil> = m.draws.iter().map(|d| d.stencil).collect();
        modes.dedup();
        assert_eq!(
            &modes[..3],
            &[Stencil::Mark, Stencil::InsideHoles, Stencil::OutsideHoles]
        );
        assert!(modes[3..].iter().all(|s| *s == Stencil::Ignore));
        // Opaque fills go without blending, fringes with.
        assert!(m.draws.iter().any(|d| !d.blend) && m.draws.iter().any(|d| d.blend));
        // Every index is in range and every draw covers whole triangles.
        assert!(m.indices.iter().all(|i| (*i as usize) < m.vertices.len()));
        assert!(m.draws.iter().all(|d| d.index_count % 3 == 0));
        let covered: u32 = m.draws.iter().map(|d| d.index_count).sum();
        assert_eq!(covered as usize, m.indices.len());
    }
}
