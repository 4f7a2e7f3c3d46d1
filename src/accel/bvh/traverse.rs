//! Traversal: an 8-lane slab test per node, the children visited front to back in the
//! node's precomputed order for the ray's octant, and leaves of four triangles tested at
//! once.
//!
//! The kernels are plain array loops that the compiler vectorizes; [`traverse`] is
//! compiled twice, for AVX2 (one 256-bit register per plane) and for the x86-64 baseline
//! (SSE2, two registers per plane), and picks the clone once, at run time, from what the
//! CPU reports (the `multiversion` crate), as Embree picks its ISA. No build flag such as
//! `-C target-cpu=native` is needed or used.

use super::quantized::{self, QNode};
use super::wide::{Node, INDEX, LEAF, MAX_DEPTH, QUADRICS, WIDTH};
use super::{Bvh, Leaf, Quadric, Tree, NO_PRIM};
use crate::geometry::{TriangleRay, Triangles4};
use crate::math::{Mat4, Vec4};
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
#[derive(Clone, Copy)]
pub(super) struct SlabRay {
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

    /// Where the ray enters each of a node's child boxes, whose planes `plane(p, lane)` gives
    /// (`p` as in [`Node::planes`]) within `[t_min, t_max]` (`+∞` for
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
    pub(super) fn enter(&self, plane: impl Fn(usize, usize) -> f32, t_max: f32) -> (u32, [f32; WIDTH]) {
        let mut near = [self.t_min; WIDTH];
        let mut far = [t_max; WIDTH];
        for k in 0..3 {
            let (o, inv) = (self.origin[k], self.inv_dir[k]);
            let (lo, hi) = (self.near[k], self.far[k]);
            for (l, near) in near.iter_mut().enumerate() {
                let t0 = (plane(lo, l) - o) * inv;
                *near = if t0 > *near { t0 } else { *near };
            }
            for (l, far) in far.iter_mut().enumerate() {
                let t1 = (plane(hi, l) - o) * inv * self.widen;
                *far = if t1 < *far { t1 } else { *far };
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
    let mut w = Walker::new(bvh, ray);
    match &bvh.tree {
        Tree::Wide { nodes, leaves } => walk_from::<ANY, _>(bvh, &Wide { nodes, leaves }, &mut w, 0),
        Tree::Lean { nodes, order } => walk_from::<ANY, _>(bvh, &Lean { nodes, order }, &mut w, 0),
    };
    w.best
}

/// What the walk reads of a tree of one form.
pub(super) trait Form {
    type Node;
    fn nodes(&self) -> &[Self::Node];
    /// The hit lanes and entry distances of `node`'s children ([`SlabRay::enter`]).
    fn enter(slab: &SlabRay, node: &Self::Node, t_max: f32) -> (u32, [f32; WIDTH]);
    fn child(node: &Self::Node, lane: usize) -> u32;
    /// `node`'s child boxes as planes (as [`Node::planes`]) and the mask of its used lanes:
    /// decoded once for the rays of a packet.
    fn planes(node: &Self::Node) -> ([[f32; WIDTH]; 6], u32);
    /// Pushes the children of `node` in `hit` (at least two lanes) onto `stack`, farthest
    /// first (the nearest on top).
    fn push_ordered(
        bvh: &Bvh,
        slab: &SlabRay,
        node: &Self::Node,
        hit: u32,
        near: &[f32; WIDTH],
        stack: &mut Stack,
    );
    /// Leaf `r`'s contents: a quadric's index, or its triangles' corners with how to name
    /// a lane.
    fn load(&self, bvh: &Bvh, r: u32) -> Loaded<'_>;
}

/// A leaf's contents, read once for every ray that tests it.
pub(super) enum Loaded<'a> {
    Quadric(usize),
    Triangles(Corners<'a>, Names),
}

/// A leaf's corners: its copy in the tree's leaf, or gathered from the meshes.
pub(super) enum Corners<'a> {
    Copied(&'a Triangles4),
    Gathered(Triangles4),
}

impl Corners<'_> {
    #[inline(always)]
    fn get(&self) -> &Triangles4 {
        match self {
            Corners::Copied(c) => c,
            Corners::Gathered(c) => c,
        }
    }
}

/// How a leaf's lanes are named: the copied ids of a [`Leaf`], or four primitive ids.
pub(super) enum Names {
    Copied([u32; 4], [u32; 4]),
    Ids([u32; 4]),
}

impl Names {
    fn name(&self, bvh: &Bvh, l: usize) -> (u32, u32) {
        match self {
            Names::Copied(geom, prim) => (geom[l], prim[l]),
            Names::Ids(ids) => bvh.name_of(ids[l]),
        }
    }
}

/// (child reference, entry distance); an ArrayVec, so the stack is not zeroed per ray (a
/// memset of the whole stack per ray showed in the throughput).
pub(super) type Stack = ArrayVec<(u32, f32), STACK>;

/// Wide nodes over leaves of copied corners.
pub(super) struct Wide<'a> {
    pub nodes: &'a [Node],
    pub leaves: &'a [Leaf],
}

impl Form for Wide<'_> {
    type Node = Node;

    fn nodes(&self) -> &[Node] {
        self.nodes
    }

    #[inline(always)]
    fn enter(slab: &SlabRay, node: &Node, t_max: f32) -> (u32, [f32; WIDTH]) {
        slab.enter(|p, l| node.planes[p][l], t_max)
    }

    #[inline(always)]
    fn child(node: &Node, lane: usize) -> u32 {
        node.child[lane]
    }

    /// All lanes: an unused one's empty box is never hit.
    #[inline(always)]
    fn planes(node: &Node) -> ([[f32; WIDTH]; 6], u32) {
        (node.planes, (1 << WIDTH) - 1)
    }

    /// In the node's precomputed order for the ray's octant.
    #[inline(always)]
    fn push_ordered(
        bvh: &Bvh,
        slab: &SlabRay,
        node: &Node,
        hit: u32,
        near: &[f32; WIDTH],
        stack: &mut Stack,
    ) {
        let order = node.order[slab.octant];
        for j in (0..WIDTH).rev() {
            let lane = (order >> (3 * j) & 7) as usize;
            if hit & 1 << lane != 0 {
                stack.push((node.child[lane], bvh.entry(near, lane, j)));
            }
        }
    }

    #[inline(always)]
    fn load(&self, _: &Bvh, r: u32) -> Loaded<'_> {
        if r & QUADRICS != 0 {
            return Loaded::Quadric((r & INDEX) as usize);
        }
        let leaf = &self.leaves[(r & INDEX) as usize];
        Loaded::Triangles(Corners::Copied(&leaf.corners), Names::Copied(leaf.geom, leaf.prim))
    }
}

/// Quantized nodes over ranges of the primitive order.
pub(super) struct Lean<'a> {
    pub nodes: &'a [QNode],
    pub order: &'a [u32],
}

impl Form for Lean<'_> {
    type Node = QNode;

    fn nodes(&self) -> &[QNode] {
        self.nodes
    }

    /// On the decoded planes ([`quantized::decode`], 8 lanes at once), with the lanes
    /// past the used ones masked off.
    #[inline(always)]
    fn enter(slab: &SlabRay, node: &QNode, t_max: f32) -> (u32, [f32; WIDTH]) {
        let scale = node.exponent.map(quantized::scale);
        let plane = |p: usize, l: usize| quantized::decode(node.origin[p / 2], scale[p / 2], node.q[p][l]);
        let (mask, near) = slab.enter(plane, t_max);
        (mask & ((1u32 << node.lanes) - 1), near)
    }

    #[inline(always)]
    fn child(node: &QNode, lane: usize) -> u32 {
        node.child[lane]
    }

    #[inline(always)]
    fn planes(node: &QNode) -> ([[f32; WIDTH]; 6], u32) {
        let scale = node.exponent.map(quantized::scale);
        let planes = std::array::from_fn(|p| {
            node.q[p].map(|q| quantized::decode(node.origin[p / 2], scale[p / 2], q))
        });
        (planes, (1u32 << node.lanes) - 1)
    }

    /// Sorted by entry distance ([`by_distance`]).
    #[inline(always)]
    fn push_ordered(bvh: &Bvh, _: &SlabRay, node: &QNode, hit: u32, near: &[f32; WIDTH], stack: &mut Stack) {
        let lanes = by_distance(hit, near);
        for &lane in lanes.iter().rev() {
            stack.push((node.child[lane], bvh.entry(near, lane, lanes[lanes.len() - 1])));
        }
    }

    #[inline(always)]
    fn load(&self, bvh: &Bvh, r: u32) -> Loaded<'_> {
        let (first, count) = quantized::range_of(r);
        let ids = &self.order[first..first + count];
        if ids[0] >= bvh.triangles {
            return Loaded::Quadric((ids[0] - bvh.triangles) as usize);
        }
        let mut padded = [NO_PRIM; 4];
        padded[..count].copy_from_slice(ids);
        Loaded::Triangles(Corners::Gathered(bvh.gather(ids)), Names::Ids(padded))
    }
}

/// The lanes of `hit` (at least two) nearest first by `near` (insertion into the few hit
/// lanes; two, the most common case, take one comparison).
#[inline(always)]
pub(super) fn by_distance(hit: u32, near: &[f32; WIDTH]) -> ArrayVec<usize, WIDTH> {
    let mut lanes: ArrayVec<usize, WIDTH> = ArrayVec::new();
    let (first, rest) = (hit.trailing_zeros() as usize, hit & (hit - 1));
    if rest & (rest - 1) == 0 {
        let second = rest.trailing_zeros() as usize;
        let (a, b) = if near[second] < near[first] { (second, first) } else { (first, second) };
        lanes.push(a);
        lanes.push(b);
        return lanes;
    }
    let mut mask = hit;
    while mask != 0 {
        let lane = mask.trailing_zeros() as usize;
        mask &= mask - 1;
        let at = lanes.iter().position(|&o| near[o] > near[lane]).unwrap_or(lanes.len());
        lanes.insert(at, lane);
    }
    lanes
}

/// One ray's walk: its constants and what it found so far.
#[derive(Clone, Copy)]
pub(super) struct Walker<'r> {
    ray: &'r Ray,
    pub slab: SlabRay,
    tri: TriangleRay,
    /// The far end of the search: the ray's, then the best hit's distance.
    pub t_max: f32,
    pub best: Option<Hit>,
}

impl<'r> Walker<'r> {
    #[inline(always)]
    pub fn new(bvh: &Bvh, ray: &'r Ray) -> Walker<'r> {
        #[cfg(not(test))]
        let slab = SlabRay::new(ray, WIDEN);
        #[cfg(test)]
        let slab = SlabRay::new(ray, bvh.mutation.widen());
        let _ = bvh;
        Walker { ray, slab, tri: TriangleRay::new(ray), t_max: ray.t_max, best: None }
    }

    /// Tests the ray against a leaf's contents; true when an any-hit search is over.
    #[inline(always)]
    pub fn leaf<const ANY: bool>(&mut self, bvh: &Bvh, leaf: &Loaded) -> bool {
        test_leaf::<ANY>(bvh, self.ray, &mut self.tri, &mut self.t_max, &mut self.best, leaf)
    }
}

/// Tests `ray` (its triangle constants `tri`) against a leaf's contents within `t_max`,
/// keeping a hit in `best` and narrowing `t_max` to it; true when an any-hit search is
/// over. (On separate locals: the single walk keeps them in registers.)
#[inline(always)]
fn test_leaf<const ANY: bool>(
    bvh: &Bvh,
    ray: &Ray,
    tri: &mut TriangleRay,
    t_max: &mut f32,
    best: &mut Option<Hit>,
    leaf: &Loaded,
) -> bool {
    let hit = match leaf {
        Loaded::Quadric(q) => quadric::<ANY>(bvh, *q, ray, *t_max),
        Loaded::Triangles(corners, names) => {
            let hits = tri.intersect4(corners.get());
            #[cfg(test)]
            let hits = bvh.mutation.triangles(hits);
            let lane = if ANY {
                (hits.mask != 0).then(|| hits.mask.trailing_zeros() as usize)
            } else {
                hits.nearest()
            };
            lane.map(|l| {
                let (t, uv, ng) = hits.lane(l);
                let (geom, prim) = names.name(bvh, l);
                Hit { t, geom, prim, uv, ng }
            })
        }
    };
    let Some(hit) = hit else { return false };
    *t_max = hit.t;
    tri.set_t_max(hit.t);
    *best = Some(hit);
    ANY
}

/// The walk of `w`'s ray over a tree of form `F` from node `start` (the root, or where a
/// packet left the ray to go on alone); true when an any-hit search found one.
#[inline(always)]
pub(super) fn walk_from<const ANY: bool, F: Form>(bvh: &Bvh, form: &F, w: &mut Walker, start: u32) -> bool {
    let nodes = form.nodes();
    if nodes.is_empty() {
        return false;
    }
    // The walker's state in locals, written back at the end: measured 5–10 % faster than
    // updating it in place.
    let Walker { ray, slab, mut tri, mut t_max, mut best } = *w;
    let mut stack = Stack::new();
    let mut current = start;
    let found = loop {
        if current & LEAF == 0 {
            let node = &nodes[current as usize];
            let (mut mask, near) = F::enter(&slab, node, t_max);
            if mask != 0 {
                let first = mask.trailing_zeros() as usize;
                mask &= mask - 1;
                if mask == 0 {
                    // One child hit: straight on, the stack untouched.
                    current = F::child(node, first);
                    continue;
                }
                if ANY {
                    // Any hit ends the search: no order, no entry distances.
                    current = F::child(node, first);
                    while mask != 0 {
                        stack.push((F::child(node, mask.trailing_zeros() as usize), 0.0));
                        mask &= mask - 1;
                    }
                    continue;
                }
                // Push the hit children back to front, then go on with the nearest.
                F::push_ordered(bvh, &slab, node, mask | 1 << first, &near, &mut stack);
                current = stack.pop().map_or(0, |(r, _)| r);
                continue;
            }
        } else if test_leaf::<ANY>(bvh, ray, &mut tri, &mut t_max, &mut best, &form.load(bvh, current)) {
            break true;
        }
        // Next: the nearest pending child not beyond the current hit.
        let next = loop {
            match stack.pop() {
                None => break None,
                Some((r, t_enter)) if ANY || t_enter <= t_max => break Some(r),
                Some(_) => {}
            }
        };
        match next {
            Some(r) => current = r,
            None => break false,
        }
    };
    *w = Walker { ray, slab, tri, t_max, best };
    found
}

impl Bvh {
    /// The entry distance a pushed child is filed under: its lane's, `near[lane]` (the
    /// tests' mutation mixes it up with `near[other]`: its order slot's, or the farthest's).
    #[inline(always)]
    pub(super) fn entry(&self, near: &[f32; WIDTH], lane: usize, other: usize) -> f32 {
        #[cfg(test)]
        return self.mutation.entry(near, lane, other);
        #[cfg(not(test))]
        {
            let _ = other;
            near[lane]
        }
    }

    /// The corners of the triangles `ids` (the 1 to 4 of one leaf) in SoA
    /// lanes, read from the meshes (NaN in the lanes past them, which never hit). The span
    /// is looked up once when the leaf lies in one (always in a Morton tree; a SAH leaf may
    /// mix meshes); each corner is one 16-byte load (the position array's padding
    /// entry keeps the last one inside it), and each corner's four loads are transposed into
    /// its x, y and z lanes.
    #[inline(always)]
    fn gather(&self, ids: &[u32]) -> Triangles4 {
        let span = super::span_of(&self.spans, ids[0]);
        let inside = |id: u32| (id.wrapping_sub(span.start) as usize) < span.triangles.len();
        let mut lanes = [[Vec4::NAN; 4]; 3];
        if ids.iter().all(|&id| inside(id)) {
            let flat: &[f32] = bytemuck::cast_slice(&span.positions[..]);
            for (l, &id) in ids.iter().enumerate() {
                let t = span.triangles[(id - span.start) as usize];
                for c in 0..3 {
                    let k = 3 * t[c] as usize;
                    lanes[c][l] = Vec4::from_slice(&flat[k..k + 4]);
                }
            }
        } else {
            for (l, &id) in ids.iter().enumerate() {
                for (c, p) in self.triangle(id).0.into_iter().enumerate() {
                    lanes[c][l] = p.extend(0.0);
                }
            }
        }
        lanes.map(|[a, b, c, d]| {
            let t = Mat4::from_cols(a, b, c, d).transpose();
            [t.x_axis, t.y_axis, t.z_axis]
        })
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
