//! Embree as an [`Accel`]: meshes become Embree triangle geometries; spheres and
//! cylinders become user geometries whose callbacks run ray2's own ray tests (in object
//! space); instances of a shared mesh become Embree instances of one child scene per mesh
//! (two-level: the mesh's BVH is built once). The one file that knows both ray2's
//! geometry and the Embree wrapper.

use super::{Accel, BuildMode, BuildQuality};
use crate::embree::{self, CommittedScene, Device, Quality, Query, SceneBuilder, UserGeometry};
use crate::geometry::{Geometry, PerMesh, Shape};
use crate::math::Vec3;
use crate::ray::{Hit, Ray};
use std::sync::atomic::{AtomicU64, Ordering};

pub struct EmbreeAccel {
    scene: CommittedScene,
    /// Rays refused by [`embree_accepts`] (answered as misses).
    rejected: AtomicU64,
}

/// Embree's `FLT_LARGE`: the largest magnitude its traversal accepts in a ray's origin and
/// direction (`RayK::valid()` in Embree's sources; a debug-checked Embree asserts on it).
const EMBREE_RANGE: f32 = 1.844e18;

/// Whether Embree may be handed `ray`: every origin and direction component within
/// ±[`EMBREE_RANGE`] (which also excludes NaN), `t_min` and `t_max` not NaN, and a
/// non-zero direction. The loader keeps scenes well inside this; it is the last line of
/// defence against a NaN that shading made.
fn embree_accepts(ray: &Ray) -> bool {
    let inside = |v: Vec3| v.abs().cmple(Vec3::splat(EMBREE_RANGE)).all();
    inside(ray.origin)
        && inside(ray.dir)
        && ray.dir != Vec3::ZERO
        && !ray.t_min.is_nan()
        && !ray.t_max.is_nan()
}

/// The quadrics of one shape (the sphere or the cylinder list) as one Embree user
/// geometry, one primitive each, tested by [`Shape::intersect`].
struct Quadrics(Shape);

impl UserGeometry for Quadrics {
    fn count(&self) -> u32 {
        self.0.len() as u32
    }

    fn bounds(&self, prim: u32) -> ([f32; 3], [f32; 3]) {
        let b = self.0.bounds(prim as usize);
        (b.min.to_array(), b.max.to_array())
    }

    fn intersect(&self, prim: u32, q: &Query) -> Option<f32> {
        let ray = Ray {
            origin: Vec3::from_array(q.org),
            dir: Vec3::from_array(q.dir),
            t_min: q.tnear,
            t_max: q.tfar,
        };
        self.0.intersect(prim as usize, &ray).map(|(t, ..)| t)
    }
}

fn query(ray: &Ray) -> Query {
    Query { org: ray.origin.to_array(), dir: ray.dir.to_array(), tnear: ray.t_min, tfar: ray.t_max }
}

/// Rays handed to Embree per stream call.
const STREAM: usize = 64;

/// Batches of fewer rays are traced one ray at a time: a stream's setup costs more than it
/// saves on a hit's few continuation or environment rays (glass scenes rendered markedly
/// slower with every batch a stream).
const STREAM_MIN: usize = 32;

/// What stands in a stream for a ray [`embree_accepts`] refuses: an empty interval, its
/// answer discarded.
const NO_QUERY: Query = Query { org: [0.0; 3], dir: [0.0, 0.0, 1.0], tnear: 1.0, tfar: 0.0 };

fn hit(h: embree::RawHit) -> Hit {
    Hit { t: h.t, geom: h.geom, prim: h.prim, uv: [h.u, h.v], ng: Vec3::from_array(h.ng) }
}

impl EmbreeAccel {
    /// Builds the Embree scene with `threads` build threads (default: all cores) in `mode`
    /// (fast: Embree's low quality, full: its medium; compact or not), its allocations
    /// refused beyond the memory budget; shape `i` becomes geometry id `i`.
    pub fn new(
        geometry: &Geometry,
        threads: Option<usize>,
        mode: BuildMode,
    ) -> Result<EmbreeAccel, embree::Error> {
        let config = threads.map(|n| format!("threads={n}")).unwrap_or_default();
        let quality = match mode.quality {
            BuildQuality::Fast => Quality::Low,
            BuildQuality::Full => Quality::Medium,
        };
        let device = Device::with_config(&config)?;
        device.set_memory_limit(crate::memory::budget());
        let mut builder = SceneBuilder::new(device, quality, mode.compact)?;
        // One child scene per shared mesh.
        let mut children = PerMesh::default();
        for (id, shape) in geometry.shapes.iter().enumerate() {
            if shape.is_empty() {
                continue;
            }
            let id = id as u32;
            match shape {
                Shape::Mesh(m) => {
                    builder.add_triangles(id, m.padded_positions().clone(), m.shared_triangles().clone())?
                }
                Shape::Spheres(_) | Shape::Cylinders(_) => {
                    builder.add_user(id, Box::new(Quadrics(shape.clone())))?
                }
                Shape::Instance(i) => {
                    let child = children.get_or_make(&i.mesh, |m| {
                        let mut child = builder.child()?;
                        child.add_triangles(0, m.padded_positions().clone(), m.shared_triangles().clone())?;
                        child.commit()
                    })?;
                    let m = i.transform.world_from_object;
                    let columns = [m.matrix3.x_axis, m.matrix3.y_axis, m.matrix3.z_axis, m.translation];
                    let mut xfm = [0.0; 12];
                    for (k, c) in columns.iter().enumerate() {
                        xfm[3 * k..3 * k + 3].copy_from_slice(&c.to_array());
                    }
                    builder.add_instance(id, &child, &xfm)?;
                }
            }
        }
        Ok(EmbreeAccel { scene: builder.commit()?, rejected: AtomicU64::new(0) })
    }

    /// The most memory Embree held for this structure and its build, in bytes.
    pub fn memory_peak(&self) -> u64 {
        self.scene.memory_peak()
    }

    /// The queries of up to [`STREAM`] rays, each refused one replaced by [`NO_QUERY`] (and
    /// counted), and which were accepted.
    fn stream(&self, rays: &[Ray]) -> ([Query; STREAM], [bool; STREAM]) {
        let (mut queries, mut accepted) = ([NO_QUERY; STREAM], [false; STREAM]);
        for (k, ray) in rays.iter().enumerate() {
            accepted[k] = embree_accepts(ray);
            if accepted[k] {
                queries[k] = query(ray);
            } else {
                self.rejected.fetch_add(1, Ordering::Relaxed);
            }
        }
        (queries, accepted)
    }
}

impl Accel for EmbreeAccel {
    #[inline]
    fn intersect(&self, ray: &Ray) -> Option<Hit> {
        if !embree_accepts(ray) {
            self.rejected.fetch_add(1, Ordering::Relaxed);
            return None;
        }
        self.scene.intersect(&query(ray)).map(hit)
    }

    #[inline]
    fn occluded(&self, ray: &Ray) -> bool {
        if !embree_accepts(ray) {
            self.rejected.fetch_add(1, Ordering::Relaxed);
            return false;
        }
        self.scene.occluded(&query(ray))
    }

    fn intersect_all(&self, rays: &[Ray], hits: &mut [Option<Hit>]) {
        if rays.len() < STREAM_MIN {
            for (ray, hit) in rays.iter().zip(hits) {
                *hit = self.intersect(ray);
            }
            return;
        }
        let mut raw = [None; STREAM];
        for (rays, hits) in rays.chunks(STREAM).zip(hits.chunks_mut(STREAM)) {
            let (queries, accepted) = self.stream(rays);
            self.scene.intersect_stream(&queries[..rays.len()], &mut raw[..rays.len()]);
            for (k, h) in hits.iter_mut().enumerate() {
                *h = raw[k].filter(|_| accepted[k]).map(hit);
            }
        }
    }

    fn occluded_all(&self, rays: &[Ray], blocked: &mut [bool]) {
        if rays.len() < STREAM_MIN {
            for (ray, b) in rays.iter().zip(blocked) {
                *b = self.occluded(ray);
            }
            return;
        }
        let mut raw = [false; STREAM];
        for (rays, blocked) in rays.chunks(STREAM).zip(blocked.chunks_mut(STREAM)) {
            let (queries, accepted) = self.stream(rays);
            self.scene.occluded_stream(&queries[..rays.len()], &mut raw[..rays.len()]);
            for (k, b) in blocked.iter_mut().enumerate() {
                *b = raw[k] && accepted[k];
            }
        }
    }

    fn rejected_rays(&self) -> u64 {
        self.rejected.load(Ordering::Relaxed)
    }

    fn health(&self) -> Result<(), String> {
        if self.scene.callback_panicked() {
            return Err("an Embree user-geometry callback panicked (its rays counted as misses)".into());
        }
        self.scene.check().map_err(|e| e.to_string())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rays_embree_would_abort_on_are_misses_and_counted() {
        let sphere = crate::geometry::Sphere {
            center: Vec3::ZERO,
            radius: 1.0,
            transform: crate::geometry::Transform::IDENTITY,
        };
        let shape = crate::geometry::cuboid_mesh(Vec3::splat(-1.0), Vec3::ONE).unwrap();
        let geometry = Geometry { shapes: vec![Shape::Mesh(shape), Shape::Spheres(vec![sphere])] };
        let accel = EmbreeAccel::new(&geometry, Some(1), BuildQuality::Full.into()).unwrap();
        let good = Ray::new(Vec3::new(0.0, 0.0, 5.0), -Vec3::Z);
        assert!(accel.intersect(&good).is_some() && accel.occluded(&good));
        let bad = [
            Ray::new(Vec3::new(f32::NAN, 0.0, 5.0), -Vec3::Z),
            Ray::new(Vec3::new(0.0, 0.0, 5.0), Vec3::new(0.0, f32::NAN, -1.0)),
            Ray::new(Vec3::new(0.0, 0.0, 2e18), -Vec3::Z),
            Ray::new(Vec3::new(0.0, 0.0, 5.0), Vec3::new(0.0, 0.0, -f32::INFINITY)),
            Ray::new(Vec3::new(0.0, 0.0, 5.0), Vec3::ZERO),
            Ray { t_min: f32::NAN, ..good },
            Ray { t_max: f32::NAN, ..good },
        ];
        for ray in &bad {
            assert!(accel.intersect(ray).is_none(), "{ray:?}");
            assert!(!accel.occluded(ray), "{ray:?}");
        }
        assert_eq!(accel.rejected_rays(), 2 * bad.len() as u64);
        accel.health().unwrap();
    }

    #[test]
    fn embree_holds_the_shared_arrays_after_the_scene_lets_go_of_them() {
        // A mesh and an instance of another: Embree reads both meshes' arrays in place.
        let mesh = crate::geometry::cuboid_mesh(Vec3::splat(-1.0), Vec3::ONE).unwrap();
        let placed = std::sync::Arc::new(crate::geometry::cuboid_mesh(Vec3::ZERO, Vec3::ONE).unwrap());
        let transform =
            crate::geometry::Transform::new(crate::math::Affine3A::from_translation(Vec3::X * 4.0));
        let instance = crate::geometry::Instance { mesh: placed, transform };
        let geometry = Geometry { shapes: vec![Shape::Mesh(mesh), Shape::Instance(instance)] };
        let accel = EmbreeAccel::new(&geometry, Some(1), BuildQuality::Full.into()).unwrap();
        drop(geometry);
        let hit =
            |x: f32| accel.intersect(&Ray::new(Vec3::new(x, 0.5, 5.0), -Vec3::Z)).map(|h| (h.t, h.geom));
        let (t, geom) = hit(0.0).expect("the mesh is hit");
        assert!((t - 4.0).abs() < 1e-5 && geom == 0, "{t} {geom}");
        let (t, geom) = hit(4.5).expect("the instance is hit");
        assert!((t - 4.0).abs() < 1e-5 && geom == 1, "{t} {geom}");
        assert!(accel.memory_peak() > 0, "the memory monitor counted the build");
    }
}
