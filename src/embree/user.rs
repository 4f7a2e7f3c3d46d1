//! User geometry: primitives Embree bounds and intersects through ray2's callbacks.
//!
//! Embree calls the callbacks below from its traversal, on whatever thread traces. Each
//! runs the Rust code inside `catch_unwind`, so a panic never crosses the C boundary: it
//! counts as a miss and is recorded, and [`super::CommittedScene::callback_panicked`]
//! reports it afterwards.

use super::Query;
use embree3_sys as sys;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::atomic::{AtomicBool, Ordering};

/// Primitives defined by their bounds and a ray test.
pub trait UserGeometry: Send + Sync {
    /// Number of primitives.
    fn count(&self) -> u32;
    /// World-space bounds `(lower, upper)` of primitive `prim`.
    fn bounds(&self, prim: u32) -> ([f32; 3], [f32; 3]);
    /// The ray parameter of the nearest hit of `prim` with `t ∈ [q.tnear, q.tfar]`.
    fn intersect(&self, prim: u32, q: &Query) -> Option<f32>;
}

/// A user geometry with its panic flag; Embree's geometry user pointer points here.
pub(super) struct Holder {
    pub geometry: Box<dyn UserGeometry>,
    pub panicked: AtomicBool,
}

impl Holder {
    /// Runs `f`, turning a panic into `None` and raising the flag.
    fn guard<T>(&self, f: impl FnOnce() -> Option<T>) -> Option<T> {
        catch_unwind(AssertUnwindSafe(f)).unwrap_or_else(|_| {
            self.panicked.store(true, Ordering::Relaxed);
            None
        })
    }
}

/// Field offsets, in 4-byte words times N, of Embree's SoA ray/hit packets
/// (`RTCRayN_*` / `RTCHitN_*` in rtcore_ray.h).
const ORG: usize = 0;
const TNEAR: usize = 3;
const DIR: usize = 4;
const TFAR: usize = 8;
const HIT: usize = 12;
const HIT_NG: usize = 0;
const HIT_U: usize = 3;
const HIT_V: usize = 4;
const HIT_PRIM: usize = 5;
const HIT_GEOM: usize = 6;
const HIT_INST: usize = 7;

/// The word offsets above are those of Embree's ray, hit and ray-hit structs (checked
/// against the C headers by bindgen's own layout tests) for each packet width Embree calls
/// the callbacks with: a field at word `k` of the single-ray struct starts at byte `4·k·N`
/// of the `N`-wide one.
macro_rules! packet_layout {
    ($ray:ty, $hit:ty, $rayhit:ty, $n:expr) => {
        const _: () = {
            use std::mem::offset_of;
            let w = 4 * $n;
            assert!(offset_of!($ray, org_x) == ORG * w && offset_of!($ray, org_y) == (ORG + 1) * w);
            assert!(offset_of!($ray, org_z) == (ORG + 2) * w && offset_of!($ray, tnear) == TNEAR * w);
            assert!(offset_of!($ray, dir_x) == DIR * w && offset_of!($ray, dir_y) == (DIR + 1) * w);
            assert!(offset_of!($ray, dir_z) == (DIR + 2) * w && offset_of!($ray, tfar) == TFAR * w);
            assert!(offset_of!($rayhit, ray) == 0 && offset_of!($rayhit, hit) == HIT * w);
            assert!(offset_of!($hit, Ng_x) == HIT_NG * w && offset_of!($hit, Ng_z) == (HIT_NG + 2) * w);
            assert!(offset_of!($hit, u) == HIT_U * w && offset_of!($hit, v) == HIT_V * w);
            assert!(offset_of!($hit, primID) == HIT_PRIM * w && offset_of!($hit, geomID) == HIT_GEOM * w);
            assert!(offset_of!($hit, instID) == HIT_INST * w);
        };
    };
}
packet_layout!(sys::RTCRay, sys::RTCHit, sys::RTCRayHit, 1);
packet_layout!(sys::RTCRay4, sys::RTCHit4, sys::RTCRayHit4, 4);
packet_layout!(sys::RTCRay8, sys::RTCHit8, sys::RTCRayHit8, 8);
packet_layout!(sys::RTCRay16, sys::RTCHit16, sys::RTCRayHit16, 16);

/// Whether `t` lies in the query's closed interval `[tnear, tfar]`: the bound of every
/// ray2 accelerator (`Accel`), for closest hits (where `tfar` is the nearest hit so far)
/// and occlusion alike.
fn within(t: f32, q: &Query) -> bool {
    t >= q.tnear && t <= q.tfar
}

/// Reads ray `i` of an N-wide SoA packet.
///
/// # Safety
/// `ray` must point to a live `RTCRayN` of width `n`, and `i < n`.
unsafe fn read_query(ray: *const f32, n: usize, i: usize) -> Query {
    // SAFETY: the caller guarantees the packet layout and bounds.
    let f = |k: usize| unsafe { *ray.add(k * n + i) };
    Query {
        org: [f(ORG), f(ORG + 1), f(ORG + 2)],
        dir: [f(DIR), f(DIR + 1), f(DIR + 2)],
        tnear: f(TNEAR),
        tfar: f(TFAR),
    }
}

pub(super) unsafe extern "C" fn bounds(args: *const sys::RTCBoundsFunctionArguments) {
    // SAFETY: Embree passes valid arguments; the user pointer is the `Holder` attached in
    // `SceneBuilder::add_user`, which lives as long as the scene.
    let (args, holder) = unsafe {
        let args = &*args;
        (args, &*(args.geometryUserPtr as *const Holder))
    };
    let (lo, hi) = holder.guard(|| Some(holder.geometry.bounds(args.primID))).unwrap_or(([0.0; 3], [0.0; 3]));
    // SAFETY: `bounds_o` points to the RTCBounds Embree wants filled.
    unsafe {
        *args.bounds_o = sys::RTCBounds {
            lower_x: lo[0],
            lower_y: lo[1],
            lower_z: lo[2],
            align0: 0.0,
            upper_x: hi[0],
            upper_y: hi[1],
            upper_z: hi[2],
            align1: 0.0,
        };
    }
}

pub(super) unsafe extern "C" fn intersect(args: *const sys::RTCIntersectFunctionNArguments) {
    // SAFETY: as in `bounds`; `rayhit` is an `RTCRayHitN` of width `N` and `valid` has N
    // entries.
    let (args, holder) = unsafe {
        let args = &*args;
        (args, &*(args.geometryUserPtr as *const Holder))
    };
    let n = args.N as usize;
    let packet = args.rayhit as *mut f32;
    for i in 0..n {
        // SAFETY: `valid` has `n` entries.
        if unsafe { *args.valid.add(i) } != -1 {
            continue;
        }
        // SAFETY: the packet is `n` wide and `i < n`.
        let q = unsafe { read_query(packet, n, i) };
        let Some(t) = holder.guard(|| holder.geometry.intersect(args.primID, &q)) else {
            continue;
        };
        if !within(t, &q) {
            continue;
        }
        // SAFETY: writing ray i's tfar and hit fields inside the packet (hit words start at
        // 12·N); `context` is the live intersect context of this traversal.
        unsafe {
            *packet.add(TFAR * n + i) = t;
            let hit = packet.add(HIT * n);
            for k in 0..3 {
                *hit.add((HIT_NG + k) * n + i) = 0.0;
            }
            *hit.add(HIT_U * n + i) = 0.0;
            *hit.add(HIT_V * n + i) = 0.0;
            let words = hit as *mut u32;
            *words.add(HIT_PRIM * n + i) = args.primID;
            *words.add(HIT_GEOM * n + i) = args.geomID;
            *words.add(HIT_INST * n + i) = (*args.context).instID[0];
        }
    }
}

pub(super) unsafe extern "C" fn occluded(args: *const sys::RTCOccludedFunctionNArguments) {
    // SAFETY: as in `intersect`, with an `RTCRayN` packet.
    let (args, holder) = unsafe {
        let args = &*args;
        (args, &*(args.geometryUserPtr as *const Holder))
    };
    let n = args.N as usize;
    let packet = args.ray as *mut f32;
    for i in 0..n {
        // SAFETY: `valid` has `n` entries.
        if unsafe { *args.valid.add(i) } != -1 {
            continue;
        }
        // SAFETY: the packet is `n` wide and `i < n`.
        let q = unsafe { read_query(packet, n, i) };
        let hit = holder.guard(|| holder.geometry.intersect(args.primID, &q));
        if hit.is_some_and(|t| within(t, &q)) {
            // SAFETY: tfar = −∞ is Embree's "occluded" mark for ray i.
            unsafe { *packet.add(TFAR * n + i) = f32::NEG_INFINITY };
        }
    }
}
