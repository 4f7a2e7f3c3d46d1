//! The memory each acceleration structure takes, per built primitive: what its build peaks
//! at above the loaded scene, and what it keeps once built (`accel::footprint`'s tables).
//! Usage: `cargo bench --bench footprint -- SCENE.xml`.
//!
//! Each kind and build mode is built in turn over the scene and dropped; before each the
//! process's peak resident memory is reset (`/proc/self/clear_refs`), so its peak is the
//! build's own. Embree's figure is also its memory monitor's (its whole allocation).

use ray2::accel::{build_with_mode, AccelKind, BuildMode, BuildQuality};
use std::path::Path;
use std::time::Instant;

/// A `/proc/self/status` field in bytes (`VmRSS:`, `VmHWM:`).
fn status(name: &str) -> u64 {
    let text = std::fs::read_to_string("/proc/self/status").expect("/proc/self/status");
    let line = text.lines().find(|l| l.starts_with(name)).expect("the field");
    line[name.len()..].trim().trim_end_matches("kB").trim().parse::<u64>().expect("a number") * 1024
}

fn main() {
    let path = std::env::args().nth(1).expect("usage: cargo bench --bench footprint -- SCENE.xml");
    let scene = ray2::scene::Scene::load(Path::new(&path)).unwrap_or_else(|e| panic!("{e}"));
    let n = scene.geometry.primitive_count() as f64;
    let per = |bytes: u64| bytes as f64 / n;
    println!("{path}: {n} primitives, the loaded scene {:.1} B/primitive resident", per(status("VmRSS:")));
    println!("| structure | build (s) | peak (B/primitive) | kept (B/primitive) | Embree's monitor (B/primitive) |");
    println!("|---|---|---|---|---|");
    for kind in [AccelKind::Embree, AccelKind::Bvh] {
        for quality in [BuildQuality::Full, BuildQuality::Fast] {
            for compact in [false, true] {
                std::fs::write("/proc/self/clear_refs", "5").expect("resetting the peak");
                let before = status("VmRSS:");
                let t = Instant::now();
                let mode = BuildMode { quality, compact };
                let Ok(accel) = build_with_mode(kind, &scene.geometry, None, mode) else { continue };
                let build = t.elapsed().as_secs_f64();
                let (kept, peak) = (status("VmRSS:") - before, status("VmHWM:") - before);
                let monitor = accel.embree_memory().map_or("–".to_string(), |m| format!("{:.1}", per(m)));
                println!(
                    "| {kind:?} {quality:?}{} | {build:.2} | {:.1} | {:.1} | {monitor} |",
                    if compact { " compact" } else { "" },
                    per(peak),
                    per(kept)
                );
            }
        }
    }
}
