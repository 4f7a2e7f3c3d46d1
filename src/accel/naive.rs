//! The naive accelerator (`NaiveAccelStruct`): every ray tests every primitive. Slow on
//! purpose and obviously right, it is the oracle the others are checked against.
//!
//! A mesh's triangles are tested four at a time in index order, one call of the same
//! four-wide watertight test the BVH's leaves use (each lane answers exactly as its
//! triangle alone), from corners copied into those lanes once (36 bytes per triangle);
//! an instance's ray is moved to object space once per instance.

use super::Accel;
use crate::geometry::{Geometry, Shape, TriangleRay, Triangles4};
use crate::math::Vec3;
use crate::ray::{Hit, Ray};

/// What one ray's test against one primitive costs the scan, about: 4.8 ns a test on one
/// thread, measured as CPU time over rays × primitives (the bunny scene at 96×54, 139,334
/// triangles, AMD EPYC, AVX2), rounded down so an estimate from it errs short.
const SECONDS_PER_TEST: f64 = 4e-9;

/// Above this many seconds of estimated scan, `render` warns before it starts.
const WARN_ABOVE_SECONDS: f64 = 10.0;

/// A warning for a naive scan of `camera_rays` over `primitives` on `threads` threads
/// whose camera rays alone would take more than [`WARN_ABOVE_SECONDS`]: their count ×
/// `primitives` × [`SECONDS_PER_TEST`] / `threads` (shadow and secondary rays come on top).
pub fn slow_scan_warning(primitives: usize, camera_rays: u64, threads: usize) -> Option<String> {
    let seconds = camera_rays as f64 * primitives as f64 * SECONDS_PER_TEST / threads.max(1) as f64;
    (seconds > WARN_ABOVE_SECONDS).then(|| {
        format!(
            "the naive scan tests every ray against all {primitives} primitives: its {camera_rays} camera rays alone take about {} on {threads} threads, shadow and secondary rays more (--accel bvh or embree takes a fraction of a second)",
            about(seconds)
        )
    })
}

/// `seconds` in the unit a person would say it in: seconds, minutes, hours or days.
fn about(seconds: f64) -> String {
    match seconds {
        s if s < 120.0 => format!("{s:.0} s"),
        s if s < 7200.0 => format!("{:.0} minutes", s / 60.0),
        s if s < 172_800.0 => format!("{:.0} hours", s / 3600.0),
        s => format!("{:.0} days", s / 86_400.0),
    }
}

pub struct Naive {
    geometry: Geometry,
    /// Per shape, a mesh's (or an instance's mesh's) triangles in lanes of four, in index
    /// order: triangle `4k + l` is lane `l` of entry `k`. Empty for quadrics.
    lanes: Vec<Vec<Triangles4>>,
}

impl Naive {
    /// The scan over `geometry`; fails only when the lanes' memory cannot be had.
    pub fn new(geometry: Geometry) -> Result<Naive, String> {
        let mut lanes = crate::memory::try_with_capacity(geometry.shapes.len(), "the naive scan")?;
        for shape in &geometry.shapes {
            let mesh = match shape {
                Shape::Mesh(m) => Some(m),
                Shape::Instance(i) => Some(&*i.mesh),
                Shape::Spheres(_) | Shape::Cylinders(_) => None,
            };
            let n = mesh.map_or(0, |m| m.triangles().len().div_ceil(4));
            let mut shape_lanes = crate::memory::try_with_capacity(n, "the naive scan's triangles")?;
            shape_lanes.extend(mesh.iter().flat_map(|m| (0..n).map(|k| m.corners4(4 * k))));
            lanes.push(shape_lanes);
        }
        Ok(Naive { geometry, lanes })
    }

    /// The lanes of shape `g` (a mesh or an instance) and the ray to test them with.
    fn triangles(&self, g: usize, ray: &Ray) -> Option<(&[Triangles4], TriangleRay)> {
        match &self.geometry.shapes[g] {
            Shape::Mesh(_) => Some((&self.lanes[g], TriangleRay::new(ray))),
            Shape::Instance(i) => Some((&self.lanes[g], TriangleRay::new(&i.transform.object_ray(ray)))),
            Shape::Spheres(_) | Shape::Cylinders(_) => None,
        }
    }
}

impl Accel for Naive {
    /// The nearest hit; of hits at equal `t` the last primitive tested (the later shape,
    /// the higher index) wins.
    fn intersect(&self, ray: &Ray) -> Option<Hit> {
        let mut ray = *ray;
        let mut best = None;
        for (g, shape) in self.geometry.shapes.iter().enumerate() {
            let mut found = |ray: &mut Ray, p: usize, (t, uv, ng): (f32, [f32; 2], Vec3)| {
                ray.t_max = t;
                best = Some(Hit { t, geom: g as u32, prim: p as u32, uv, ng });
            };
            let Some((lanes, mut tri)) = self.triangles(g, &ray) else {
                for p in 0..shape.len() {
                    if let Some(hit) = shape.intersect(p, &ray) {
                        found(&mut ray, p, hit);
                    }
                }
                continue;
            };
            for (k, four) in lanes.iter().enumerate() {
                let hits = tri.intersect4(four);
                // The last lane of the nearest `t` (not `Hits4::nearest`, the first): as
                // when the triangles are tested one at a time, in index order.
                let mut mask = hits.mask;
                let mut nearest: Option<usize> = None;
                while mask != 0 {
                    let l = mask.trailing_zeros() as usize;
                    mask &= mask - 1;
                    if nearest.is_none_or(|b| hits.t[l] <= hits.t[b]) {
                        nearest = Some(l);
                    }
                }
                if let Some(l) = nearest {
                    let hit = hits.lane(l);
                    tri.set_t_max(hit.0);
                    found(&mut ray, 4 * k + l, hit);
                }
            }
        }
        best
    }

    fn occluded(&self, ray: &Ray) -> bool {
        self.geometry.shapes.iter().enumerate().any(|(g, shape)| match self.triangles(g, ray) {
            Some((lanes, tri)) => lanes.iter().any(|four| tri.intersect4(four).mask != 0),
            None => (0..shape.len()).any(|p| shape.intersect(p, ray).is_some()),
        })
    }
}
