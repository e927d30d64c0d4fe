//! What sees the head: a camera (a kiosk's view of a turning head) or a
//! projector behind or in front of a mask, which is a camera run
//! backwards. Both are a pose and a lens; the lens is a pinhole of focal
//! length and principal point in pixels, with optional radial distortion
//! (Brown's model, `k1`, `k2`), as projector calibration gives them.

use glam::{Mat4, Vec2, Vec3};

/// Where the eye (a camera's or a projector's) is and what it looks at,
/// in the head's frame (metres).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pose {
    pub eye: Vec3,
    pub target: Vec3,
    pub up: Vec3,
}

impl Pose {
    /// The world-to-eye transform (right-handed, the eye looking down −Z).
    pub fn view(&self) -> Mat4 {
        glam::camera::rh::view::look_at_mat4(self.eye, self.target, self.up)
    }
}

/// A lens for an image of `width` × `height` pixels: focal lengths and
/// principal point in pixels, radial distortion `k1`, `k2`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Lens {
    pub width: u32,
    pub height: u32,
    pub fx: f32,
    pub fy: f32,
    pub cx: f32,
    pub cy: f32,
    pub k1: f32,
    pub k2: f32,
}

impl Lens {
    /// An ideal lens with a vertical field of view of `fov_y` degrees,
    /// square pixels, centred.
    pub fn with_fov(width: u32, height: u32, fov_y: f32) -> Lens {
        let f = height as f32 / 2.0 / (fov_y.to_radians() / 2.0).tan();
        Lens {
            width,
            height,
            fx: f,
            fy: f,
            cx: width as f32 / 2.0,
            cy: height as f32 / 2.0,
            k1: 0.0,
            k2: 0.0,
        }
    }

    /// Where a point in the eye's frame (−Z ahead) lands in the image, in
    /// pixels from the top left (y down); None behind the eye.
    pub fn project(&self, p: Vec3) -> Option<Vec2> {
        if p.z >= 0.0 {
            return None;
        }
        // Normalized image coordinates: x right, y down.
        let n = Vec2::new(p.x / -p.z, -p.y / -p.z);
        let d = self.distort(n);
        Some(Vec2::new(self.cx + self.fx * d.x, self.cy + self.fy * d.y))
    }

    /// The ray through pixel `px` (a direction in the eye's frame, −Z
    /// ahead, unit length): the inverse of [`Lens::project`].
    pub fn ray(&self, px: Vec2) -> Vec3 {
        let d = Vec2::new((px.x - self.cx) / self.fx, (px.y - self.cy) / self.fy);
        let n = self.undistort(d);
        Vec3::new(n.x, -n.y, -1.0).normalize()
    }

    fn distort(&self, n: Vec2) -> Vec2 {
        let r2 = n.length_squared();
        n * (1.0 + self.k1 * r2 + self.k2 * r2 * r2)
    }

    /// Undoes [`Lens::distort`] by fixed-point steps (a handful reach a
    /// thousandth of a pixel for a projector's mild distortion).
    fn undistort(&self, d: Vec2) -> Vec2 {
        let mut n = d;
        for _ in 0..20 {
            let r2 = n.length_squared();
            n = d / (1.0 + self.k1 * r2 + self.k2 * r2 * r2);
        }
        n
    }

    /// The projection matrix of the lens without its distortion, for a
    /// renderer with Vulkan's depth from 0 (near) to 1 (far) and its y
    /// down: eye-frame points to clip space, landing where
    /// [`Lens::project`] says when `k1` and `k2` are 0.
    pub fn projection(&self, near: f32, far: f32) -> Mat4 {
        let (w, h) = (self.width as f32, self.height as f32);
        // Pixels to normalized device coordinates: x from −1 (left) to 1,
        // y from −1 (top) to 1 (Vulkan's y points down).
        let sx = 2.0 * self.fx / w;
        let sy = 2.0 * self.fy / h;
        let ox = 2.0 * self.cx / w - 1.0;
        let oy = 2.0 * self.cy / h - 1.0;
        let depth = far / (near - far);
        Mat4::from_cols_array(&[
            sx,
            0.0,
            0.0,
            0.0, //
            0.0,
            -sy,
            0.0,
            0.0, //
            -ox,
            -oy,
            depth,
            -1.0, //
            0.0,
            0.0,
            near * depth,
            0.0,
        ])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn lens() -> Lens {
        Lens {
            width: 1280,
            height: 800,
            fx: 1100.0,
            fy: 1090.0,
            cx: 650.0,
            cy: 390.0,
            k1: -0.12,
            k2: 0.03,
        }
    }

    #[test]
    fn the_axis_lands_on_the_principal_point_and_up_is_up() {
        let l = lens();
        assert_eq!(
            l.project(Vec3::new(0.0, 0.0, -2.0)),
            Some(Vec2::new(650.0, 390.0))
        );
        let above = l.project(Vec3::new(0.0, 0.1, -2.0)).expect("ahead");
        assert!(
            above.y < 390.0,
            "up in the world is up in the image: {above}"
        );
        assert_eq!(l.project(Vec3::new(0.0, 0.0, 1.0)), None, "behind the lens");
    }

    #[test]
    fn a_pixels_ray_projects_back_onto_the_pixel() {
        let l = lens();
        for px in [
            Vec2::new(0.0, 0.0),
            Vec2::new(1279.0, 799.0),
            Vec2::new(300.0, 600.0),
        ] {
            let ray = l.ray(px);
            let back = l.project(ray * 3.0).expect("ahead");
            assert!((back - px).length() < 1e-2, "{px} -> {back}");
        }
    }

    #[test]
    fn the_matrix_agrees_with_the_lens_without_distortion() {
        let l = Lens {
            k1: 0.0,
            k2: 0.0,
            ..lens()
        };
        let m = l.projection(0.05, 10.0);
        for p in [Vec3::new(0.1, -0.2, -1.5), Vec3::new(-0.3, 0.25, -0.8)] {
            let clip = m * p.extend(1.0);
            let ndc = clip.truncate() / clip.w;
            let px = Vec2::new(
                (ndc.x + 1.0) / 2.0 * l.width as f32,
                (ndc.y + 1.0) / 2.0 * l.height as f32,
            );
            let want = l.project(p).expect("ahead");
            assert!((px - want).length() < 1e-2, "{p}: {px} against {want}");
            assert!((0.0..=1.0).contains(&ndc.z), "depth {}", ndc.z);
        }
        // Near is 0, far is 1.
        let z = |d: f32| {
            let c = m * Vec3::new(0.0, 0.0, -d).extend(1.0);
            c.z / c.w
        };
        assert!(z(0.05).abs() < 1e-5 && (z(10.0) - 1.0).abs() < 1e-5);
    }

    #[test]
    fn a_pose_looks_at_its_target() {
        let pose = Pose {
            eye: Vec3::new(0.3, 0.1, 1.0),
            target: Vec3::ZERO,
            up: Vec3::Y,
        };
        let t = pose.view().transform_point3(Vec3::ZERO);
        assert!(t.x.abs() < 1e-6 && t.y.abs() < 1e-6 && t.z < 0.0, "{t}");
        let fov = Lens::with_fov(640, 480, 60.0);
        // Half the height at 30° up.
        let edge = fov
            .project(Vec3::new(0.0, (30f32).to_radians().tan(), -1.0))
            .expect("ahead");
        assert!(edge.y.abs() < 1e-3, "{edge}");
    }
}
