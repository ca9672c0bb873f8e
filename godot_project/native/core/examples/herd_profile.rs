//! Where a herd frame's time goes (no Godot): `cargo run --release --example herd_profile
//! [spawn|advance|rotations|world|general] [unplanted]` runs 300 frames of 1000 horses doing
//! up to that step, planted (the library's planting settings) or not, and prints the median
//! and 10th-percentile frame (the latter steadier on a shared machine). ITER=n overrides the
//! limb solver's iterations (what the solve costs: n = 0 plants without solving).
use std::path::Path;
use std::sync::Arc;
use std::time::Instant;

use muybridge_core::herd::Herd;
use muybridge_core::library::Library;

fn main() {
    let step = std::env::args().nth(1).unwrap_or_else(|| "world".into());
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data/horse.gaits.json");
    let mut lib = Library::load(&path).expect("library");
    if std::env::args().nth(2).as_deref() == Some("unplanted") {
        lib.settings.planting.enabled = false;
    }
    if let Ok(n) = std::env::var("ITER") {
        lib.settings.planting.iterations = n.parse().unwrap();
    }
    let lib = Arc::new(lib);
    let n = 1000;
    let froudes: Vec<f64> = (0..n)
        .map(|i| [0.6, 2.0, 3.0, 4.0][i % 4] + 0.3 * ((i as f64 * 0.618034) % 1.0) - 0.15)
        .collect();
    let offsets: Vec<f64> = (0..n).map(|i| (i as f64 * 0.381966) % 1.0).collect();
    let mut herd = Herd::new(lib);
    herd.spawn(&froudes, &offsets).unwrap();
    let nb = herd.rig().bones();
    let mut rot = vec![0f32; n * nb * 4];
    let mut buf = vec![0f32; n * 12];
    let frames = if step == "spawn" { 0 } else { 300 };
    let mut times = Vec::with_capacity(frames);
    for _ in 0..frames {
        let t0 = Instant::now();
        herd.advance(1.0 / 60.0).unwrap();
        if step != "advance" {
            herd.bone_rotations(&mut rot);
        }
        if step == "world" {
            for b in 0..nb {
                herd.bone_world_buffer(b, &mut buf);
            }
        }
        if step == "general" {
            herd.bone_world_buffer_general(0, &mut buf);
            for b in 1..nb {
                herd.bone_world_buffer(b, &mut buf);
            }
        }
        times.push(1e3 * t0.elapsed().as_secs_f64());
    }
    times.sort_by(f64::total_cmp);
    let at = |f: f64| {
        times
            .get((f * times.len() as f64) as usize)
            .copied()
            .unwrap_or(0.0)
    };
    println!(
        "{n} horses, up to {step}: {:.3} ms per frame median, {:.3} 10th percentile (wall clock)",
        at(0.5),
        at(0.1)
    );
}
