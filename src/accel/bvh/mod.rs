//! The in-house bounding volume hierarchy over all primitives of a scene.
//!
//! Built by binned SAH as a binary tree ([`build`]) and collapsed into 4-wide nodes
//! ([`wide`], 128 bytes, child boxes in SoA form). Triangles are copied into leaf order
//! (three corners each, 36 bytes); spheres and cylinders keep their object-space
//! definition and are tested by the same code as Embree's user callbacks. Traversal
//! slab-tests the four child boxes of a node at once (glam's `Vec4`, SSE on x86-64),
//! visits the hit children nearest first from a fixed stack and, for shadow rays, stops
//! at the first hit.

mod build;
mod wide;

use super::Accel;
use crate::geometry::{Aabb, Cylinder, Geometry, Mesh, Shape, Sphere, Transform, TriangleRay};
use crate::math::{BVec4A, Vec3, Vec4};
use crate::memory::{try_grow, try_with_capacity};
use crate::ray::{Hit, Ray};
use arrayvec::ArrayVec;
use std::collections::HashMap;
use std::sync::Arc;
use wide::Node;
use wide::{leaf_range, EMPTY, LEAF, WIDTH};

/// The most primitives one BVH holds (leaf references keep 28 bits for the first).
pub const MAX_PRIMITIVES: usize = wide::MAX_LEAF_FIRST as usize;

/// A primitive in leaf order: where it came from, and (bit 31 of `slot`) whether it is a
/// quadric, whose data then sits at `quadrics[slot & !QUADRIC]`.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Prim {
    geom: u32,
    prim: u32,
    slot: u32,
}

const QUADRIC: u32 = 1 << 31;

/// A primitive test's answer: `t`, uv, the geometric normal (as [`Hit`] holds them) and
/// the instanced mesh's primitive if any.
type Found = (f32, [f32; 2], Vec3, Option<u32>);

/// Traversal stack size: a node pushes at most `WIDTH − 1` entries more than it pops,
/// and the tree is at most `MAX_SAH_DEPTH + 32` levels deep.
const STACK: usize = (WIDTH - 1) * (build::MAX_SAH_DEPTH + 32) + WIDTH;

/// A primitive that is not a triangle of this level: a quadric, or an instance whose
/// mesh has its own bottom-level BVH.
enum Quadric {
    Sphere(Sphere),
    Cylinder(Cylinder),
    Instance(Arc<Bvh>, Transform),
}

pub struct Bvh {
    nodes: Vec<Node>,
    prims: Vec<Prim>,
    /// Corners of the triangle at each leaf-order position; NaN marks a quadric, so the
    /// leaf loop reads only this array for triangles.
    corners: Vec<[Vec3; 3]>,
    quadrics: Vec<Quadric>,
}

/// The primitives of one level before building.
#[derive(Default)]
struct Input {
    prims: Vec<Prim>,
    refs: Vec<build::PrimRef>,
    quadrics: Vec<Quadric>,
}

impl Input {
    /// Room for `n` more primitives, allocated fallibly.
    fn reserve(&mut self, n: usize) -> Result<(), String> {
        try_grow(&mut self.prims, n, "the BVH's primitives")?;
        try_grow(&mut self.refs, n, "the BVH's primitive references")
    }

    fn add_mesh(&mut self, g: u32, m: &Mesh) {
        for (p, tri) in m.triangles.iter().enumerate() {
            let b = tri.iter().fold(Aabb::EMPTY, |b, &k| b.grow(m.positions[k as usize]));
            self.prims.push(Prim { geom: g, prim: p as u32, slot: 0 });
            self.refs.push(build::PrimRef::new(&b, self.refs.len() as u32));
        }
    }

    fn add_quadric(&mut self, g: u32, p: u32, q: Quadric, b: Aabb) {
        self.prims.push(Prim { geom: g, prim: p, slot: QUADRIC | self.quadrics.len() as u32 });
        self.refs.push(build::PrimRef::new(&b, self.refs.len() as u32));
        self.quadrics.push(q);
    }

    /// Builds the tree and lays the primitives out in leaf order; `corners` gives a
    /// triangle primitive's three corners.
    /// Fails only when memory cannot be had (every buffer is allocated fallibly).
    fn finish(self, corners: impl Fn(&Prim) -> [Vec3; 3]) -> Result<Bvh, String> {
        let Input { prims, refs, quadrics } = self;
        if prims.is_empty() {
            return Ok(Bvh { nodes: Vec::new(), prims, corners: Vec::new(), quadrics });
        }
        let (tree, order) = build::build(refs)?;
        let nodes = wide::collapse(&tree)?;
        drop(tree);
        let mut ordered = try_with_capacity(order.len(), "the BVH's leaves")?;
        ordered.extend(order.iter().map(|&i| prims[i as usize]));
        let mut leaf_corners = try_with_capacity(ordered.len(), "the BVH's triangles")?;
        leaf_corners.extend(ordered.iter().map(|p| {
            if p.slot & QUADRIC == 0 {
                corners(p)
            } else {
                [Vec3::NAN; 3]
            }
        }));
        Ok(Bvh { nodes, prims: ordered, corners: leaf_corners, quadrics })
    }
}

/// The ray's constants for the slab tests, splatted across the four lanes.
struct SlabRay {
    origin: [Vec4; 3],
    inv_dir: [Vec4; 3],
    t_min: Vec4,
    /// Whether a direction component is zero (then 0·∞ = NaN can appear).
    axis_parallel: bool,
}

impl SlabRay {
    fn new(ray: &Ray) -> SlabRay {
        let inv = ray.dir.recip();
        SlabRay {
            origin: ray.origin.to_array().map(Vec4::splat),
            inv_dir: inv.to_array().map(Vec4::splat),
            t_min: Vec4::splat(ray.t_min),
            axis_parallel: ray.dir.cmpeq(Vec3::ZERO).any(),
        }
    }

    /// Which of `n`'s (closed) child boxes the ray meets within `[t_min, t_max]`, and
    /// where it enters each: the slabs `t = (bound − o)/d` intersected per lane. A zero
    /// direction component gives ±∞, or NaN (0·∞) when the origin lies on that slab's
    /// boundary: the ray then runs inside the slab's closed plane, and that slab does not
    /// constrain it. The exit distance is widened by 2γ₃ (Ize 2013) so rounding never
    /// loses a hit.
    #[inline(always)]
    fn enter(&self, n: &Node, t_max: f32) -> (BVec4A, Vec4) {
        let mut near = self.t_min;
        let mut far = Vec4::splat(t_max);
        for k in 0..3 {
            let t0 = (n.min[k] - self.origin[k]) * self.inv_dir[k];
            let t1 = (n.max[k] - self.origin[k]) * self.inv_dir[k];
            let (mut lo, mut hi) = (t0.min(t1), t0.max(t1));
            if self.axis_parallel {
                let nan = t0.is_nan_mask() | t1.is_nan_mask();
                lo = Vec4::select(nan, Vec4::NEG_INFINITY, lo);
                hi = Vec4::select(nan, Vec4::INFINITY, hi);
            }
            near = near.max(lo);
            far = far.min(hi * (1.0 + 2.0 * 3.0 * f32::EPSILON));
        }
        (near.cmple(far), near)
    }
}

impl Bvh {
    /// Builds the hierarchy over every primitive of `geometry` (at most
    /// [`MAX_PRIMITIVES`]; `accel::build` checks). Each mesh shared by instances gets one
    /// bottom-level BVH of its own (object space); every instance is one primitive of this
    /// top level, with its world bounds. Fails only when memory cannot be had.
    pub fn new(geometry: &Geometry) -> Result<Bvh, String> {
        let mut input = Input::default();
        input.reserve(
            geometry.shapes.iter().map(|s| if let Shape::Instance(_) = s { 1 } else { s.len() }).sum(),
        )?;
        let mut children: HashMap<*const Mesh, Arc<Bvh>> = HashMap::new();
        for (g, shape) in geometry.shapes.iter().enumerate() {
            let g = g as u32;
            match shape {
                Shape::Mesh(m) => input.add_mesh(g, m),
                Shape::Spheres(s) => s.iter().enumerate().for_each(|(p, s)| {
                    input.add_quadric(g, p as u32, Quadric::Sphere(*s), s.bounds());
                }),
                Shape::Cylinders(c) => c.iter().enumerate().for_each(|(p, c)| {
                    input.add_quadric(g, p as u32, Quadric::Cylinder(*c), c.bounds());
                }),
                Shape::Instance(i) => {
                    let child = match children.get(&Arc::as_ptr(&i.mesh)) {
                        Some(child) => Arc::clone(child),
                        None => {
                            let child = Arc::new(Bvh::over_mesh(&i.mesh)?);
                            children.insert(Arc::as_ptr(&i.mesh), Arc::clone(&child));
                            child
                        }
                    };
                    input.add_quadric(g, 0, Quadric::Instance(child, i.transform), i.bounds());
                }
            }
        }
        input.finish(|p| match &geometry.shapes[p.geom as usize] {
            Shape::Mesh(m) => m.corners(p.prim as usize),
            _ => unreachable!("only meshes hold triangles"),
        })
    }

    /// A bottom-level hierarchy over one object-space mesh (geometry id 0).
    fn over_mesh(mesh: &Mesh) -> Result<Bvh, String> {
        let mut input = Input::default();
        input.reserve(mesh.triangles.len())?;
        input.add_mesh(0, mesh);
        input.finish(|p| mesh.corners(p.prim as usize))
    }

    /// Tests the primitive at leaf position `i` against `ray` with far end `t_max`: the
    /// hit's `t`, uv and, inside an instance, the primitive of the instanced mesh.
    #[inline(always)]
    fn test<const ANY: bool>(&self, i: usize, ray: &Ray, tri: &TriangleRay, t_max: f32) -> Option<Found> {
        let [a, b, c] = self.corners[i];
        if !a.x.is_nan() {
            return tri.intersect(a, b, c).map(|(t, uv, ng)| (t, uv, ng, None));
        }
        let r = Ray { t_max, ..*ray };
        match &self.quadrics[(self.prims[i].slot & !QUADRIC) as usize] {
            Quadric::Sphere(s) => s.intersect(&r).map(|t| (t, [0.0; 2], Vec3::ZERO, None)),
            Quadric::Cylinder(c) => c.intersect(&r).map(|t| (t, [0.0; 2], Vec3::ZERO, None)),
            Quadric::Instance(child, transform) => child
                .traverse::<ANY>(&transform.object_ray(&r))
                .map(|(j, (t, uv, ng, _))| (t, uv, ng, Some(child.prims[j].prim))),
        }
    }

    /// The closest hit (or, with `ANY`, the first found) as its leaf position and what the
    /// primitive test found.
    #[inline(always)]
    fn traverse<const ANY: bool>(&self, ray: &Ray) -> Option<(usize, Found)> {
        if self.nodes.is_empty() {
            return None;
        }
        let slab = SlabRay::new(ray);
        let mut tri = TriangleRay::new(ray);
        let mut t_max = ray.t_max;
        let mut best = None;
        // (child reference, entry distance); an ArrayVec, so the 2 KB are not zeroed per
        // ray (that memset cost up to a fifth of the throughput).
        let mut stack: ArrayVec<(u32, f32), STACK> = ArrayVec::new();
        stack.push((0, ray.t_min));
        while let Some((r, t_enter)) = stack.pop() {
            if t_enter > t_max {
                continue;
            }
            if r & LEAF != 0 {
                let (first, count) = leaf_range(r);
                for i in first..first + count {
                    if let Some(found) = self.test::<ANY>(i, ray, &tri, t_max) {
                        if ANY {
                            return Some((i, found));
                        }
                        t_max = found.0;
                        tri.set_t_max(t_max);
                        best = Some((i, found));
                    }
                }
                continue;
            }
            let node = &self.nodes[r as usize];
            let (hit, near) = slab.enter(node, t_max);
            let mask = hit.bitmask();
            if mask == 0 {
                continue;
            }
            // Push the hit children farthest first, so the nearest is popped next.
            let base = stack.len();
            for lane in 0..WIDTH {
                if mask & (1 << lane) != 0 && node.child[lane] != EMPTY {
                    let entry = (node.child[lane], near[lane]);
                    let mut j = stack.len();
                    while !ANY && j > base && stack[j - 1].1 < entry.1 {
                        j -= 1;
                    }
                    stack.insert(j, entry);
                }
            }
        }
        best
    }
}

impl Accel for Bvh {
    fn intersect(&self, ray: &Ray) -> Option<Hit> {
        self.traverse::<false>(ray).map(|(i, (t, uv, ng, inner))| {
            let p = self.prims[i];
            Hit { t, geom: p.geom, prim: inner.unwrap_or(p.prim), uv, ng }
        })
    }

    fn occluded(&self, ray: &Ray) -> bool {
        self.traverse::<true>(ray).is_some()
    }
}
