//! Traversal: an 8-lane slab test per node, the children visited front to back in the
//! node's precomputed order for the ray's octant, and leaves of four triangles tested at
//! once.
//!
//! The kernels are plain array loops that the compiler vectorizes; [`traverse`] is
//! compiled twice, for AVX2 (one 256-bit register per plane) and for the x86-64 baseline
//! (SSE2, two registers per plane), and picks the clone once, at run time, from what the
//! CPU reports (the `multiversion` crate), as Embree picks its ISA. No build flag such as
//! `-C target-cpu=native` is needed or used.

use super::wide::{Node, INDEX, LEAF, MAX_DEPTH, QUADRICS, WIDTH};
use super::{Bvh, Leaf, Leaves, Quadric, NO_PRIM};
use crate::geometry::{TriangleRay, Triangles4};
use crate::math::Vec4;
use crate::ray::{Hit, Ray};
use arrayvec::ArrayVec;
use multiversion::multiversion;

/// Traversal stack size: a node pushes at most `WIDTH − 1` entries more than it pops,
/// and no path is longer than [`MAX_DEPTH`] nodes.
pub const STACK: usize = (WIDTH - 1) * MAX_DEPTH + WIDTH;

/// `1 + 2γ₃` (γₙ = nε/(1 − nε), ε = 2⁻²⁴): widening a slab's exit distance by it
/// keeps the box test conservative under the rounding of `(bound − o)·(1/d)` (Ize 2013).
pub(super) const WIDEN: f32 = 1.0 + 2.0 * 3.0 * f32::EPSILON;

/// The ray's constants for the slab tests.
struct SlabRay {
    /// Scales the exit distances: [`WIDEN`] (the tests narrow it to break the test).
    widen: f32,
    origin: [f32; 3],
    inv_dir: [f32; 3],
    /// For each axis, the plane the ray enters through (`2k` lower, `2k + 1` upper: the
    /// upper one when the direction's component is negative) and the one it leaves by.
    near: [usize; 3],
    far: [usize; 3],
    t_min: f32,
    /// Bit `k` set when the direction's component `k` is negative.
    octant: usize,
}

impl SlabRay {
    #[inline(always)]
    fn new(ray: &Ray, widen: f32) -> SlabRay {
        let negative = ray.dir.to_array().map(|d| d.is_sign_negative());
        SlabRay {
            widen,
            origin: ray.origin.to_array(),
            inv_dir: ray.dir.recip().to_array(),
            near: [0, 1, 2].map(|k| 2 * k + negative[k] as usize),
            far: [0, 1, 2].map(|k| 2 * k + 1 - negative[k] as usize),
            t_min: ray.t_min,
            octant: (0..3).fold(0, |o, k| o | (negative[k] as usize) << k),
        }
    }

    /// Where the ray enters each of `n`'s child boxes within `[t_min, t_max]` (`+∞` for
    /// the boxes it misses), and the hit lanes as a bit mask: per lane
    /// `t_near = max(t_min, (near plane − o)·(1/d))` over the axes, `t_far` likewise with
    /// `min`, widened by [`WIDEN`], and a hit where `t_near ≤ t_far`. The planes are
    /// chosen once per ray by the direction's signs, so no lane swaps. A zero direction
    /// component gives `±∞`, or NaN (`0·∞`) when the origin lies on a slab's plane; the
    /// comparisons are written so that NaN leaves `t_near`/`t_far` unchanged: a ray
    /// running inside a slab's closed plane is not constrained by it. An unused lane's
    /// empty box gives `t_near = +∞`: never a hit.
    ///
    /// Written as whole-array steps, which the compiler turns into one 8-lane
    /// instruction each (with AVX2); the mask comes from two 4-lane compares (glam's
    /// SSE `movemask`), which it fuses into one.
    #[inline(always)]
    fn enter(&self, n: &Node, t_max: f32) -> (u32, [f32; WIDTH]) {
        let mut near = [self.t_min; WIDTH];
        let mut far = [t_max; WIDTH];
        for k in 0..3 {
            let (o, inv) = (self.origin[k], self.inv_dir[k]);
            let (lo, hi) = (&n.planes[self.near[k]], &n.planes[self.far[k]]);
            for l in 0..WIDTH {
                let t0 = (lo[l] - o) * inv;
                near[l] = if t0 > near[l] { t0 } else { near[l] };
            }
            for l in 0..WIDTH {
                let t1 = (hi[l] - o) * inv * self.widen;
                far[l] = if t1 < far[l] { t1 } else { far[l] };
            }
        }
        let entry: [f32; WIDTH] =
            std::array::from_fn(|l| if near[l] <= far[l] { near[l] } else { f32::INFINITY });
        let hit = |half: &[f32]| Vec4::from_slice(half).cmplt(Vec4::INFINITY).bitmask();
        (hit(&entry[..4]) | hit(&entry[4..]) << 4, entry)
    }
}

/// The closest hit (or, with `ANY`, the first found).
#[multiversion(targets("x86_64+avx2"))]
pub fn traverse<const ANY: bool>(bvh: &Bvh, ray: &Ray) -> Option<Hit> {
    // The arrays once (a mapped file's are views: not looked up again per node).
    let nodes: &[Node] = &bvh.nodes;
    let (corners, ids): (&[Leaf], &[[u32; 4]]) = match &bvh.leaves {
        Leaves::Corners(leaves) => (leaves, &[]),
        Leaves::Compact(leaves) => (&[], leaves),
    };
    if nodes.is_empty() {
        return None;
    }
    #[cfg(not(test))]
    let slab = SlabRay::new(ray, WIDEN);
    #[cfg(test)]
    let slab = SlabRay::new(ray, bvh.mutation.widen());
    let mut tri = TriangleRay::new(ray);
    let mut t_max = ray.t_max;
    let mut best = None;
    // (child reference, entry distance); an ArrayVec, so the stack is not zeroed per ray
    // (a memset of the whole stack per ray showed in the throughput).
    let mut stack: ArrayVec<(u32, f32), STACK> = ArrayVec::new();
    let mut current = 0u32;
    loop {
        if current & LEAF == 0 {
            let node = &nodes[current as usize];
            let (mut mask, near) = slab.enter(node, t_max);
            if mask != 0 {
                let first = mask.trailing_zeros() as usize;
                mask &= mask - 1;
                if mask == 0 {
                    // One child hit: straight on, the stack untouched.
                    current = node.child[first];
                    continue;
                }
                if ANY {
                    // Any hit ends the search: no order, no entry distances.
                    current = node.child[first];
                    while mask != 0 {
                        stack.push((node.child[mask.trailing_zeros() as usize], 0.0));
                        mask &= mask - 1;
                    }
                    continue;
                }
                // Push the hit children back to front, then go on with the nearest.
                let order = node.order[slab.octant];
                let hit = mask | 1 << first;
                for j in (0..WIDTH).rev() {
                    let lane = (order >> (3 * j) & 7) as usize;
                    if hit & 1 << lane != 0 {
                        #[cfg(not(test))]
                        let entry = near[lane];
                        #[cfg(test)]
                        let entry = bvh.mutation.entry(&near, lane, j);
                        stack.push((node.child[lane], entry));
                    }
                }
                current = stack.pop().map_or(0, |(r, _)| r);
                continue;
            }
        } else {
            if current & QUADRICS != 0 {
                if let Some(hit) = quadric::<ANY>(bvh, (current & INDEX) as usize, ray, t_max) {
                    if ANY {
                        return Some(hit);
                    }
                    t_max = hit.t;
                    tri.set_t_max(t_max);
                    best = Some(hit);
                }
            } else {
                let k = (current & INDEX) as usize;
                let hits = match corners.get(k) {
                    Some(leaf) => tri.intersect4(&leaf.corners),
                    None => tri.intersect4(&bvh.gather(&ids[k])),
                };
                #[cfg(test)]
                let hits = bvh.mutation.triangles(hits);
                let named = |l: usize| {
                    let (t, uv, ng) = hits.lane(l);
                    let (geom, prim) = bvh.name(k, l);
                    Hit { t, geom, prim, uv, ng }
                };
                if ANY && hits.mask != 0 {
                    return Some(named(hits.mask.trailing_zeros() as usize));
                }
                if let Some(l) = hits.nearest() {
                    t_max = hits.t[l];
                    tri.set_t_max(t_max);
                    best = Some(named(l));
                }
            }
        }
        // Next: the nearest pending child not beyond the current hit.
        loop {
            match stack.pop() {
                None => return best,
                Some((r, t_enter)) if ANY || t_enter <= t_max => {
                    current = r;
                    break;
                }
                Some(_) => {}
            }
        }
    }
}

impl Bvh {
    /// The corners of compact leaf `ids` in SoA lanes, read from the meshes (NaN in the
    /// padding lanes, which never hit).
    #[inline(always)]
    fn gather(&self, ids: &[u32; 4]) -> Triangles4 {
        let mut lanes = [[Vec4::NAN; 3]; 3];
        for (l, &id) in ids.iter().enumerate().take_while(|(_, &id)| id != NO_PRIM) {
            for (c, corner) in self.triangle(id).0.iter().enumerate() {
                for k in 0..3 {
                    lanes[c][k][l] = corner[k];
                }
            }
        }
        lanes
    }

    /// The geometry and primitive ids of lane `l` of triangle leaf `k`.
    fn name(&self, k: usize, l: usize) -> (u32, u32) {
        match &self.leaves {
            Leaves::Corners(leaves) => (leaves[k].geom[l], leaves[k].prim[l]),
            Leaves::Compact(leaves) => self.triangle(leaves[k][l]).1,
        }
    }
}

/// Tests quadric `q` (a sphere, a cylinder or an instance) against `ray` with far end
/// `t_max`.
fn quadric<const ANY: bool>(bvh: &Bvh, q: usize, ray: &Ray, t_max: f32) -> Option<Hit> {
    let r = Ray { t_max, ..*ray };
    let (geom, prim, quadric) = &bvh.quadrics[q];
    match quadric {
        Quadric::Listed(k) => bvh.shapes[*k].intersect(*prim as usize, &r).map(|(t, uv, ng)| Hit {
            t,
            geom: *geom,
            prim: *prim,
            uv,
            ng,
        }),
        // The hit names the instance and the triangle of its mesh.
        Quadric::Instance(child, transform) => {
            traverse::<ANY>(child, &transform.object_ray(&r)).map(|hit| Hit { geom: *geom, ..hit })
        }
    }
}
