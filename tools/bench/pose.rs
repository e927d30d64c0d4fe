//! Benchmark: `Face::pose_into` on the default face.
//!
//! `cargo bench --bench pose`. Prints the time per call and the heap
//! allocations per call once warm (counted by a wrapping global allocator),
//! against a reference measured in the same run: copying the face's rest
//! vertices into a warm buffer, the least any pose could do.
//! Target: under 20 µs and no allocation per warm call.

use std::alloc::{GlobalAlloc, Layout, System};
use std::hint::black_box;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

use toonface::geometry::Scene;
use toonface::{Face, Motor, View};

struct Counting;

static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

// SAFETY: forwards every call to the system allocator unchanged; it only
// counts. (The crate denies unsafe code; this benchmark is not the crate.)
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        // SAFETY: same contract as the caller's.
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: same contract as the caller's.
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        // SAFETY: same contract as the caller's.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// Median of `rounds` rounds of `iters` calls, in nanoseconds per call.
fn time(rounds: usize, iters: usize, mut f: impl FnMut(usize)) -> f64 {
    let mut per_call: Vec<f64> = (0..rounds)
        .map(|r| {
            let t = Instant::now();
            for i in 0..iters {
                f(r * iters + i);
            }
            t.elapsed().as_nanos() as f64 / iters as f64
        })
        .collect();
    per_call.sort_by(f64::total_cmp);
    per_call[rounds / 2]
}

fn main() {
    let face = Face::default_face();
    let view = View::default();
    let d = face.design();
    // A moving face: every motor swept, as in an animation.
    let states: Vec<_> = (0..64)
        .map(|k| {
            let mut m = face.rest();
            for (i, motor) in Motor::ALL.into_iter().enumerate() {
                let (lo, hi) = d.command_range(motor);
                let t = ((k * 7 + i * 13) % 64) as f32 / 63.0;
                m.set(motor, lo + t * (hi - lo));
            }
            m
        })
        .collect();

    let mut scene = Scene::default();
    face.pose_into(&states[0], view, &mut scene);
    let vertices = scene.face_vertices.len();
    let polygons = scene.polygons.len();

    let before = ALLOCATIONS.load(Ordering::Relaxed);
    let warm_calls = 10_000;
    for i in 0..warm_calls {
        face.pose_into(black_box(&states[i % states.len()]), view, &mut scene);
    }
    let allocs = ALLOCATIONS.load(Ordering::Relaxed) - before;

    let pose_ns = time(15, 2_000, |i| {
        face.pose_into(black_box(&states[i % states.len()]), view, &mut scene);
        black_box(&scene);
    });
    let fresh_ns = time(15, 2_000, |i| {
        black_box(face.pose(black_box(&states[i % states.len()]), view));
    });

    // The reference: copy the rest vertices of every polygon into a warm
    // buffer (no interpolation, no projection).
    let rest: Vec<glam::Vec2> = d
        .holes
        .iter()
        .flat_map(|h| h.polygon.vertices.iter())
        .chain(&d.face.vertices)
        .chain(d.free.iter().flat_map(|p| p.vertices.iter()))
        .chain(d.point_attached.iter().flat_map(|p| p.min.iter()))
        .chain(
            d.feature_attached
                .iter()
                .flat_map(|p| p.polygon.vertices.iter()),
        )
        .copied()
        .collect();
    let mut copy: Vec<glam::Vec2> = Vec::with_capacity(rest.len() * 2);
    let copy_ns = time(15, 20_000, |_| {
        copy.clear();
        copy.extend_from_slice(black_box(&rest));
        black_box(&copy);
    });

    println!(
        "pose of the default face ({polygons} polygons, {vertices} vertices, {}x{})",
        view.width, view.height
    );
    println!("  pose_into, warm scene:  {:8.2} µs/call", pose_ns / 1e3);
    println!("  pose, new scene:        {:8.2} µs/call", fresh_ns / 1e3);
    println!(
        "  reference, copy only:   {:8.2} µs/call ({} vertices)",
        copy_ns / 1e3,
        rest.len()
    );
    println!("  ratio pose_into / copy: {:8.1}x", pose_ns / copy_ns);
    println!(
        "  heap allocations per warm pose_into: {} ({allocs} in {warm_calls} calls)",
        allocs as f64 / warm_calls as f64
    );
    println!(
        "  target: < 20 µs and 0 allocations: {}",
        if pose_ns < 20_000.0 && allocs == 0 {
            "met"
        } else {
            "NOT met"
        }
    );
}
