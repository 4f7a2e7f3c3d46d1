//! Building, committing and querying an Embree scene.

use super::device::{Device, Error};
use super::user::{self, Holder, UserGeometry};
use super::Query;
use embree3_sys as sys;
use rayon::prelude::*;
use std::ffi::c_void;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

/// The closest hit Embree found: geometry and primitive ids, `t`, barycentrics and the
/// unnormalized geometric normal `ng` (in the hit geometry's own space: object space
/// inside an instance; what a user callback wrote for user geometry). For a hit inside
/// an instance, `geom` is the instance's id in this scene.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RawHit {
    pub t: f32,
    pub u: f32,
    pub v: f32,
    pub ng: [f32; 3],
    pub geom: u32,
    pub prim: u32,
}

/// An `RTCGeometry` this module created and has not yet attached: released on drop, so an
/// error on the way to [`SceneBuilder::attach`] (which consumes it) cannot leak it.
struct Geometry(sys::RTCGeometry);

impl Geometry {
    /// A new geometry of `kind` on `device`; Embree's error if it could not make one.
    fn new(device: &Device, kind: sys::RTCGeometryType) -> Result<Geometry, Error> {
        // SAFETY: the device is live; a null result is checked below.
        let raw = unsafe { sys::rtcNewGeometry(device.raw(), kind) };
        device.check()?;
        if raw.is_null() {
            return Err(Error {
                code: "RTC_ERROR_UNKNOWN".to_string(),
                message: "rtcNewGeometry failed".into(),
            });
        }
        Ok(Geometry(raw))
    }
}

impl Drop for Geometry {
    fn drop(&mut self) {
        // SAFETY: `self.0` is a live geometry whose one reference we own.
        unsafe { sys::rtcReleaseGeometry(self.0) };
    }
}

/// A scene being filled. Geometry ids are chosen by the caller.
pub struct SceneBuilder {
    raw: sys::RTCScene,
    // Drop releases `raw` first; then the user data its callbacks point to and the device
    // are dropped, in this order. Boxed: Embree holds pointers to each holder, which must
    // not move when the Vec grows.
    #[allow(clippy::vec_box)]
    users: Vec<Box<Holder>>,
    /// Scenes placed by instances, kept alive as long as this one.
    children: Vec<Arc<CommittedScene>>,
    /// The shared vertex and index arrays Embree reads, kept alive as long as this scene.
    owners: Vec<Box<dyn Send + Sync>>,
    /// Shared with the scenes made by `child`.
    device: Arc<Device>,
    /// Passed on to every geometry and to the scenes made by `child`.
    quality: Quality,
    /// Whether the scene (and its children) is built compact, see [`SceneBuilder::new`].
    compact: bool,
}

/// How much work Embree's build spends on the BVH.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Quality {
    /// `RTC_BUILD_QUALITY_LOW` on the scene and on each geometry: a two-level build with a
    /// Morton-code (linear) BVH per mesh: much quicker to build than the medium build on a
    /// large mesh, its rays trace somewhat slower (BENCHMARKS.md).
    Low,
    /// `RTC_BUILD_QUALITY_MEDIUM`: Embree's binned SAH build, its default.
    Medium,
}

impl Quality {
    fn raw(self) -> sys::RTCBuildQuality {
        match self {
            Quality::Low => sys::RTCBuildQuality::RTC_BUILD_QUALITY_LOW,
            Quality::Medium => sys::RTCBuildQuality::RTC_BUILD_QUALITY_MEDIUM,
        }
    }
}

/// A committed scene, safe to query from many threads at once.
pub struct CommittedScene {
    scene: SceneBuilder,
    /// A fresh intersect context, initialized once by the C shim and copied per query
    /// (Embree may write into the context during a traversal).
    context: sys::RTCIntersectContext,
}

// SAFETY: a committed Embree scene is immutable and Embree documents rtcIntersect1 /
// rtcOccluded1 as thread-safe on it; the user geometries are `Send + Sync` by their trait.
unsafe impl Send for CommittedScene {}
// SAFETY: as above.
unsafe impl Sync for CommittedScene {}

impl SceneBuilder {
    /// An empty scene on `device`, built robustly (no accuracy-reducing shortcuts) with
    /// build quality `quality`; `compact` asks for Embree's compact layout
    /// (`RTC_SCENE_FLAG_COMPACT`: leaves index the shared vertex arrays instead of copying
    /// the corners, smaller nodes), which takes much less memory and traces somewhat slower.
    pub fn new(device: Device, quality: Quality, compact: bool) -> Result<SceneBuilder, Error> {
        SceneBuilder::on(Arc::new(device), quality, compact)
    }

    fn on(device: Arc<Device>, quality: Quality, compact: bool) -> Result<SceneBuilder, Error> {
        // SAFETY: the device is live.
        let raw = unsafe { sys::rtcNewScene(device.raw()) };
        device.check()?;
        let mut flags = sys::RTCSceneFlags::RTC_SCENE_FLAG_ROBUST;
        if compact {
            flags |= sys::RTCSceneFlags::RTC_SCENE_FLAG_COMPACT;
        }
        // SAFETY: `raw` is a live scene.
        unsafe {
            sys::rtcSetSceneFlags(raw, flags);
            sys::rtcSetSceneBuildQuality(raw, quality.raw());
        }
        let (users, children, owners) = (Vec::new(), Vec::new(), Vec::new());
        Ok(SceneBuilder { raw, users, children, owners, device, quality, compact })
    }

    /// Adds a triangle mesh under geometry id `id` whose arrays Embree reads in place
    /// (shared buffers, no copy): `padded_vertices` holds each vertex's x, y, z (any plain
    /// 12-byte, 4-aligned type) and, last, one padding item, which Embree's 16-byte reads of
    /// the last vertex may touch; `triangles` holds vertex indices, each below the number of
    /// vertices (checked: Embree would read out of bounds otherwise). The scene holds both
    /// arrays until it is released; they are immutable while shared.
    pub fn add_triangles<V: bytemuck::Pod + Send + Sync>(
        &mut self,
        id: u32,
        padded_vertices: Arc<Vec<V>>,
        triangles: Arc<Vec<[u32; 3]>>,
    ) -> Result<(), Error> {
        const { assert!(std::mem::size_of::<V>() == 12 && std::mem::align_of::<V>() == 4) };
        let invalid = |message: String| Error { code: "RTC_ERROR_INVALID_ARGUMENT".to_string(), message };
        let count = padded_vertices
            .len()
            .checked_sub(1)
            .ok_or_else(|| invalid(format!("geometry {id}: no padding item after the vertices")))?;
        let indices: &[u32] = bytemuck::cast_slice(&triangles[..]);
        let largest = indices.par_chunks(1 << 16).map(|c| c.iter().copied().max().unwrap_or(0)).max();
        if let Some(bad) = largest.filter(|&k| k as usize >= count) {
            return Err(invalid(format!(
                "geometry {id}: vertex index {bad} out of range ({count} vertices)"
            )));
        }
        let geom = Geometry::new(&self.device, sys::RTCGeometryType::RTC_GEOMETRY_TYPE_TRIANGLE)?;
        // SAFETY: `geom` is live; the vertex array holds `count` items of 12 bytes and one
        // more (so the 16-byte read of the last vertex stays inside it), the index array
        // `triangles.len()` triples of in-range indices (checked above); both are 4-byte
        // aligned, and `owners` keeps them alive and unmoved (an `Arc<Vec>` is immutable)
        // until the Embree scene is released (`Drop` releases it before the fields drop).
        unsafe {
            sys::rtcSetSharedGeometryBuffer(
                geom.0,
                sys::RTCBufferType::RTC_BUFFER_TYPE_VERTEX,
                0,
                sys::RTCFormat::RTC_FORMAT_FLOAT3,
                padded_vertices.as_ptr() as *const c_void,
                0,
                12,
                count,
            );
            sys::rtcSetSharedGeometryBuffer(
                geom.0,
                sys::RTCBufferType::RTC_BUFFER_TYPE_INDEX,
                0,
                sys::RTCFormat::RTC_FORMAT_UINT3,
                triangles.as_ptr() as *const c_void,
                0,
                12,
                triangles.len(),
            );
        }
        self.device.check()?;
        self.owners.push(Box::new((padded_vertices, triangles)));
        self.attach(geom, id)
    }

    /// Adds a user geometry under id `id`; its callbacks run during traversal.
    pub fn add_user(&mut self, id: u32, geometry: Box<dyn UserGeometry>) -> Result<(), Error> {
        let count = geometry.count();
        let holder = Box::new(Holder { geometry, panicked: AtomicBool::new(false) });
        let geom = Geometry::new(&self.device, sys::RTCGeometryType::RTC_GEOMETRY_TYPE_USER)?;
        // SAFETY: `geom` is live; the user pointer is the boxed holder, which the scene
        // keeps (in `users`) until after the Embree scene is released.
        unsafe {
            sys::rtcSetGeometryUserPrimitiveCount(geom.0, count);
            sys::rtcSetGeometryUserData(geom.0, &*holder as *const Holder as *mut c_void);
            sys::rtcSetGeometryBoundsFunction(geom.0, Some(user::bounds), std::ptr::null_mut());
            sys::rtcSetGeometryIntersectFunction(geom.0, Some(user::intersect));
            sys::rtcSetGeometryOccludedFunction(geom.0, Some(user::occluded));
        }
        self.device.check()?;
        self.users.push(holder);
        self.attach(geom, id)
    }

    /// Adds an instance of `child` under id `id`, placed by `transform`: the 3×4
    /// object-to-world matrix in column-major order (three axis columns, then the
    /// translation). `child` must come from the same device (`SceneBuilder::child`): one
    /// from another device is refused (Embree does not support instancing across devices).
    pub fn add_instance(
        &mut self,
        id: u32,
        child: &Arc<CommittedScene>,
        transform: &[f32; 12],
    ) -> Result<(), Error> {
        if !Arc::ptr_eq(&child.scene.device, &self.device) {
            let message = "an instanced scene must come from the same Embree device".to_string();
            return Err(Error { code: "RTC_ERROR_INVALID_ARGUMENT".to_string(), message });
        }
        let geom = Geometry::new(&self.device, sys::RTCGeometryType::RTC_GEOMETRY_TYPE_INSTANCE)?;
        // SAFETY: `geom` and the child scene are live; the child is kept alive in
        // `children` for as long as this scene; `transform` holds the 12 floats the
        // format names.
        unsafe {
            sys::rtcSetGeometryInstancedScene(geom.0, child.scene.raw);
            sys::rtcSetGeometryTransform(
                geom.0,
                0,
                sys::RTCFormat::RTC_FORMAT_FLOAT3X4_COLUMN_MAJOR,
                transform.as_ptr() as *const c_void,
            );
        }
        self.device.check()?;
        self.children.push(Arc::clone(child));
        self.attach(geom, id)
    }

    /// A new, empty scene on the same device with the same build quality and layout (for instancing
    /// into this one).
    pub fn child(&self) -> Result<SceneBuilder, Error> {
        SceneBuilder::on(Arc::clone(&self.device), self.quality, self.compact)
    }

    /// Commits `geom` (with this scene's build quality) and attaches it under `id`; the
    /// scene keeps its own reference and ours is released when `geom` drops at the end,
    /// whatever happened.
    fn attach(&mut self, geom: Geometry, id: u32) -> Result<(), Error> {
        // SAFETY: `geom` and the scene are live.
        unsafe {
            sys::rtcSetGeometryBuildQuality(geom.0, self.quality.raw());
            sys::rtcCommitGeometry(geom.0);
            sys::rtcAttachGeometryByID(self.raw, geom.0, id);
        }
        self.device.check()
    }

    /// Builds the acceleration structure.
    pub fn commit(self) -> Result<CommittedScene, Error> {
        // SAFETY: the scene is live and fully filled.
        unsafe { sys::rtcCommitScene(self.raw) };
        self.device.check()?;
        Ok(CommittedScene { scene: self, context: context() })
    }
}

impl Drop for SceneBuilder {
    fn drop(&mut self) {
        // SAFETY: releasing our reference once; a committed scene is dropped only when no
        // query runs (drop takes it by value).
        unsafe { sys::rtcReleaseScene(self.raw) };
    }
}

/// A fresh intersect context.
fn context() -> sys::RTCIntersectContext {
    let mut ctx = sys::RTCIntersectContext::default();
    // SAFETY: the shim fills the struct exactly as the header's inline function would.
    unsafe { sys::ray2_shim_init_intersect_context(&mut ctx) };
    ctx
}

fn ray(q: &Query) -> sys::RTCRay {
    sys::RTCRay {
        org_x: q.org[0],
        org_y: q.org[1],
        org_z: q.org[2],
        tnear: q.tnear,
        dir_x: q.dir[0],
        dir_y: q.dir[1],
        dir_z: q.dir[2],
        time: 0.0,
        tfar: q.tfar,
        mask: u32::MAX,
        id: 0,
        flags: 0,
    }
}

/// Rays per `rtcIntersect1M` / `rtcOccluded1M` call (on the stack: 5 KiB of ray-hits).
const STREAM: usize = 64;

/// A ray-hit for `q` with no hit yet.
fn ray_hit(q: &Query) -> sys::RTCRayHit {
    sys::RTCRayHit {
        ray: ray(q),
        hit: sys::RTCHit {
            geomID: sys::RTC_INVALID_GEOMETRY_ID,
            instID: [sys::RTC_INVALID_GEOMETRY_ID],
            ..Default::default()
        },
    }
}

/// The hit a traced ray-hit holds, if any. For a hit inside an instance, `geom` is the
/// instance's id in this scene.
fn raw_hit(rh: &sys::RTCRayHit) -> Option<RawHit> {
    let instance = rh.hit.instID[0];
    let geom = if instance != sys::RTC_INVALID_GEOMETRY_ID { instance } else { rh.hit.geomID };
    (rh.hit.geomID != sys::RTC_INVALID_GEOMETRY_ID).then_some(RawHit {
        t: rh.ray.tfar,
        u: rh.hit.u,
        v: rh.hit.v,
        ng: [rh.hit.Ng_x, rh.hit.Ng_y, rh.hit.Ng_z],
        geom,
        prim: rh.hit.primID,
    })
}

impl CommittedScene {
    /// The closest hit along `q`.
    pub fn intersect(&self, q: &Query) -> Option<RawHit> {
        let mut rh = ray_hit(q);
        let mut ctx = self.context;
        // SAFETY: the scene is committed; `ctx` and `rh` are valid for the call.
        unsafe { sys::rtcIntersect1(self.scene.raw, &mut ctx, &mut rh) };
        raw_hit(&rh)
    }

    /// Whether anything lies along `q` within `[tnear, tfar]`.
    pub fn occluded(&self, q: &Query) -> bool {
        let mut r = ray(q);
        let mut ctx = self.context;
        // SAFETY: as in `intersect`.
        unsafe { sys::rtcOccluded1(self.scene.raw, &mut ctx, &mut r) };
        r.tfar == f32::NEG_INFINITY
    }

    /// The closest hits along `queries`, into `hits` (as long): ray streams
    /// (`rtcIntersect1M`), exactly `intersect`'s answers.
    pub fn intersect_stream(&self, queries: &[Query], hits: &mut [Option<RawHit>]) {
        self.stream(queries, hits, ray_hit, raw_hit, |ctx, rays| {
            // SAFETY: the scene is committed; `rays` is a slice of initialized ray-hits laid
            // out with the given stride; `ctx` is valid for the call.
            unsafe {
                sys::rtcIntersect1M(
                    self.scene.raw,
                    ctx,
                    rays.as_mut_ptr(),
                    rays.len() as u32,
                    std::mem::size_of::<sys::RTCRayHit>(),
                )
            }
        });
    }

    /// Whether anything lies along each of `queries`, into `blocked` (as long): ray
    /// streams (`rtcOccluded1M`), exactly `occluded`'s answers.
    pub fn occluded_stream(&self, queries: &[Query], blocked: &mut [bool]) {
        self.stream(
            queries,
            blocked,
            ray,
            |r| r.tfar == f32::NEG_INFINITY,
            |ctx, rays| {
                // SAFETY: as in `intersect_stream`, with rays.
                unsafe {
                    sys::rtcOccluded1M(
                        self.scene.raw,
                        ctx,
                        rays.as_mut_ptr(),
                        rays.len() as u32,
                        std::mem::size_of::<sys::RTCRay>(),
                    )
                }
            },
        );
    }

    /// Answers `queries` into `out` (as long) [`STREAM`] at a time: `make` builds each
    /// Embree ray, `trace` traces a filled slice of them, `read` takes each answer.
    fn stream<R: Copy + Default, T>(
        &self,
        queries: &[Query],
        out: &mut [T],
        make: impl Fn(&Query) -> R,
        read: impl Fn(&R) -> T,
        trace: impl Fn(&mut sys::RTCIntersectContext, &mut [R]),
    ) {
        assert_eq!(queries.len(), out.len(), "one answer slot per query");
        let mut rays = [R::default(); STREAM];
        for (queries, out) in queries.chunks(STREAM).zip(out.chunks_mut(STREAM)) {
            let rays = &mut rays[..queries.len()];
            for (r, q) in rays.iter_mut().zip(queries) {
                *r = make(q);
            }
            trace(&mut self.stream_context(), rays);
            for (o, r) in out.iter_mut().zip(rays.iter()) {
                *o = read(r);
            }
        }
    }

    /// A fresh context for a stream. Deliberately *not* `RTC_INTERSECT_CONTEXT_FLAG_COHERENT`:
    /// with it, Embree 3.13's stream traversal answered ties between coincident surfaces
    /// differently from `rtcIntersect1` (images would change) and took over a minute instead
    /// of a second on the glass bunny (camera rays into instances). Incoherent streams give
    /// exactly `rtcIntersect1`'s answers (tested) and still save the per-call overhead.
    fn stream_context(&self) -> sys::RTCIntersectContext {
        let mut ctx = self.context;
        ctx.flags = sys::RTCIntersectContextFlags::RTC_INTERSECT_CONTEXT_FLAG_INCOHERENT;
        ctx
    }

    /// Whether a user-geometry callback panicked (its ray then counted as a miss).
    pub fn callback_panicked(&self) -> bool {
        self.scene.users.iter().any(|h| h.panicked.load(Ordering::Relaxed))
    }

    /// The first error Embree reported since the last check.
    pub fn check(&self) -> Result<(), Error> {
        self.scene.device.check()
    }

    /// The most memory Embree held for this scene's device, in bytes (see
    /// [`Device::memory_peak`]).
    pub fn memory_peak(&self) -> u64 {
        self.scene.device.memory_peak()
    }
}
