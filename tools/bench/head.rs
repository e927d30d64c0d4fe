//! Benchmark: a face on a 3D head against the plane, headless on the
//! device the renderer picks (lavapipe here).
//!
//! `cargo bench --bench head`. For a head turning from side to side at
//! 1920×1080, in one run: the plane's whole frame (the face posed with the
//! turn and drawn, read in place), and the head's: the face drawn facing
//! front into its 1024×1024 texture, then the head (an ellipsoid, then the
//! sample head) drawn through the lens and read back. Medians of every
//! frame over 3 s each, taken in turn twice; the ratio head / plane; and
//! where a head frame goes: the texture, and the head pass alone.

use std::time::{Duration, Instant};

use toonface::app::head;
use toonface::geometry::View;
use toonface::render::{HeadRenderer, RenderOptions, Renderer};
use toonface::{Motor, MotorState};

const W: u32 = 1920;
const H: u32 = 1080;

/// The turn at frame `k`: side to side over 2 s at 60 fps, nodding a little.
fn turn(k: usize) -> (f32, f32) {
    let t = k as f32 / 60.0;
    (
        30.0 * (t * std::f32::consts::PI).sin(),
        8.0 * (t * 2.0).sin(),
    )
}

/// Median milliseconds of `frame` over `span`.
fn median_ms(span: Duration, mut frame: impl FnMut(usize)) -> f64 {
    for k in 0..5 {
        frame(k);
    }
    let mut times = Vec::new();
    let start = Instant::now();
    let mut k = 5;
    while start.elapsed() < span || times.len() < 10 {
        let t = Instant::now();
        frame(k);
        times.push(t.elapsed().as_secs_f64() * 1000.0);
        k += 1;
    }
    times.sort_by(f64::total_cmp);
    times[times.len() / 2]
}

fn main() {
    let options = RenderOptions::default();
    let face = toonface::Face::default_face();
    let posed = |k: usize| {
        let mut m: MotorState = face.rest();
        let (hh, hv) = turn(k);
        m.set(Motor::Hh, hh);
        m.set(Motor::Hv, hv);
        m
    };
    let mut plane = match Renderer::new(&options) {
        Ok(r) => r,
        Err(e) => return println!("head: not measured ({e})"),
    };
    let view = View {
        width: W,
        height: H,
        scale: 1.0,
    };
    let ellipsoid = head::mesh("ellipsoid").expect("the ellipsoid");
    let sample = head::mesh(concat!(env!("CARGO_MANIFEST_DIR"), "/faces/heads/head.obj"))
        .expect("the sample head");
    let mut textures = head::texture_renderer(&face, &options).expect("a face renderer");
    let mut heads = Vec::new();
    for mesh in [&ellipsoid, &sample] {
        let mut r = HeadRenderer::new(&options).expect("a head renderer");
        r.set_mesh(mesh).expect("the mesh");
        heads.push(r);
    }
    println!(
        "head: {W}x{H}, the head turning side to side, on {} (median of every frame over 3 s, two rounds)",
        plane.device_name()
    );
    let span = Duration::from_secs(3);
    for round in 1..=2 {
        let plane_ms = median_ms(span, |k| {
            let scene = face.pose(&posed(k), view);
            plane.draw_scene(&scene).expect("drawn");
            let _ = plane.pixels().expect("read").row(H / 2)[0];
        });
        let mut line = format!("  round {round}: plane {plane_ms:.2} ms");
        for (name, (mesh, r)) in ["ellipsoid", "sample head"]
            .iter()
            .zip([&ellipsoid, &sample].into_iter().zip(heads.iter_mut()))
        {
            let head_ms = median_ms(span, |k| {
                let m = posed(k);
                let texture = head::face_image(&mut textures, &face, &m).expect("the texture");
                let v = head::view(mesh, (W, H), turn(k), &options, true);
                let _ = r.render(&texture, &v).expect("drawn");
            });
            line.push_str(&format!(
                ", {name} {head_ms:.2} ms ({:.2}x, {} triangles)",
                head_ms / plane_ms,
                mesh.indices.len() / 3
            ));
        }
        println!("{line}");
    }
    // Where a head frame goes.
    let texture_ms = median_ms(span, |k| {
        let _ = head::face_image(&mut textures, &face, &posed(k)).expect("the texture");
    });
    let still = head::face_image(&mut textures, &face, &posed(0)).expect("the texture");
    let pass_ms = median_ms(span, |k| {
        let v = head::view(&ellipsoid, (W, H), turn(k), &options, true);
        let _ = heads[0].render(&still, &v).expect("drawn");
    });
    let hard = RenderOptions {
        antialias: toonface::render::Antialias::None,
        ..options.clone()
    };
    let mut unsmoothed = HeadRenderer::new(&hard).expect("a head renderer");
    unsmoothed.set_mesh(&ellipsoid).expect("the mesh");
    let hard_ms = median_ms(span, |k| {
        let v = head::view(&ellipsoid, (W, H), turn(k), &options, true);
        let _ = unsmoothed.render(&still, &v).expect("drawn");
    });
    println!(
        "  of a head frame: the face's {t}x{t} texture {texture_ms:.2} ms, the ellipsoid's pass (upload, draw at {W}x{H}, read back) {pass_ms:.2} ms with 4x MSAA, {hard_ms:.2} ms without",
        t = head::TEXTURE
    );
}
