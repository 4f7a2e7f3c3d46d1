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
