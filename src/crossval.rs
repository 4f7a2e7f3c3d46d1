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
//! rays differ by a few ulps. A ray passing within that distance of a silhouette edge may
//! then hit for one and miss for the other (measured: 1 camera ray in 50,000 on the
//! 16-dragon scene, 5.7e-4 from the edge in barycentric terms). A disagreement whose
//! nearer hit lies within [`GRAZE`] = 1e-3 of its triangle's edge is counted as a graze,
//! not a mismatch; any other disagreement fails.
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

/// How close to a triangle's edge, in barycentric terms, a hit may be before a
/// disagreement about it is put down to rounding (see the module docs).
pub const GRAZE: f32 = 1e-3;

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

    for ray in &camera {
        rays.push((RayKind::Camera, *ray));
        let Some(hit) = guide.intersect(ray) else { continue };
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
    /// Disagreements where the nearer hit lies within [`GRAZE`] of a triangle's edge
    /// (allowed: see the module docs).
    pub grazes: usize,
    /// Largest relative `t` difference over rays where both hit the same primitive.
    pub worst_t: f32,
    /// A few of the rays that disagreed, for the report.
    pub examples: Vec<(RayKind, Ray, Option<Hit>, Option<Hit>)>,
}

impl Report {
    pub fn mismatches(&self) -> usize {
        self.hit_miss + self.t + self.normal + self.primitive + self.occlusion
    }
}

/// Whether two unnormalized normals point the same way (within 1e-4 in cosine) or are
/// both zero (quadrics).
fn same_normal(a: Vec3, b: Vec3) -> bool {
    match (a.try_normalize(), b.try_normalize()) {
        (Some(a), Some(b)) => a.dot(b) >= 1.0 - 1e-4,
        (a, b) => a.is_none() && b.is_none(),
    }
}

/// Whether two `t` values along `ray` agree within the tolerance.
pub fn same_t(ray: &Ray, a: f32, b: f32) -> bool {
    let scale = (ray.origin.abs().max_element() / ray.dir.length()).max(a.abs()).max(b.abs()).max(1.0);
    (a - b).abs() <= T_TOLERANCE * scale
}

/// Whether `hit` is on a triangle within [`GRAZE`] (in barycentric terms) of its edges.
fn grazes(geometry: &Geometry, hit: Option<Hit>) -> bool {
    let Some(h) = hit else { return false };
    let triangle = matches!(geometry.shapes[h.geom as usize], Shape::Mesh(_) | Shape::Instance(_));
    let [u, v] = h.uv;
    triangle && u.min(v).min(1.0 - u - v) < GRAZE
}

/// Traces every ray through `reference` and `other` (both built over `geometry`) and
/// counts disagreements.
pub fn compare(
    geometry: &Geometry,
    reference: &dyn Accel,
    other: &dyn Accel,
    rays: &[(RayKind, Ray)],
) -> Report {
    use rayon::prelude::*;
    let one = |&(kind, ray): &(RayKind, Ray)| {
        let mut r = Report { rays: 1, ..Report::default() };
        let (a, b) = (reference.intersect(&ray), other.intersect(&ray));
        let (oa, ob) = (reference.occluded(&ray), other.occluded(&ray));
        let mut bad = false;
        match (a, b) {
            (Some(x), Some(y)) if (x.geom, x.prim) == (y.geom, y.prim) => {
                let rel = (x.t - y.t).abs() / x.t.abs().max(1.0);
                r.worst_t = rel;
                if !same_t(&ray, x.t, y.t) {
                    r.t = 1;
                    bad = true;
                }
                if !same_normal(x.ng, y.ng) {
                    r.normal = 1;
                    bad = true;
                }
            }
            (Some(x), Some(y)) if same_t(&ray, x.t, y.t) => r.ties = 1,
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
        if bad && grazes(geometry, nearer) {
            return Report { rays: 1, grazes: 1, ..Report::default() };
        }
        if bad {
            r.examples.push((kind, ray, a, b));
        }
        r
    };
    rays.par_iter().map(one).reduce(Report::default, |mut x, y| {
        x.rays += y.rays;
        x.hit_miss += y.hit_miss;
        x.t += y.t;
        x.normal += y.normal;
        x.primitive += y.primitive;
        x.occlusion += y.occlusion;
        x.ties += y.ties;
        x.grazes += y.grazes;
        x.worst_t = x.worst_t.max(y.worst_t);
        x.examples.extend(y.examples);
        x.examples.truncate(5);
        x
    })
}
