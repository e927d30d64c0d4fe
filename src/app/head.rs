//! A face on a 3D head: the head's mesh from what the command line names,
//! the camera that sees it, and a frame of it (the face drawn facing
//! front into a texture, on its own skin colour, then the head turned by
//! `Hh` and `Hv`).

use std::path::Path;

use glam::Vec3;

use crate::face::{Face, Motor, MotorState};
use crate::geometry::View;
use crate::head::camera::{Lens, Pose};
use crate::head::gaze::head_rotation;
use crate::head::shape::{HEAD_RADII, Mesh, Shape};
use crate::render::{HeadView, Image, RenderError, RenderOptions, Renderer};

/// The side of the face's texture, pixels: enough for the face at 1080p,
/// where the head's front is about 700 pixels across.
pub const TEXTURE: u32 = 1024;

/// What `--head` names: `ellipsoid`, `cylinder`, or a Wavefront OBJ file.
pub fn mesh(spec: &str) -> Result<Mesh, String> {
    match spec {
        "ellipsoid" => Ok(Shape::Ellipsoid(HEAD_RADII).mesh(96)),
        "cylinder" => Ok(Shape::Cylinder {
            radius: HEAD_RADII.x,
            height: HEAD_RADII.y * 2.0,
        }
        .mesh(96)),
        file if Path::new(file)
            .extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("obj")) =>
        {
            let text = std::fs::read_to_string(file)
                .map_err(|e| format!("--head {file}: cannot read it: {e}"))?;
            Mesh::from_obj(&text, file).map_err(|e| format!("--head {e}"))
        }
        other => Err(format!(
            "--head {other:?}: expected ellipsoid, cylinder or a mesh file (FILE.obj)"
        )),
    }
}

/// The kiosk's camera on a head of `mesh`'s size: straight in front, the
/// head about 85 % of the image's height, a 30° lens; the head turned by
/// `hh` and `hv` (degrees, the motors' sense).
pub fn view(
    mesh: &Mesh,
    (width, height): (u32, u32),
    (hh, hv): (f32, f32),
    options: &RenderOptions,
    shading: bool,
) -> HeadView {
    let (lo, hi) = mesh.bounds();
    // Half the head's largest extent, so a turn or a nod stays in frame.
    let half = (hi - lo).max_element() / 2.0;
    let fov = 30f32;
    let distance = half / 0.85 / (fov.to_radians() / 2.0).tan() + half;
    let centre = (lo + hi) / 2.0;
    HeadView {
        pose: Pose {
            eye: centre + Vec3::Z * distance,
            target: centre,
            up: Vec3::Y,
        },
        lens: Lens::with_fov(width, height, fov),
        turn: head_rotation(hh, hv),
        shading,
        background: options.clear_color(),
    }
}

/// A renderer for the face's texture: `options` on the face's skin.
pub fn texture_renderer(face: &Face, options: &RenderOptions) -> Result<Renderer, RenderError> {
    Renderer::new(&RenderOptions {
        // The face polygon's colour: the head's skin.
        background: face.design().face.color,
        ..options.clone()
    })
}

/// The face's image for the head, drawn by `renderer` (from
/// [`texture_renderer`]): posed facing front (the head turns, not the
/// plane), so the rest of the head is the face's skin.
pub fn face_image(
    renderer: &mut Renderer,
    face: &Face,
    motors: &MotorState,
) -> Result<Image, RenderError> {
    let mut front = *motors;
    front.set(Motor::Hh, 0.0);
    front.set(Motor::Hv, 0.0);
    let view = View {
        width: TEXTURE,
        height: TEXTURE,
        scale: 1.0,
    };
    renderer.render(&face.pose(&front, view))
}
