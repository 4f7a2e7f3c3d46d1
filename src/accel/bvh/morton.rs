//! The fast build (linear BVH, Lauterbach et al. 2009; Karras 2012): every primitive's
//! centroid quantized to 10 bits per axis relative to the centroids' bounds and its bits
//! interleaved into a 30-bit Morton code; the codes, each paired with its primitive in one
//! 64-bit key, sorted in parallel; then the hierarchy read off the sorted codes, top down:
//! a range splits where its highest differing code bit turns from 0 to 1 (a binary search),
//! or in the middle when all its codes are equal.
//!
//! The 8-wide nodes are written directly, without a binary tree in between: a node's
//! range is split, and its largest child split again, until it has eight children or only
//! leaves (ranges of at most four triangles, or one primitive that needs a leaf of its
//! own); boxes come bottom up from the primitives. Ranges of at least [`PARALLEL_MIN`]
//! primitives build their children's subtrees in parallel, each into vectors of its own
//! that are appended to the parent's (node and leaf references shifted), so the memory
//! the build touches is the finished tree's, and it is laid out depth first.
//!
//! Each split clears one code bit or halves a range of equal codes, so no path is deeper
//! than `30 + 32` binary levels, within the traversal stack's bound.

use super::build::MAX_LEAF;
use super::wide::{Node, LEAF, QUADRICS, WIDTH};
use crate::geometry::Aabb;
use crate::math::Vec3;
use crate::memory::{try_with_capacity, try_zeroed};
use arrayvec::ArrayVec;
use rayon::prelude::*;
use rdst::{RadixKey, RadixSort};

/// Ranges with at least this many primitives build their children in parallel.
const PARALLEL_MIN: usize = 1 << 15;

/// What the build needs to know of the primitives `0..n`, and how it makes a leaf.
pub trait Prims: Sync {
    /// A leaf of up to [`MAX_LEAF`] triangles.
    type Leaf: Send;
    /// The bounds of all primitives.
    fn extent(&self) -> Aabb;
    /// Primitive `id`'s bounds.
    fn bounds(&self, id: u32) -> Aabb;
    /// For a primitive that needs a leaf of its own, its quadric index.
    fn quadric(&self, id: u32) -> Option<u32>;
    /// Writes the leaf of triangles `ids` (1 to [`MAX_LEAF`]) into `leaf`; returns its
    /// bounds, from the same read of each triangle (they are read in Morton order, not
    /// the mesh's: once is what pays).
    fn leaf(&self, ids: &[u32], leaf: &mut Self::Leaf) -> Aabb;
}

/// Builds the tree over primitives `0..n` (at least one): its 8-wide nodes, root first,
/// and its triangle leaves. Fails only when memory cannot be had.
pub fn build<P: Prims>(n: u32, prims: &P) -> Result<(Vec<Node>, Vec<P::Leaf>), String>
where
    P::Leaf: bytemuck::Zeroable,
{
    // Centroids quantized within the bounds of everything (which hold them all).
    let extent = prims.extent();
    let size = extent.max - extent.min;
    let scale = Vec3::select(size.cmpgt(Vec3::ZERO), Vec3::splat(1023.999) / size, Vec3::ZERO);
    let mut keys: Vec<Key> = try_with_capacity(n as usize, "the BVH's Morton codes")?;
    keys.par_extend((0..n).into_par_iter().map(|id| {
        let b = prims.bounds(id);
        let centre = (b.min + b.max) * 0.5;
        let q = ((centre - extent.min) * scale).clamp(Vec3::ZERO, Vec3::splat(1023.0)).as_uvec3();
        let code = spread(q.x) << 2 | spread(q.y) << 1 | spread(q.z);
        Key((code as u64) << 32 | id as u64)
    }));
    // By code (a parallel radix sort over its four bytes), then equal codes by id: the
    // same order on every run and with any number of threads.
    keys.radix_sort_unstable();
    keys.par_chunk_by_mut(|a, b| a.code() == b.code()).for_each(|run| run.sort_unstable_by_key(|k| k.0));
    let builder = Builder { keys: &keys, prims };
    let plan = builder.plan(0, keys.len());
    let mut nodes = try_zeroed(plan.nodes as usize, "the BVH's nodes")?;
    let mut leaves = try_zeroed(plan.leaves as usize, "the BVH's leaves")?;
    builder.fill(0, keys.len(), &plan, Out { nodes: &mut nodes, leaves: &mut leaves, base: (0, 0) });
    Ok((nodes, leaves))
}

/// A primitive's Morton code (high half) and id (low half).
#[derive(Clone, Copy, Debug)]
#[repr(transparent)]
struct Key(u64);

impl Key {
    fn code(self) -> u32 {
        (self.0 >> 32) as u32
    }

    fn id(self) -> u32 {
        self.0 as u32
    }
}

impl RadixKey for Key {
    /// The code's bytes only (level 0 the least significant).
    const LEVELS: usize = 4;

    #[inline]
    fn get_level(&self, level: usize) -> u8 {
        (self.0 >> (32 + 8 * level)) as u8
    }
}

/// `x`'s low 10 bits spread to every third bit: bit `k` moves to bit `3k`.
fn spread(x: u32) -> u32 {
    let x = x & 0x3ff;
    let x = (x | x << 16) & 0x0300_00ff;
    let x = (x | x << 8) & 0x0300_f00f;
    let x = (x | x << 4) & 0x030c_30c3;
    (x | x << 2) & 0x0924_9249
}

/// How many nodes and triangle leaves a subtree has, and, for a range of at least
/// [`PARALLEL_MIN`] primitives, the same of each of its interior children (lane order),
/// which are then built in parallel into their own parts of the arrays.
struct Plan {
    nodes: u32,
    leaves: u32,
    kids: Vec<Plan>,
}

/// The part of the node and leaf arrays a subtree fills: its root first, its leaves in
/// order; `base` is where both parts start in the whole arrays.
struct Out<'a, L> {
    nodes: &'a mut [Node],
    leaves: &'a mut [L],
    base: (u32, u32),
}

struct Builder<'a, P> {
    keys: &'a [Key],
    prims: &'a P,
}

impl<P: Prims> Builder<'_, P> {
    fn code(&self, i: usize) -> u32 {
        self.keys[i].code()
    }

    fn id(&self, i: usize) -> u32 {
        self.keys[i].id()
    }

    /// Whether `first..end` makes one leaf: at most [`MAX_LEAF`] triangles, or one
    /// primitive that needs a leaf of its own.
    fn is_leaf(&self, (first, end): (usize, usize)) -> bool {
        end - first == 1
            || end - first <= MAX_LEAF && (first..end).all(|i| self.prims.quadric(self.id(i)).is_none())
    }

    /// Whether leaf `first..end` is a triangle leaf (not a quadric's).
    fn is_triangle_leaf(&self, (first, _): (usize, usize)) -> bool {
        self.prims.quadric(self.id(first)).is_none()
    }

    /// Where `first..end` (not a leaf) splits: at the first code with the highest
    /// differing bit set, or in the middle of equal codes.
    fn split(&self, first: usize, end: usize) -> usize {
        let (a, b) = (self.code(first), self.code(end - 1));
        if a == b {
            return (first + end) / 2;
        }
        let bit = 1u32 << (31 - (a ^ b).leading_zeros());
        first + self.keys[first..end].partition_point(|k| k.code() & bit == 0)
    }

    /// The children of the node over `first..end`: the range split, then its largest
    /// child that is no leaf, until there are eight or only leaves.
    fn kids(&self, first: usize, end: usize) -> ArrayVec<(usize, usize), WIDTH> {
        let mut kids: ArrayVec<(usize, usize), WIDTH> = ArrayVec::new();
        kids.push((first, end));
        while !kids.is_full() {
            let open =
                (0..kids.len()).filter(|&k| !self.is_leaf(kids[k])).max_by_key(|&k| kids[k].1 - kids[k].0);
            let Some(k) = open else { break };
            let (a, b) = kids[k];
            let mid = self.split(a, b);
            kids[k] = (a, mid);
            kids.insert(k + 1, (mid, b));
        }
        kids
    }

    /// The plan of the subtree over `first..end` (counted in parallel where large).
    fn plan(&self, first: usize, end: usize) -> Plan {
        let kids = self.kids(first, end);
        let direct = kids.iter().filter(|&&k| self.is_leaf(k) && self.is_triangle_leaf(k)).count() as u32;
        let interior = kids.iter().filter(|&&k| !self.is_leaf(k));
        if end - first < PARALLEL_MIN {
            let (nodes, leaves) = interior.fold((1, direct), |(n, l), &(a, b)| {
                let p = self.plan(a, b);
                (n + p.nodes, l + p.leaves)
            });
            return Plan { nodes, leaves, kids: Vec::new() };
        }
        let kids: Vec<Plan> =
            interior.copied().collect::<Vec<_>>().into_par_iter().map(|(a, b)| self.plan(a, b)).collect();
        let nodes = 1 + kids.iter().map(|p| p.nodes).sum::<u32>();
        let leaves = direct + kids.iter().map(|p| p.leaves).sum::<u32>();
        Plan { nodes, leaves, kids }
    }

    /// Writes the subtree over `first..end`, planned by `plan`, into `out` (exactly its
    /// size); returns its bounds. A planned node lays out its own leaves, then each
    /// interior child's subtree, built in parallel; below that, the subtree is written
    /// depth first.
    fn fill(&self, first: usize, end: usize, plan: &Plan, out: Out<P::Leaf>) -> Aabb {
        if plan.kids.is_empty() {
            return self.depth_first(first, end, out.nodes, out.leaves, &mut (0, 0), out.base);
        }
        let kids = self.kids(first, end);
        let (node, mut nodes) = out.nodes.split_first_mut().expect("a subtree has a node");
        let (mut node_at, mut leaf_at) = (out.base.0 + 1, out.base.1);
        let mut refs = [0u32; WIDTH];
        let mut boxes = [Aabb::EMPTY; WIDTH];
        let mut leaves = out.leaves;
        // The leaves first, then one part per interior child.
        for (lane, &k) in kids.iter().enumerate() {
            if self.is_leaf(k) {
                (refs[lane], boxes[lane]) = self.leaf(k, &mut leaves, &mut leaf_at);
            }
        }
        let mut parts = Vec::with_capacity(plan.kids.len());
        let mut sub = plan.kids.iter();
        for (lane, &k) in kids.iter().enumerate() {
            if !self.is_leaf(k) {
                let p = sub.next().expect("a plan per interior child");
                let (n, rest) = std::mem::take(&mut nodes).split_at_mut(p.nodes as usize);
                let (l, rest_leaves) = std::mem::take(&mut leaves).split_at_mut(p.leaves as usize);
                (nodes, leaves) = (rest, rest_leaves);
                refs[lane] = node_at;
                parts.push((lane, k, p, Out { nodes: n, leaves: l, base: (node_at, leaf_at) }));
                (node_at, leaf_at) = (node_at + p.nodes, leaf_at + p.leaves);
            }
        }
        let built: Vec<(usize, Aabb)> =
            parts.into_par_iter().map(|(lane, (a, b), p, out)| (lane, self.fill(a, b, p, out))).collect();
        for (lane, b) in built {
            boxes[lane] = b;
        }
        self.write(node, &kids, &refs, &boxes)
    }

    /// Writes the subtree over `first..end` depth first: its node at `nodes[at.0]`, its
    /// leaves from `leaves[at.1]` on, advancing `at`; `base` is where `nodes` and
    /// `leaves` start in the whole arrays. Returns its bounds.
    fn depth_first(
        &self,
        first: usize,
        end: usize,
        nodes: &mut [Node],
        leaves: &mut [P::Leaf],
        at: &mut (usize, usize),
        base: (u32, u32),
    ) -> Aabb {
        let kids = self.kids(first, end);
        let here = at.0;
        at.0 += 1;
        let mut refs = [0u32; WIDTH];
        let mut boxes = [Aabb::EMPTY; WIDTH];
        for (lane, &k) in kids.iter().enumerate() {
            if self.is_leaf(k) {
                let mut leaf_at = base.1 + at.1 as u32;
                (refs[lane], boxes[lane]) = self.leaf(k, &mut &mut leaves[at.1..], &mut leaf_at);
                at.1 = (leaf_at - base.1) as usize;
            } else {
                refs[lane] = base.0 + at.0 as u32;
                boxes[lane] = self.depth_first(k.0, k.1, nodes, leaves, at, base);
            }
        }
        self.write(&mut nodes[here], &kids, &refs, &boxes)
    }

    /// Leaf `first..end`: its reference and bounds. A triangle leaf goes to the front of
    /// `leaves` (which then starts after it) as leaf number `*at` (then advanced).
    fn leaf(&self, (first, end): (usize, usize), leaves: &mut &mut [P::Leaf], at: &mut u32) -> (u32, Aabb) {
        if let Some(q) = self.prims.quadric(self.id(first)) {
            return (LEAF | QUADRICS | q, self.prims.bounds(self.id(first)));
        }
        let mut ids = [0; MAX_LEAF];
        for (k, i) in (first..end).enumerate() {
            ids[k] = self.id(i);
        }
        let (slot, rest) = std::mem::take(leaves).split_first_mut().expect("a slot per planned leaf");
        let bounds = self.prims.leaf(&ids[..end - first], slot);
        *leaves = rest;
        *at += 1;
        (LEAF | (*at - 1), bounds)
    }

    /// Writes the node of children `kids`, with references `refs` and boxes `boxes`, into
    /// `node`; returns its bounds.
    fn write(
        &self,
        node: &mut Node,
        kids: &[(usize, usize)],
        refs: &[u32; WIDTH],
        boxes: &[Aabb; WIDTH],
    ) -> Aabb {
        *node = Node::EMPTY;
        for lane in 0..kids.len() {
            node.set(lane, &boxes[lane], refs[lane]);
        }
        node.sort_octants();
        boxes.iter().fold(Aabb::EMPTY, |a, &b| a.union(b))
    }
}

#[cfg(test)]
mod tests {
    use super::spread;

    #[test]
    fn spread_moves_bit_k_to_bit_3k() {
        for k in 0..10 {
            assert_eq!(spread(1 << k), 1 << (3 * k));
        }
        assert_eq!(spread(0x3ff), 0x0924_9249);
        assert_eq!(spread(0x400), 0, "only the low 10 bits count");
    }
}

