//! A projector's calibration, as a file: the mask it lights, the
//! projector's lens and where it stands. `toonface calibrate` is to write
//! it; the back-projection mode reads it. Errors are `FILE:LINE:COL`.
//!
//! ```toml
//! mask = "heads/head.obj"        # relative to this file
//! [lens]
//! size = [1280, 800]             # the projector's image, pixels
//! focal = [1100.0, 1100.0]       # fx, fy in pixels
//! centre = [640.0, 400.0]        # the principal point, pixels
//! distortion = [0.0, 0.0]        # k1, k2 (optional)
//! [pose]
//! eye = [0.0, 0.0, 0.6]          # metres, the mask's frame
//! target = [0.0, 0.0, 0.0]
//! up = [0.0, 1.0, 0.0]           # optional
//! ```

use glam::Vec3;
use serde::Deserialize;
use toml::Spanned;

use super::camera::{Lens, Pose};
use crate::face::tfo::diagnostic;

/// A calibration as read.
#[derive(Debug, Clone, PartialEq)]
pub struct Calibration {
    /// The mask's mesh, as written (the caller resolves it against the
    /// file's folder).
    pub mask: String,
    pub lens: Lens,
    pub pose: Pose,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct Raw {
    mask: String,
    lens: Spanned<RawLens>,
    pose: Spanned<RawPose>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawLens {
    size: Spanned<[u32; 2]>,
    focal: Spanned<[f32; 2]>,
    centre: Spanned<[f32; 2]>,
    distortion: Option<Spanned<[f32; 2]>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawPose {
    eye: Spanned<[f32; 3]>,
    target: Spanned<[f32; 3]>,
    up: Option<Spanned<[f32; 3]>>,
}

impl Calibration {
    /// Reads a calibration's text (`file` names it in errors): the
    /// calibration, or every problem, each `FILE:LINE:COL: message`.
    pub fn parse(text: &str, file: &str) -> Result<Calibration, Vec<String>> {
        let at = |offset: usize, message: String| {
            let d = diagnostic(text, offset, message);
            format!("{file}:{}:{}: {}", d.line, d.col, d.message)
        };
        let raw: Raw = toml::from_str(text).map_err(|e| {
            vec![at(
                e.span().map_or(0, |s| s.start),
                e.message().trim().to_string(),
            )]
        })?;
        let mut problems = Vec::new();
        let l = raw.lens.get_ref();
        let [width, height] = *l.size.get_ref();
        if !(1..=16384).contains(&width) || !(1..=16384).contains(&height) {
            problems.push(at(
                l.size.span().start,
                "size is the projector's image in pixels, each side 1 to 16384".into(),
            ));
        }
        let [fx, fy] = *l.focal.get_ref();
        if !(fx.is_finite() && fy.is_finite() && fx > 0.0 && fy > 0.0) {
            problems.push(at(
                l.focal.span().start,
                "focal is fx, fy in pixels, each more than 0".into(),
            ));
        }
        let [cx, cy] = *l.centre.get_ref();
        if !(cx.is_finite() && cy.is_finite()) {
            problems.push(at(
                l.centre.span().start,
                "centre is the principal point in pixels".into(),
            ));
        }
        let [k1, k2] = l.distortion.as_ref().map_or([0.0, 0.0], |d| *d.get_ref());
        if !(k1.abs() <= 2.0 && k2.abs() <= 2.0) {
            let span = l
                .distortion
                .as_ref()
                .map_or(raw.lens.span().start, |d| d.span().start);
            problems.push(at(
                span,
                "distortion is k1, k2, each from -2 to 2 (a projector's is small)".into(),
            ));
        }
        let p = raw.pose.get_ref();
        let v = |s: &Spanned<[f32; 3]>| Vec3::from_array(*s.get_ref());
        let (eye, target) = (v(&p.eye), v(&p.target));
        let up = p.up.as_ref().map_or(Vec3::Y, v);
        for (s, name) in [(&p.eye, "eye"), (&p.target, "target")] {
            if !v(s).is_finite() || v(s).abs().max_element() > 100.0 {
                problems.push(at(
                    s.span().start,
                    format!("{name} is a place in metres, each within 100 m"),
                ));
            }
        }
        if eye.distance(target) < 1e-3 {
            problems.push(at(
                p.target.span().start,
                "target is where the projector points: it cannot be its eye".into(),
            ));
        } else if up.cross(target - eye).length() < 1e-6 * up.length() * (target - eye).length() {
            let span =
                p.up.as_ref()
                    .map_or(raw.pose.span().start, |u| u.span().start);
            problems.push(at(
                span,
                "up may not point along the projector's axis".into(),
            ));
        }
        if !problems.is_empty() {
            return Err(problems);
        }
        Ok(Calibration {
            mask: raw.mask,
            lens: Lens {
                width,
                height,
                fx,
                fy,
                cx,
                cy,
                k1,
                k2,
            },
            pose: Pose {
                eye,
                target,
                up: up.normalize(),
            },
        })
    }

    /// The file's text, as [`Calibration::parse`] reads it.
    pub fn to_toml(&self) -> String {
        let (l, p) = (&self.lens, &self.pose);
        let a3 = |v: Vec3| format!("[{:?}, {:?}, {:?}]", v.x, v.y, v.z);
        format!(
            "mask = {:?}\n\n[lens]\nsize = [{}, {}]\nfocal = [{:?}, {:?}]\ncentre = [{:?}, {:?}]\ndistortion = [{:?}, {:?}]\n\n[pose]\neye = {}\ntarget = {}\nup = {}\n",
            self.mask,
            l.width,
            l.height,
            l.fx,
            l.fy,
            l.cx,
            l.cy,
            l.k1,
            l.k2,
            a3(p.eye),
            a3(p.target),
            a3(p.up)
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const GOOD: &str = "mask = \"heads/head.obj\"\n[lens]\nsize = [1280, 800]\nfocal = [1100.0, 1090.0]\ncentre = [640.0, 400.0]\n[pose]\neye = [0.0, 0.05, 0.6]\ntarget = [0.0, 0.0, 0.0]\n";

    #[test]
    fn a_calibration_reads_and_writes_back_the_same() {
        let c = Calibration::parse(GOOD, "p.toml").expect("reads");
        assert_eq!(c.mask, "heads/head.obj");
        assert_eq!((c.lens.width, c.lens.fy, c.lens.k1), (1280, 1090.0, 0.0));
        assert_eq!(c.pose.up, Vec3::Y);
        let again = Calibration::parse(&c.to_toml(), "p.toml").expect("its own text reads");
        assert_eq!(again, c);
    }

    #[test]
    fn each_mistake_names_its_place() {
        let cases = [
            (
                GOOD.replace("[1280, 800]", "[0, 800]"),
                "p.toml:3:8: size is",
            ),
            (
                GOOD.replace("[1100.0, 1090.0]", "[-1.0, 1090.0]"),
                "p.toml:4:9: focal is",
            ),
            (
                GOOD.replace("target = [0.0, 0.0, 0.0]", "target = [0.0, 0.05, 0.6]"),
                "p.toml:8:10: target is where the projector points",
            ),
            (
                GOOD.replace("[pose]\n", "[pose]\nup = [0.0, 0.05, 0.6]\n"),
                "p.toml:7:6: up may not point along",
            ),
            (
                GOOD.replace("centre", "center"),
                "p.toml:5:1: unknown field `center`",
            ),
            (
                GOOD.replace("[lens]", "[lens]\ndistortion = [5.0, 0.0]"),
                "p.toml:3:14: distortion is",
            ),
        ];
        for (text, wanted) in cases {
            let e = Calibration::parse(&text, "p.toml").expect_err(wanted);
            assert!(e.iter().any(|m| m.starts_with(wanted)), "{wanted}: {e:?}");
        }
    }
}
