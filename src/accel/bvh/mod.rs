//! The in-house bounding volume hierarchy over all primitives of a scene.
//!
//! Triangles are copied into leaf order (three corners each, 36 bytes); spheres and
//! cylinders keep their object-space definition and are tested by the same code as
//! Embree's user callbacks. Nodes are 32 bytes in one `Vec`, children adjacent, built by
//! binned SAH ([`build`]). Traversal keeps a fixed stack, tests both children of a node
//! with SIMD slab tests (glam's `Vec3A`, SSE on x86-64), descends into the nearer one
//! first and, for shadow rays, stops at the first hit.

mod build;

use super::Accel;
use crate::geometry::{Aabb, Cylinder, Geometry, Shape, Sphere, TriangleRay};
use crate::math::{Vec3, Vec3A};
use crate::ray::{Hit, Ray};

/// A node: its bounds and either its children (`count == 0`: children at `index` and
/// `index + 1`) or its primitives (`index .. index + count` in leaf order).
#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(C, align(32))]
pub struct Node {
    min: [f32; 3],
    index: u32,
    max: [f32; 3],
    count: u32,
}

const _: () = assert!(std::mem::size_of::<Node>() == 32);

impl Node {
    fn leaf(b: Aabb, first: u32, count: u32) -> Node {
        Node { min: b.min.to_array(), index: first, max: b.max.to_array(), count }
    }

    fn interior(b: Aabb, left: u32) -> Node {
        Node { count: 0, ..Node::leaf(b, left, 0) }
    }
}

/// A primitive in leaf order: where it came from, and (bit 31 of `slot`) whether it is a
/// quadric, whose data then sits at `quadrics[slot & !QUADRIC]`.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Prim {
    geom: u32,
    prim: u32,
    slot: u32,
}

const QUADRIC: u32 = 1 << 31;

/// Traversal stack size: deeper than any tree the builder makes (MAX_SAH_DEPTH + 32).
const STACK: usize = 128;
const _: () = assert!(build::MAX_SAH_DEPTH + 32 < STACK);

#[derive(Clone, Debug)]
enum Quadric {
    Sphere(Sphere),
    Cylinder(Cylinder),
}

impl Quadric {
    fn intersect(&self, ray: &Ray) -> Option<f32> {
        match self {
            Quadric::Sphere(s) => s.intersect(ray),
            Quadric::Cylinder(c) => c.intersect(ray),
        }
    }
}

pub struct Bvh {
    nodes: Vec<Node>,
    prims: Vec<Prim>,
    /// Corners of the triangle at each leaf-order position (unused for quadrics).
    corners: Vec<[Vec3; 3]>,
    quadrics: Vec<Quadric>,
}

/// The ray's constants for the slab tests.
struct SlabRay {
    origin: Vec3A,
    inv_dir: Vec3A,
    t_min: f32,
}

impl SlabRay {
    fn new(ray: &Ray) -> SlabRay {
        SlabRay { origin: ray.origin.into(), inv_dir: Vec3A::ONE / Vec3A::from(ray.dir), t_min: ray.t_min }
    }

    /// The entry distance into `n`'s (closed) box if the ray meets it within
    /// `[t_min, t_max]`: the slabs `tᵢ = (boundᵢ − oᵢ)/dᵢ` intersected. A zero direction
    /// component gives ±∞, or NaN (0·∞) when the origin lies on that slab's boundary: the
    /// ray then runs inside the slab's closed plane, and the slab does not constrain it.
    /// The exit distance is widened by 2γ₃ (Ize 2013) so rounding never loses a hit.
    #[inline(always)]
    fn enter(&self, n: &Node, t_max: f32) -> Option<f32> {
        let t0 = (Vec3A::from(n.min) - self.origin) * self.inv_dir;
        let t1 = (Vec3A::from(n.max) - self.origin) * self.inv_dir;
        let (mut lo, mut hi) = (t0.min(t1), t0.max(t1));
        let on_boundary = t0.is_nan_mask() | t1.is_nan_mask();
        if on_boundary.any() {
            lo = Vec3A::select(on_boundary, Vec3A::NEG_INFINITY, lo);
            hi = Vec3A::select(on_boundary, Vec3A::INFINITY, hi);
        }
        let near = lo.max_element().max(self.t_min);
        let far = (hi.min_element() * (1.0 + 2.0 * 3.0 * f32::EPSILON)).min(t_max);
        (near <= far).then_some(near)
    }
}

impl Bvh {
    /// Builds the hierarchy over every primitive of `geometry`.
    pub fn new(geometry: &Geometry) -> Bvh {
        let mut prims = Vec::new();
        let mut bounds = Vec::new();
        let mut quadrics = Vec::new();
        let mut add_quadric = |prims: &mut Vec<Prim>, bounds: &mut Vec<Aabb>, g, p, q: Quadric, b| {
            prims.push(Prim { geom: g, prim: p, slot: QUADRIC | quadrics.len() as u32 });
            bounds.push(b);
            quadrics.push(q);
        };
        for (g, shape) in geometry.shapes.iter().enumerate() {
            let g = g as u32;
            match shape {
                Shape::Mesh(m) => {
                    for (p, tri) in m.triangles.iter().enumerate() {
                        let b = tri.iter().fold(Aabb::EMPTY, |b, &k| b.grow(m.positions[k as usize]));
                        prims.push(Prim { geom: g, prim: p as u32, slot: 0 });
                        bounds.push(b);
                    }
                }
                Shape::Spheres(s) => {
                    for (p, s) in s.iter().enumerate() {
                        add_quadric(&mut prims, &mut bounds, g, p as u32, Quadric::Sphere(*s), s.bounds());
                    }
                }
                Shape::Cylinders(c) => {
                    for (p, c) in c.iter().enumerate() {
                        add_quadric(&mut prims, &mut bounds, g, p as u32, Quadric::Cylinder(*c), c.bounds());
                    }
                }
            }
        }
        let centroids: Vec<Vec3> = bounds.iter().map(|b| (b.min + b.max) * 0.5).collect();
        let (nodes, order) = build::build(&build::Input { bounds: &bounds, centroids: &centroids });
        let prims: Vec<Prim> = order.iter().map(|&i| prims[i as usize]).collect();
        let corners = prims
            .iter()
            .map(|p| match &geometry.shapes[p.geom as usize] {
                Shape::Mesh(m) if p.slot & QUADRIC == 0 => m.corners(p.prim as usize),
                _ => [Vec3::ZERO; 3],
            })
            .collect();
        Bvh { nodes, prims, corners, quadrics }
    }

    /// Number of nodes (for statistics).
    pub fn node_count(&self) -> usize {
        self.nodes.len()
    }

    /// The closest hit (or, with `ANY`, the first found) as (leaf position, t, u, v).
    #[inline(always)]
    fn traverse<const ANY: bool>(&self, ray: &Ray) -> Option<(usize, f32, [f32; 2])> {
        let slab = SlabRay::new(ray);
        let mut tri = TriangleRay::new(ray);
        let mut t_max = ray.t_max;
        let mut best = None;
        let mut stack = [0u32; STACK];
        let mut sp = 0;
        let mut node = &self.nodes[0];
        slab.enter(node, t_max)?;
        loop {
            if node.count > 0 {
                let first = node.index as usize;
                for i in first..first + node.count as usize {
                    let p = self.prims[i];
                    let hit = if p.slot & QUADRIC == 0 {
                        let [a, b, c] = self.corners[i];
                        tri.intersect(a, b, c).map(|(t, u, v)| (t, [u, v]))
                    } else {
                        let r = Ray { t_max, ..*ray };
                        self.quadrics[(p.slot & !QUADRIC) as usize].intersect(&r).map(|t| (t, [0.0; 2]))
                    };
                    if let Some((t, uv)) = hit {
                        if ANY {
                            return Some((i, t, uv));
                        }
                        t_max = t;
                        tri.set_t_max(t);
                        best = Some((i, t, uv));
                    }
                }
            } else {
                let left = node.index as usize;
                let (l, r) = (&self.nodes[left], &self.nodes[left + 1]);
                match (slab.enter(l, t_max), slab.enter(r, t_max)) {
                    (Some(tl), Some(tr)) => {
                        let (near, far) = if tl <= tr { (l, left + 1) } else { (r, left) };
                        stack[sp] = far as u32;
                        sp += 1;
                        node = near;
                        continue;
                    }
                    (Some(_), None) => {
                        node = l;
                        continue;
                    }
                    (None, Some(_)) => {
                        node = r;
                        continue;
                    }
                    (None, None) => {}
                }
            }
            if sp == 0 {
                return best;
            }
            sp -= 1;
            node = &self.nodes[stack[sp] as usize];
        }
    }
}

impl Accel for Bvh {
    fn intersect(&self, ray: &Ray) -> Option<Hit> {
        self.traverse::<false>(ray).map(|(i, t, uv)| {
            let p = self.prims[i];
            Hit { t, geom: p.geom, prim: p.prim, uv }
        })
    }

    fn occluded(&self, ray: &Ray) -> bool {
        self.traverse::<true>(ray).is_some()
    }
}
