//! Cross-validation of accelerators: the same rays through several of them, every answer
//! compared (`ray2 crossval`).
//!
//! Ray sets: camera rays through random image points; random rays through the scene's
//! bounds; and the secondary rays of a render — from each camera hit a mirror ray and a
//! shadow ray to every light — started the way the renderer starts them.
//!
//! Agreement: both hit or both miss; the `t` values agree within
//! `T_TOLERANCE·max(1, |t|, ‖o‖∞/‖d‖)`; the same geometry and primitive, unless both `t`
//! agree (a tie: the ray meets a shared edge, or two surfaces at one point); and
//! `occluded` answers the same.
//!
//! Grazing hits: an instanced mesh is intersected in object space, and Embree and ray2
//! each invert the instance transform in their own `f32` arithmetic, so the object-space
//! rays differ by a few ulps; and the two triangle tests round differently at an edge. A
//! ray passing within that distance of a silhouette edge may then hit for one and miss for
//! the other. A disagreement whose nearer hit lies within [`GRAZE_ULPS`] = 32 ulps of the
//! coordinates there (`ε·(‖o‖∞ + ‖t·d‖∞)`, in the mesh's space) from its triangle's edge
//! is counted as a graze, not a mismatch; any other disagreement fails. Measured on
//! 10⁷ rays of the 16-dragon scene: 7 grazes, all within 4.6 ulps. (An earlier rule in
//! barycentric terms, `min(bᵢ) < 10⁻³`, called three of them mismatches: on a thin
//! triangle a few ulps are a large barycentric distance.)
//!
//! Normals are compared by direction, within a tolerance scaled by how well the triangle
//! determines its normal from where the ray starts (`same_normal`).
//!
//! The tolerance: both sides compute `t` in `f32` with different formulas (Embree's vs
//! ray2's watertight test with a plane-equation `t`). Each places the hit to within a
//! few ulps of the coordinates involved — the origin's as much as the hit's — so `t`
//! carries an absolute error of about `ε·max(‖o‖, ‖p‖)/‖d‖`, growing like `1/cos θ` at
//! grazing angles. On the conformance scenes the worst relative difference measured is
//! 1e-5 (ray2/overlap, 100k rays of each kind); `T_TOLERANCE` = 1e-4 of that scale leaves
//! a margin of 10, while a wrong primitive is off by far more. (An earlier ray2 that took
//! `t` from the sheared edge functions was off by up to 6e-5 at ‖o‖ ≈ 1 and produced
//! false self-hits; this comparison found it.)

use crate::accel::Accel;
use crate::geometry::{Geometry, Shape};
use crate::math::{Vec2, Vec3};
use crate::ray::{Hit, Ray};
use crate::render::shadow_ray;
use crate::scene::Scene;
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64Mcg;

/// Relative tolerance on `t` (see the module docs).
pub const T_TOLERANCE: f32 = 1e-4;

/// Where a ray came from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RayKind {
    Camera,
    Random,
    Secondary,
    Shadow,
}

impl RayKind {
    pub const ALL: [RayKind; 4] = [RayKind::Camera, RayKind::Random, RayKind::Secondary, RayKind::Shadow];
}

/// A ray from a uniformly random point of the box `[lo, hi]` in a uniformly random
/// direction.
pub fn random_ray(rng: &mut Pcg64Mcg, lo: Vec3, hi: Vec3) -> Ray {
    let origin =
        Vec3::new(rng.gen_range(lo.x..=hi.x), rng.gen_range(lo.y..=hi.y), rng.gen_range(lo.z..=hi.z));
    let z: f32 = rng.gen_range(-1.0..=1.0);
    let phi: f32 = rng.gen_range(0.0..std::f32::consts::TAU);
    let r = (1.0 - z * z).max(0.0).sqrt();
    Ray::new(origin, Vec3::new(r * phi.cos(), r * phi.sin(), z))
}

/// About `n` rays of each kind, reproducible from `seed`. Secondary and shadow rays start
/// at the hits `guide` finds for the camera rays.
/// Fails only when their memory cannot be had.
pub fn ray_sets(
    scene: &Scene,
    guide: &dyn Accel,
    n: usize,
    seed: u64,
) -> Result<Vec<(RayKind, Ray)>, String> {
    let mut rng = Pcg64Mcg::seed_from_u64(seed);
    let per_camera_ray = 2 + scene.lights.len();
    let total = n.checked_mul(per_camera_ray + 1).ok_or("too many rays")?;
    let mut rays = crate::memory::try_with_capacity(total, "the ray set")?;
    let mut camera = crate::memory::try_with_capacity(n, "the camera rays")?;
    camera.extend((0..n).map(|_| scene.camera.ray(rng.gen(), rng.gen())));
    let bounds = scene.geometry.bounds();
    let (lo, hi) = if bounds.min.cmple(bounds.max).all() {
        let pad = (bounds.max - bounds.min) * 0.1 + 1e-3;
        (bounds.min - pad, bounds.max + pad)
    } else {
        (Vec3::splat(-1.0), Vec3::splat(1.0))
    };
    for _ in 0..n {
        rays.push((RayKind::Random, random_ray(&mut rng, lo, hi)));
    }

    let hits: Vec<Option<Hit>> = {
        use rayon::prelude::*;
        let mut hits = crate::memory::try_with_capacity(n, "the camera rays' hits")?;
        camera.par_iter().map(|ray| guide.intersect(ray)).collect_into_vec(&mut hits);
        hits
    };
    for (ray, hit) in camera.iter().zip(hits) {
        rays.push((RayKind::Camera, *ray));
        let Some(hit) = hit else { continue };
        let sp = scene.surface_point(ray, &hit);
        let wo = -ray.dir.normalize();
        let mirror = crate::math::reflect(wo, sp.n);
        rays.push((RayKind::Secondary, Ray::new(sp.spawn_origin(mirror), mirror)));
        for light in &scene.lights {
            let s = light.sample(sp.p, Vec2::splat(0.5));
            rays.push((RayKind::Shadow, shadow_ray(&sp, s.wi, s.distance)));
        }
    }
    Ok(rays)
}

/// Disagreements between an accelerator and the reference.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Report {
    pub rays: usize,
    /// One hit, the other missed.
    pub hit_miss: usize,
    /// Same primitive, `t` beyond the tolerance.
    pub t: usize,
    /// Same primitive, geometric normals (`Hit::ng`) in different directions.
    pub normal: usize,
    /// A different primitive at a different `t`.
    pub primitive: usize,
    /// `occluded` disagreed (with the reference, or with its own `intersect`).
    pub occlusion: usize,
    /// Different primitives at the same `t` (allowed).
    pub ties: usize,
    /// Rays a side answered in a batch ([`Accel::intersect_all`], [`Accel::occluded_all`]:
    /// runs of [`BATCH`] consecutive rays) otherwise than alone ([`batch_report`]).
    pub batch: usize,
    /// Disagreements where the nearer hit lies within [`GRAZE_ULPS`] of a triangle's
    /// edge (allowed: see the module docs).
    pub grazes: usize,
    /// Largest relative `t` difference over rays where both hit the same primitive.
    pub worst_t: f32,
    /// A few of the rays that disagreed, for the report.
    pub examples: Vec<(RayKind, Ray, Option<Hit>, Option<Hit>)>,
}

impl Report {
    pub fn mismatches(&self) -> usize {
        self.hit_miss + self.t + self.normal + self.primitive + self.occlusion + self.batch
    }
}

/// How many ulps of direction the two sides' geometric normals may differ by, per unit of
/// the triangle's conditioning (see [`same_normal`]). Measured between Embree and ray2 on
/// 1.45·10⁶ rays of the dragon scenes: at most 0.76.
const NORMAL_ULPS: f32 = 8.0;

/// The conditioning of the normal of `hit`'s triangle as `ray` sees it:
/// `κ = ℓ·max(ℓ, D)/‖(p1 − p0) × (p2 − p0)‖`, with `ℓ` its longest edge and `D` the
/// farthest corner's distance from the ray's origin (in the mesh's own space), computed in
/// `f64`. An implementation that takes the corners relative to the origin first (Embree's
/// robust test does) rounds each edge by about `ε·D`, which turns the normal by about
/// `ε·κ`; without that step `ℓ² / ‖n‖` (`1/sin` of the smallest angle, up to 2) remains.
/// 1 for quadrics, whose normal is not compared; `∞` for a triangle of zero area.
fn conditioning(geometry: &Geometry, ray: &Ray, hit: &Hit) -> f32 {
    let Some((corners, r)) = triangle_of(geometry, ray, hit) else { return 1.0 };
    let [a, b, c] = corners.map(|p| p.as_dvec3());
    let o = r.origin.as_dvec3();
    let longest = [b - a, c - b, a - c].iter().map(|e| e.length()).fold(0.0, f64::max);
    let far = [a, b, c].iter().map(|p| (*p - o).length()).fold(longest, f64::max);
    (longest * far / (b - a).cross(c - a).length()) as f32
}

/// Whether two unnormalized normals point the same way or are both zero (quadrics).
/// Each side computes a triangle's normal by its own formula in `f32`, which places its
/// direction to within a few ulps times the triangle's conditioning `κ`: for a sliver
/// triangle (the dragon has some with normals of length 1e-9) the two directions differ
/// by degrees while `t` and the primitive agree. So the angle between them may reach
/// `max(0.0141, NORMAL_ULPS·ε·κ)` radians (0.0141: the `1 − cos θ = 10⁻⁴` of a
/// well-shaped triangle); `kappa` is asked for only beyond 0.0141.
fn same_normal(a: Vec3, b: Vec3, kappa: impl FnOnce() -> f32) -> bool {
    match (a.try_normalize(), b.try_normalize()) {
        (Some(a), Some(b)) => {
            let angle = a.cross(b).length().atan2(a.dot(b));
            angle <= 0.0141 || angle <= NORMAL_ULPS * f32::EPSILON * kappa()
        }
        (a, b) => a.is_none() && b.is_none(),
    }
}

/// Whether two `t` values along `ray` agree within the tolerance.
pub fn same_t(ray: &Ray, a: f32, b: f32) -> bool {
    let scale = (ray.origin.abs().max_element() / ray.dir.length()).max(a.abs()).max(b.abs()).max(1.0);
    (a - b).abs() <= T_TOLERANCE * scale
}

/// How far from its triangle's nearest edge a hit may lie, in ulps of the coordinates
/// around it, before a disagreement about it is put down to rounding (see the module
/// docs).
pub const GRAZE_ULPS: f32 = 32.0;

/// The triangle of `hit` in the mesh's own space and `ray` taken there.
fn triangle_of(geometry: &Geometry, ray: &Ray, hit: &Hit) -> Option<([Vec3; 3], Ray)> {
    match &geometry.shapes[hit.geom as usize] {
        Shape::Mesh(m) => Some((m.corners(hit.prim as usize), *ray)),
        Shape::Instance(i) => Some((i.mesh.corners(hit.prim as usize), i.transform.object_ray(ray))),
        _ => None,
    }
}

/// How far `hit` lies from its triangle's nearest edge, in units of the rounding of the
/// coordinates there (`ε·(‖o‖∞ + ‖t·d‖∞)`, the ray in the mesh's space): the distance to
/// the edge opposite corner `i` is its barycentric weight times the altitude over that
/// edge, `bᵢ·‖n‖/‖eᵢ‖`. `∞` for quadrics.
fn edge_ulps(geometry: &Geometry, ray: &Ray, hit: &Hit) -> f32 {
    let Some(([a, b, c], r)) = triangle_of(geometry, ray, hit) else { return f32::INFINITY };
    let [u, v] = hit.uv;
    let n = (b - a).cross(c - a).length();
    let distance = [(1.0 - u - v, c - b), (u, a - c), (v, b - a)]
        .iter()
        .map(|(w, e)| w.abs() * n / e.length())
        .fold(f32::INFINITY, f32::min);
    let scale = r.origin.abs().max_element() + (hit.t * r.dir).abs().max_element();
    distance / (f32::EPSILON * scale)
}

/// Traces every ray through `reference` and `other` (both built over `geometry`) and
/// counts disagreements; `batch` counts those between each side's answers in batches and
/// alone (as [`batch_report`] judges them).
pub fn compare(
    geometry: &Geometry,
    reference: &dyn Accel,
    other: &dyn Accel,
    rays: &[(RayKind, Ray)],
) -> Report {
    use rayon::prelude::*;
    rays.par_chunks(BATCH)
        .map(|chunk| {
            let (ra, rb) = (Batched::of(reference, chunk), Batched::of(other, chunk));
            let one = |(k, &(kind, ray)): (usize, &(RayKind, Ray))| {
                let (a, b) = (alone(reference, &ray), alone(other, &ray));
                let batch = judge(geometry, kind, &ray, a, ra.answer(k)).mismatches()
                    + judge(geometry, kind, &ray, b, rb.answer(k)).mismatches();
                Report { batch, ..judge(geometry, kind, &ray, a, b) }
            };
            chunk.iter().enumerate().map(one).fold(Report::default(), Report::add)
        })
        .reduce(Report::default, Report::add)
}

/// `accel`'s answers to `ray` alone: closest hit, occlusion.
fn alone(accel: &dyn Accel, ray: &Ray) -> (Option<Hit>, bool) {
    (accel.intersect(ray), accel.occluded(ray))
}

/// An accelerator's answers to a chunk of at most [`BATCH`] rays traced as one batch
/// ([`Accel::intersect_all`], [`Accel::occluded_all`]).
struct Batched {
    hits: [Option<Hit>; BATCH],
    blocked: [bool; BATCH],
}

impl Batched {
    fn of(accel: &dyn Accel, chunk: &[(RayKind, Ray)]) -> Batched {
        let rays: arrayvec::ArrayVec<Ray, BATCH> = chunk.iter().map(|(_, r)| *r).collect();
        let mut b = Batched { hits: [None; BATCH], blocked: [false; BATCH] };
        accel.intersect_all(&rays, &mut b.hits[..rays.len()]);
        accel.occluded_all(&rays, &mut b.blocked[..rays.len()]);
        b
    }

    fn answer(&self, k: usize) -> (Option<Hit>, bool) {
        (self.hits[k], self.blocked[k])
    }
}

/// One ray's report: the reference's answers `(a, oa)` (closest hit, occlusion) against the
/// other's `(b, ob)`.
fn judge(
    geometry: &Geometry,
    kind: RayKind,
    ray: &Ray,
    (a, oa): (Option<Hit>, bool),
    (b, ob): (Option<Hit>, bool),
) -> Report {
    let mut r = Report { rays: 1, ..Report::default() };
    let mut bad = false;
    match (a, b) {
        (Some(x), Some(y)) if (x.geom, x.prim) == (y.geom, y.prim) => {
            let rel = (x.t - y.t).abs() / x.t.abs().max(1.0);
            r.worst_t = rel;
            if !same_t(ray, x.t, y.t) {
                r.t = 1;
                bad = true;
            }
            if !same_normal(x.ng, y.ng, || conditioning(geometry, ray, &x)) {
                r.normal = 1;
                bad = true;
            }
        }
        (Some(x), Some(y)) if same_t(ray, x.t, y.t) => r.ties = 1,
        (Some(_), Some(_)) => {
            r.primitive = 1;
            bad = true;
        }
        (None, None) => {}
        _ => {
            r.hit_miss = 1;
            bad = true;
        }
    }
    if oa != ob || ob != b.is_some() {
        r.occlusion = 1;
        bad = true;
    }
    let nearer = match (a, b) {
        (Some(x), Some(y)) => Some(if x.t <= y.t { x } else { y }),
        (x, y) => x.or(y),
    };
    if bad && nearer.is_some_and(|h| edge_ulps(geometry, ray, &h) <= GRAZE_ULPS) {
        return Report { rays: 1, grazes: 1, ..Report::default() };
    }
    if bad {
        r.examples.push((kind, *ray, a, b));
    }
    r
}

impl Report {
    /// The reports of two sets of rays as one.
    fn add(mut self, y: Report) -> Report {
        self.rays += y.rays;
        self.hit_miss += y.hit_miss;
        self.t += y.t;
        self.normal += y.normal;
        self.primitive += y.primitive;
        self.occlusion += y.occlusion;
        self.batch += y.batch;
        self.ties += y.ties;
        self.grazes += y.grazes;
        self.worst_t = self.worst_t.max(y.worst_t);
        self.examples.extend(y.examples);
        self.examples.truncate(5);
        self
    }
}

/// The rays of a batch in [`compare`] and [`batch_report`].
pub const BATCH: usize = 64;

/// `accel`'s answers to `rays` in batches of [`BATCH`] consecutive rays
/// ([`Accel::intersect_all`], [`Accel::occluded_all`]) against its answers one by one, as
/// [`compare`] judges two accelerators: the BVH's packets may break ties otherwise, and
/// decide otherwise where rounding puts a hit at its leaf's box boundary.
pub fn batch_report(geometry: &Geometry, accel: &dyn Accel, rays: &[(RayKind, Ray)]) -> Report {
    use rayon::prelude::*;
    rays.par_chunks(BATCH)
        .map(|chunk| {
            let batched = Batched::of(accel, chunk);
            let one = |(k, &(kind, ray)): (usize, &(RayKind, Ray))| {
                judge(geometry, kind, &ray, alone(accel, &ray), batched.answer(k))
            };
            chunk.iter().enumerate().map(one).fold(Report::default(), Report::add)
        })
        .reduce(Report::default, Report::add)
}
