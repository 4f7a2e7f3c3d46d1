//! The wrapper's contract: errors surface as `Result`s, user callbacks honour the ray
//! interval, and a panicking callback neither aborts nor unwinds into C.

use super::*;
use std::sync::Arc;

/// One unit sphere at the origin, per primitive `k` shifted by `k` along x, optionally
/// panicking.
struct Balls {
    count: u32,
    panic: bool,
}

impl UserGeometry for Balls {
    fn count(&self) -> u32 {
        self.count
    }

    fn bounds(&self, prim: u32) -> ([f32; 3], [f32; 3]) {
        let x = prim as f32 * 3.0;
        ([x - 1.0, -1.0, -1.0], [x + 1.0, 1.0, 1.0])
    }

    fn intersect(&self, prim: u32, q: &Query) -> Option<f32> {
        assert!(!self.panic, "deliberate panic in a callback");
        // Ray along -z at x = 3·prim: hits the front at z = 1.
        let x = prim as f32 * 3.0;
        let t = q.org[2] - 1.0;
        ((q.org[0] - x).abs() < 0.5 && t >= q.tnear && t <= q.tfar).then_some(t)
    }
}

fn down_z(x: f32) -> Query {
    Query { org: [x, 0.0, 5.0], dir: [0.0, 0.0, -1.0], tnear: 0.0, tfar: f32::INFINITY }
}

fn scene(panic: bool) -> CommittedScene {
    let mut b = SceneBuilder::new(Device::new().unwrap(), Quality::Medium, false).unwrap();
    let vertices = vec![[-10.0f32, -10.0, -2.0], [10.0, -10.0, -2.0], [0.0, 10.0, -2.0], [0.0; 3]];
    b.add_triangles(0, Arc::new(vertices), Arc::new(vec![[0, 1, 2]])).unwrap();
    b.add_user(7, Box::new(Balls { count: 2, panic })).unwrap();
    b.commit().unwrap()
}

#[test]
fn triangles_and_user_geometry_hit_with_ids() {
    let s = scene(false);
    let h = s.intersect(&down_z(3.0)).unwrap();
    assert_eq!((h.geom, h.prim, h.t), (7, 1, 4.0));
    let h = s.intersect(&down_z(1.5)).unwrap();
    assert_eq!((h.geom, h.prim, h.t), (0, 0, 7.0));
    assert!(s.intersect(&down_z(30.0)).is_none());
    assert!(s.occluded(&down_z(0.0)));
    s.check().unwrap();
    assert!(!s.callback_panicked());
}

#[test]
fn user_callbacks_honour_the_interval() {
    let s = scene(false);
    let mut q = down_z(0.0);
    q.tfar = 3.9; // the ball is at t = 4
    assert!(s.intersect(&q).is_none());
    assert!(!s.occluded(&q));
    // The interval is closed at both ends for closest hits and occlusion alike, as in the
    // in-house accelerators (the intersect callback used to take `t < tfar`).
    q.tfar = 4.0;
    assert_eq!(s.intersect(&q).map(|h| (h.geom, h.t)), Some((7, 4.0)));
    assert!(s.occluded(&q));
    q.tfar = f32::INFINITY;
    q.tnear = 4.5; // past the ball: the triangle at t = 7
    assert_eq!(s.intersect(&q).unwrap().geom, 0);
}

#[test]
fn scenes_are_shared_across_threads() {
    let s = scene(false);
    std::thread::scope(|sc| {
        for k in 0..4 {
            let s = &s;
            sc.spawn(move || {
                for _ in 0..1000 {
                    assert_eq!(s.intersect(&down_z(3.0 * (k % 2) as f32)).unwrap().geom, 7);
                }
            });
        }
    });
}

#[test]
fn a_panicking_callback_is_caught_and_reported() {
    let s = scene(true);
    // The panic is caught inside the callback: the ball counts as a miss.
    let h = s.intersect(&down_z(0.0)).unwrap();
    assert_eq!(h.geom, 0);
    assert!(s.callback_panicked());
}

#[test]
fn embree_errors_become_results() {
    let e = Device::with_config("threads=lots,frobnicate").err().unwrap();
    assert!(e.message.contains("rtcNewDevice"), "{e}");
    let mut b = SceneBuilder::new(Device::new().unwrap(), Quality::Medium, false).unwrap();
    // Three vertices and the padding item: index 3 is the padding, out of range.
    let e = b.add_triangles(0, Arc::new(vec![[0.0f32; 3]; 4]), Arc::new(vec![[0, 1, 3]])).unwrap_err();
    assert!(e.message.contains("vertex index 3 out of range (3 vertices)"), "{e}");
    let e = b.add_triangles(0, Arc::new(Vec::<[f32; 3]>::new()), Arc::new(vec![])).unwrap_err();
    assert!(e.message.contains("no padding item"), "{e}");
    // A child scene of another device cannot be instanced.
    let mut other = SceneBuilder::new(Device::new().unwrap(), Quality::Medium, false).unwrap();
    other.add_triangles(0, Arc::new(vec![[0.0f32; 3]; 4]), Arc::new(vec![[0, 1, 2]])).unwrap();
    let foreign = Arc::new(other.commit().unwrap());
    let e = b
        .add_instance(1, &foreign, &[1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0])
        .unwrap_err();
    assert!(e.message.contains("must come from the same Embree device"), "{e}");
}

#[test]
fn a_real_device_error_is_a_result() {
    // Two geometries under one id: Embree itself refuses the second (through its error
    // callback), and the builder returns that error instead of going on.
    let mut b = SceneBuilder::new(Device::new().unwrap(), Quality::Medium, false).unwrap();
    let vertices = Arc::new(vec![[0.0f32, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0; 3]]);
    let triangles = Arc::new(vec![[0, 1, 2]]);
    b.add_triangles(3, Arc::clone(&vertices), Arc::clone(&triangles)).unwrap();
    let e = b.add_triangles(3, vertices, triangles).unwrap_err();
    assert!(e.code.starts_with("RTC_ERROR_INVALID"), "{e}");
    assert!(!e.message.is_empty() && e.message != "no message", "{e}");
}

#[test]
fn the_memory_limit_stops_a_build_cleanly() {
    // A triangle soup of 20,000 triangles needs more than 64 KB for its BVH.
    let n = 20_000u32;
    let vertices: Vec<[f32; 3]> =
        (0..3 * n + 1).map(|k| [k as f32, (k % 3) as f32, (k % 7) as f32]).collect();
    let triangles: Vec<[u32; 3]> = (0..n).map(|t| [3 * t, 3 * t + 1, 3 * t + 2]).collect();
    let (vertices, triangles) = (Arc::new(vertices), Arc::new(triangles));
    let device = Device::new().unwrap();
    device.set_memory_limit(64 << 10);
    let mut b = SceneBuilder::new(device, Quality::Medium, false).unwrap();
    b.add_triangles(0, Arc::clone(&vertices), Arc::clone(&triangles)).unwrap();
    let e = b.commit().err().expect("the build passes the limit");
    assert_eq!(e.code, "RTC_ERROR_OUT_OF_MEMORY", "{e}");
    // Without the limit the same build succeeds, and its peak passed the limit.
    let mut b = SceneBuilder::new(Device::new().unwrap(), Quality::Medium, true).unwrap();
    b.add_triangles(0, vertices, triangles).unwrap();
    let scene = b.commit().unwrap();
    assert!(scene.memory_peak() > 64 << 10, "{}", scene.memory_peak());
}
