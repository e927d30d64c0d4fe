//! A posed scene as one text message for the viewer page: every polygon
//! in drawing order with its stencil mode, colour and outline in image
//! pixels (to a tenth), each face of a stage on its own.

use std::fmt::Write;

use crate::face::Color;
use crate::geometry::Scene;
use crate::mesh::Stencil;

/// What starts a scene message (the protocol's lines never do).
pub const PREFIX: &str = "SCENE ";

/// The stencil mode's letter, as the page reads it: M (a hole: drawn and
/// marked), I (only inside the holes), O (outside the holes, marks the
/// face), F (inside the face or holes), N (anywhere).
fn mode(s: Stencil) -> char {
    match s {
        Stencil::Mark => 'M',
        Stencil::InsideHoles => 'I',
        Stencil::OutsideHoles => 'O',
        Stencil::InsideFace => 'F',
        Stencil::Ignore => 'N',
    }
}

fn hex(c: Color) -> String {
    format!("#{:02x}{:02x}{:02x}{:02x}", c.r, c.g, c.b, c.a)
}

/// `SCENE {"w":..,"h":..,"bg":..,"faces":[[[mode,colour,[x,y,...]],...],...]}`
/// (the web side adds `"t"`, when it was sent).
pub fn message(scene: &Scene, background: Color) -> String {
    let mut out = String::with_capacity(8 * 1024);
    let (w, h) = (scene.projection.width, scene.projection.height);
    let _ = write!(
        out,
        "{PREFIX}{{\"w\":{w},\"h\":{h},\"bg\":\"{}\",\"faces\":[",
        hex(background)
    );
    for (f, range) in scene.faces().into_iter().enumerate() {
        if f > 0 {
            out.push(',');
        }
        out.push('[');
        for (k, p) in scene.polygons[range].iter().enumerate() {
            if k > 0 {
                out.push(',');
            }
            let _ = write!(out, "[\"{}\",\"{}\",[", mode(Stencil::of(p)), hex(p.color));
            for (i, v) in scene.image(p).iter().enumerate() {
                if i > 0 {
                    out.push(',');
                }
                let _ = write!(out, "{:.1},{:.1}", v.x, v.y);
            }
            out.push_str("]]");
        }
        out.push(']');
    }
    out.push_str("]}");
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::face::Face;
    use crate::geometry::View;

    #[test]
    fn a_scene_is_json_with_every_polygon_in_order() {
        let face = Face::default_face();
        let view = View {
            width: 400,
            height: 300,
            scale: 1.0,
        };
        let scene = face.pose(&face.rest(), view);
        let m = message(&scene, Color::rgb(1, 2, 3));
        let json: serde_json::Value =
            serde_json::from_str(m.strip_prefix(PREFIX).expect("prefixed")).expect("JSON");
        assert_eq!(json["w"], 400);
        assert_eq!(json["bg"], "#010203ff");
        let polys = json["faces"][0].as_array().expect("one face");
        assert_eq!(polys.len(), scene.polygons.len());
        assert_eq!(polys[0][0], "M", "the holes come first");
        let first = scene.image(&scene.polygons[0])[0];
        assert!((polys[0][2][0].as_f64().unwrap() - first.x as f64).abs() < 0.051);
        assert!(m.len() < 16 * 1024, "{} bytes", m.len());
    }
}
