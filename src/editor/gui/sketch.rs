//! The sketch: a reference image (PNG or JPEG) drawn over the face at its
//! opacity for tracing (or under it, by a toggle), and its part of the
//! panel. It is loaded into an egui texture and drawn in the same render
//! pass as the face: just after it, or before it when under.

use std::path::Path;

use egui::Ui;
use glam::Vec2;

use zune_jpeg::JpegDecoder;
use zune_jpeg::zune_core::colorspace::ColorSpace;
use zune_jpeg::zune_core::options::DecoderOptions;

use super::Shared;
use crate::editor::action::Action;

/// Reads a PNG or JPEG (by its first bytes) as RGBA pixels.
pub fn load(path: &Path) -> Result<egui::ColorImage, String> {
    let bytes = std::fs::read(path).map_err(|e| format!("sketch {}: {e}", path.display()))?;
    let bad = |e: String| format!("sketch {}: {e}", path.display());
    if bytes.starts_with(b"\x89PNG") {
        png_rgba(&bytes).map_err(bad)
    } else if bytes.starts_with(&[0xff, 0xd8]) {
        jpeg_rgba(&bytes).map_err(bad)
    } else {
        Err(bad("not a PNG or JPEG file".into()))
    }
}

fn png_rgba(bytes: &[u8]) -> Result<egui::ColorImage, String> {
    let mut dec = png::Decoder::new(std::io::Cursor::new(bytes));
    dec.set_transformations(png::Transformations::EXPAND | png::Transformations::STRIP_16);
    let mut reader = dec.read_info().map_err(|e| e.to_string())?;
    let mut buf = vec![
        0;
        reader
            .output_buffer_size()
            .ok_or("the image is too large")?
    ];
    let info = reader.next_frame(&mut buf).map_err(|e| e.to_string())?;
    let (w, h) = (info.width as usize, info.height as usize);
    let data = &buf[..info.buffer_size()];
    let rgba: Vec<u8> = match info.color_type {
        png::ColorType::Rgba => data.to_vec(),
        png::ColorType::Rgb => data
            .chunks_exact(3)
            .flat_map(|p| [p[0], p[1], p[2], 255])
            .collect(),
        png::ColorType::GrayscaleAlpha => data
            .chunks_exact(2)
            .flat_map(|p| [p[0], p[0], p[0], p[1]])
            .collect(),
        png::ColorType::Grayscale => data.iter().flat_map(|&g| [g, g, g, 255]).collect(),
        png::ColorType::Indexed => return Err("indexed colours were not expanded".into()),
    };
    Ok(egui::ColorImage::from_rgba_unmultiplied([w, h], &rgba))
}

fn jpeg_rgba(bytes: &[u8]) -> Result<egui::ColorImage, String> {
    let options = DecoderOptions::default().jpeg_set_out_colorspace(ColorSpace::RGBA);
    let mut dec = JpegDecoder::new_with_options(bytes, options);
    let rgba = dec.decode().map_err(|e| format!("{e:?}"))?;
    let (w, h) = dec.dimensions().ok_or("no size in the JPEG")?;
    if rgba.len() != w * h * 4 {
        return Err("the JPEG decoded to an unexpected size".into());
    }
    Ok(egui::ColorImage::from_rgba_unmultiplied([w, h], &rgba))
}

/// The sketch under the face: load, move, scale, fade.
pub fn panel(ed: &mut Shared, ui: &mut Ui) {
    let id = egui::Id::new("sketch path");
    let mut path: String = ui.data_mut(|d| d.get_temp(id)).unwrap_or_default();
    ui.horizontal(|ui| {
        ui.label("Sketch");
        ui.add(
            egui::TextEdit::singleline(&mut path)
                .desired_width(140.0)
                .hint_text("image.png"),
        );
        if ui.button("Load").clicked() && !path.trim().is_empty() {
            ed.act(Action::Sketch {
                path: path.trim().to_string(),
            });
        }
    });
    ui.data_mut(|d| d.insert_temp(id, path));
    // The rows stay where they are with no sketch, disabled.
    let s = ed.session.doc.sketch.clone();
    ui.add_enabled_ui(s.is_some(), |ui| {
        ui.horizontal(|ui| {
            for (label, by) in [
                ("Left", Vec2::new(-10.0, 0.0)),
                ("Right", Vec2::new(10.0, 0.0)),
                ("Up", Vec2::new(0.0, 10.0)),
                ("Down", Vec2::new(0.0, -10.0)),
            ] {
                if ui.button(label).clicked() {
                    ed.act(Action::MoveSketch { by });
                }
            }
            if ui.button("Bigger").clicked() {
                ed.act(Action::ScaleSketch { factor: 1.1 });
            }
            if ui.button("Smaller").clicked() {
                ed.act(Action::ScaleSketch { factor: 1.0 / 1.1 });
            }
        });
        ui.horizontal(|ui| {
            let mut under = s.as_ref().is_some_and(|s| s.under);
            let r = ui.checkbox(&mut under, "Under the face");
            ed.widget("Under the face", &r);
            if r.changed() {
                ed.act(Action::SketchUnder(under));
            }
            if ui.button("Remove").clicked() {
                ed.act(Action::RemoveSketch);
            }
        });
        let mut opacity = s.as_ref().map_or(0.5, |s| s.opacity);
        let r = ui.add(egui::Slider::new(&mut opacity, 0.0..=1.0).text("opacity"));
        if r.drag_started() {
            ed.session.begin("fade the sketch");
        }
        if r.changed() {
            ed.act(Action::SketchOpacity { opacity });
        }
        if r.drag_stopped() {
            ed.session.commit();
        }
    });
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pngs_load_and_other_files_are_refused_with_a_reason() {
        let dir = std::env::temp_dir().join(format!("toonface-sketch-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("tmp");
        let img = crate::render::Image {
            width: 2,
            height: 1,
            rgba: vec![255, 0, 0, 255, 0, 0, 255, 128],
        };
        let png = dir.join("s.png");
        std::fs::write(&png, img.to_png().expect("encodes")).expect("writes");
        let c = load(&png).expect("loads");
        assert_eq!(c.size, [2, 1]);
        let txt = dir.join("s.txt");
        std::fs::write(&txt, "hello").expect("writes");
        assert!(
            load(&txt)
                .expect_err("refused")
                .contains("not a PNG or JPEG")
        );
        assert!(load(&dir.join("missing.png")).is_err());
        let _ = std::fs::remove_dir_all(&dir);
    }
}
