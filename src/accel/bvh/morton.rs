//! The fast build (linear BVH, Lauterbach et al. 2009; Karras 2012): every primitive's
//! centroid quantized to 10 bits per axis relative to the bounds of everything, its bits
//! interleaved into a 30-bit Morton code; the codes, each paired with its primitive in one
//! 64-bit key, sorted in parallel; then the hierarchy read off the sorted codes, top down:
//! a range splits where its highest differing code bit turns from 0 to 1 (a binary search),
//! or in the middle when all its codes are equal.
//!
//! The 8-wide nodes are written directly ([`super::emit`]), without a binary tree in
//! between: a node's range is split, and its largest child split again, until it has
//! eight children or only leaves (ranges of at most four triangles, or one primitive that
//! needs a leaf of its own); boxes come bottom up from the primitives. Ranges of at least
//! [`PARALLEL_MIN`] primitives build their children's subtrees in parallel.
//!
//! Each split clears one code bit or halves a range of equal codes, so no path is deeper
//! than `30 + 32` binary levels, within the traversal stack's bound.

use super::build::MAX_LEAF;
use super::emit::Source;
use super::wide::{Node, WIDTH};
use crate::geometry::Aabb;
use crate::math::Vec3;
use crate::memory::try_with_capacity;
use arrayvec::ArrayVec;
use rayon::prelude::*;
use rdst::{RadixKey, RadixSort};

/// Ranges with at least this many primitives build their children in parallel.
const PARALLEL_MIN: usize = 1 << 15;

/// What the build needs to know of the primitives `0..n`, and how it makes a leaf.
pub trait Prims: Sync {
    /// A leaf of up to [`MAX_LEAF`] triangles.
    type Leaf: Send + bytemuck::Zeroable;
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
pub fn build<P: Prims>(n: u32, prims: &P) -> Result<(Vec<Node>, Vec<P::Leaf>), String> {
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
    super::emit::emit(&Builder { keys: &keys, prims }, (0, keys.len()))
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
}

impl<P: Prims> Source for Builder<'_, P> {
    /// A range of the sorted keys.
    type Part = (usize, usize);
    type Leaf = P::Leaf;

    /// At most [`MAX_LEAF`] triangles, or one primitive that needs a leaf of its own.
    fn is_leaf(&self, (first, end): (usize, usize)) -> bool {
        end - first == 1
            || end - first <= MAX_LEAF && (first..end).all(|i| self.prims.quadric(self.id(i)).is_none())
    }

    /// The range split, then its largest child that is no leaf, until there are eight or
    /// only leaves.
    fn kids(&self, range: (usize, usize)) -> ArrayVec<(usize, usize), WIDTH> {
        let mut kids: ArrayVec<(usize, usize), WIDTH> = ArrayVec::new();
        kids.push(range);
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

    fn quadric(&self, (first, _): (usize, usize)) -> Option<(u32, Aabb)> {
        let id = self.id(first);
        self.prims.quadric(id).map(|q| (q, self.prims.bounds(id)))
    }

    fn leaf(&self, (first, end): (usize, usize), leaf: &mut P::Leaf) -> Aabb {
        let mut ids = [0; MAX_LEAF];
        for (k, i) in (first..end).enumerate() {
            ids[k] = self.id(i);
        }
        self.prims.leaf(&ids[..end - first], leaf)
    }

    fn parallel(&self, (first, end): (usize, usize)) -> bool {
        end - first >= PARALLEL_MIN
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
