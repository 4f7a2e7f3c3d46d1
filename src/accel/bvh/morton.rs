//! The fast build (linear BVH, Lauterbach et al. 2009; Karras 2012), per group of
//! primitives (each mesh's triangles, all quadrics), as Embree's fast build is per
//! geometry: every primitive's centroid quantized to 10 bits per axis relative to its
//! group's bounds, its bits interleaved into a 30-bit Morton code; the codes, each paired
//! with its primitive in one 64-bit key, sorted in parallel, group by group; then the
//! hierarchy read off the sorted codes, top down: a range of several groups splits between
//! two of them (the groups ordered along a Morton curve of their centres, the split that
//! minimizes the surface area heuristic `A(left)·N(left) + A(right)·N(right)`); a range
//! within one group where its highest differing code bit turns from 0 to 1 (a binary
//! search), or in the middle when all its codes are equal.
//!
//! Groups matter because one lattice over everything fails a detailed model on a large
//! floor: the floor's few big triangles fall among the model's and widen its subtrees'
//! boxes to the floor's size (the dragon over its floor box: a tree of SAH cost 10.4
//! against 5.9 for the SAH build; per group, 6.3).
//!
//! The bottom of the tree is no Morton tree: each range of at most [`treelet::TREELET`]
//! primitives of one group that the splits reach is ordered by a binned SAH tree of its own
//! ([`treelet`]; the 16 merged dragons' tree SAH cost 16.1 → 7.5 against 7.4 for the full
//! build, the fast build's time 1.0 → 2.3 s, its render a quarter quicker: BENCHMARKS.md).
//!
//! The 8-wide nodes are written directly ([`super::emit`]), without a binary tree in
//! between: a node's range is split, and its largest child split again, until it has
//! eight children or only leaves (ranges of at most four triangles, or one primitive that
//! needs a leaf of its own); boxes come bottom up from the primitives. Ranges of at least
//! [`PARALLEL_MIN`] primitives build their children's subtrees in parallel.
//!
//! Each split above the treelets within a group clears one code bit or halves a range of
//! equal codes, so a treelet starts at most `30 + 20` binary levels below its group (20
//! halvings bring any range below 2³² to [`treelet::TREELET`]); above the groups, ranges of
//! more than [`SAH_GROUPS`] groups split the same way over the groups' codes (`30 + 32`
//! levels at most), smaller ones by SAH (at most `SAH_GROUPS − 1` levels). A treelet's SAH
//! levels stop where its halvings ([`treelet::HALVINGS`]) would pass
//! [`super::wide::MAX_DEPTH`].

use super::build::{area, PrimRef, MAX_LEAF};
use super::emit::{Source, WideNode};
use super::treelet;
use super::wide::{MAX_DEPTH, WIDTH};
use crate::geometry::Aabb;
use crate::math::Vec3;
use crate::memory::{try_with_capacity, try_zeroed};
use arrayvec::ArrayVec;
use rayon::prelude::*;
use rdst::{RadixKey, RadixSort};
use std::ops::Range;

/// Ranges with at least this many primitives build their children in parallel.
const PARALLEL_MIN: usize = 1 << 15;

/// A child of at most this many primitives within a larger range is kept whole while the
/// range's node is filled: it becomes one node of up to eight full leaves (`kids`).
pub const FULL_LEAVES: usize = 8 * MAX_LEAF;

/// A range of at most this many groups splits by the surface area heuristic; a larger one
/// at the highest differing bit of the groups' codes (a sweep over its groups would cost
/// time quadratic in their number).
pub const SAH_GROUPS: usize = 32;

/// Primitives that the build orders on their own lattice: ids `ids`, within `bounds`.
pub struct Group {
    pub ids: Range<u32>,
    pub bounds: Aabb,
}

/// What the build needs to know of the primitives, and how it makes a leaf.
pub trait Prims: Sync {
    /// A leaf of up to [`MAX_LEAF`] triangles.
    type Leaf: Send + Sync + bytemuck::Pod;
    type Node: WideNode;
    /// Whether leaves are ranges of the primitive order (the sorted keys' ids).
    const RANGES: bool;
    /// The groups, none empty, together the ids `0..n` (at least one).
    fn groups(&self) -> Result<Vec<Group>, String>;
    /// Primitive `id`'s bounds.
    fn bounds(&self, id: u32) -> Aabb;
    /// Calls `f` with the centre of each primitive's bounds, `ids` (within one group) in order.
    fn centres(&self, ids: Range<u32>, f: impl FnMut(Vec3));
    /// For a primitive that needs a leaf of its own, its quadric index.
    fn quadric(&self, id: u32) -> Option<u32>;
    /// Writes the leaf of triangles `ids` (1 to [`MAX_LEAF`]) into `leaf`; returns its
    /// bounds, from the same read of each triangle (they are read in Morton order, not
    /// the mesh's: once is what pays).
    fn leaf(&self, ids: &[u32], leaf: &mut Self::Leaf) -> Aabb;
    /// Hints that triangle `id`'s vertex indices (`corners: false`) or its corners (whose
    /// indices should be cached by then) will soon be read; nothing for other primitives.
    fn prefetch(&self, id: u32, corners: bool);
}

/// Builds the tree over the primitives: its 8-wide nodes, root first, its triangle leaves
/// and, for ranges, the primitive order. Fails only when memory cannot be had.
pub fn build<P: Prims>(prims: &P) -> Result<Built<P>, String> {
    // The groups along a Morton curve of their centres (then by first id: the same order
    // on every run).
    let mut groups = prims.groups()?;
    let lattice = Lattice::new(groups.iter().fold(Aabb::EMPTY, |b, g| b.union(g.bounds)));
    let code = |g: &Group| lattice.code(g.bounds.centre());
    groups.sort_unstable_by_key(|g| (code(g), g.ids.start));
    let mut codes = try_with_capacity(groups.len(), "the BVH's groups")?;
    codes.extend(groups.iter().map(code));
    let mut starts = try_with_capacity(groups.len() + 1, "the BVH's groups")?;
    starts.push(0);
    starts.extend(groups.iter().scan(0, |end, g| {
        *end += g.ids.len();
        Some(*end)
    }));
    // Each group's keys in its own part of the array, sorted there.
    let mut keys: Vec<Key> = try_zeroed(starts[groups.len()], "the BVH's Morton codes")?;
    let mut parts = Vec::new();
    let mut rest = &mut keys[..];
    for g in &groups {
        let (part, tail) = std::mem::take(&mut rest).split_at_mut(g.ids.len());
        parts.push((g, part));
        rest = tail;
    }
    parts.into_par_iter().for_each(|(g, part)| sort_group(g, part, prims));
    let splits = Splits { groups: &groups, starts, codes };
    let mut gaps = try_zeroed(keys.len(), "the BVH's treelets")?;
    order_treelets((&splits, prims), &mut keys, &mut gaps, 0, 0);
    let builder = Builder { keys: &keys, gaps: &gaps, prims, splits };
    // No buffer is free for the leaves: the keys are read while they are made.
    let (nodes, leaves) = super::emit::emit(&builder, (0, keys.len() as u32), Vec::<u8>::new())?;
    drop(builder);
    drop(gaps);
    Ok((nodes, leaves, if P::RANGES { order_in_place(keys) } else { Vec::new() }))
}

/// The nodes, the leaves and (for ranges) the primitive order.
pub type Built<P> = (Vec<<P as Prims>::Node>, Vec<<P as Prims>::Leaf>, Vec<u32>);

/// Fills `keys` with group `g`'s primitives, sorted: by code (a parallel radix sort over
/// its four bytes), then equal codes by id: the same order on every run and with any
/// number of threads. (Ordering a run of equal codes along a lattice of its own, as
/// Embree's `recreateMortonCodes` does, left the trees' SAH cost as it was and cost a
/// large part of the build time: not done; BENCHMARKS.md, "Huge meshes".)
fn sort_group<P: Prims>(g: &Group, keys: &mut [Key], prims: &P) {
    let lattice = Lattice::new(g.bounds);
    const CHUNK: usize = 1 << 12;
    keys.par_chunks_mut(CHUNK).enumerate().for_each(|(c, chunk)| {
        let first = g.ids.start + (c * CHUNK) as u32;
        let ids = first..first + chunk.len() as u32;
        let mut slots = chunk.iter_mut().zip(first..);
        prims.centres(ids, |p| {
            let (k, id) = slots.next().expect("a key per primitive");
            *k = Key { id, code: lattice.code(p) };
        });
    });
    keys.radix_sort_unstable();
    keys.par_chunk_by_mut(|a, b| a.code() == b.code()).for_each(|run| run.sort_unstable_by_key(|k| k.id));
}

/// A lattice of 2¹⁰ cells per axis over a box, and the 30-bit Morton code of the cell a
/// point of the box falls in.
struct Lattice {
    min: Vec3,
    scale: Vec3,
}

impl Lattice {
    fn new(bounds: Aabb) -> Lattice {
        let size = bounds.max - bounds.min;
        let scale = Vec3::select(size.cmpgt(Vec3::ZERO), Vec3::splat(1023.999) / size, Vec3::ZERO);
        Lattice { min: bounds.min, scale }
    }

    fn code(&self, p: Vec3) -> u32 {
        let q = ((p - self.min) * self.scale).clamp(Vec3::ZERO, Vec3::splat(1023.0)).as_uvec3();
        spread(q.x) << 2 | spread(q.y) << 1 | spread(q.z)
    }
}

/// A primitive's id and Morton code, 4-byte aligned: the sorted keys become the primitive
/// order in place ([`order_in_place`]).
#[derive(Clone, Copy, Debug, bytemuck::Zeroable, bytemuck::Pod)]
#[repr(C)]
struct Key {
    id: u32,
    code: u32,
}

impl Key {
    fn code(self) -> u32 {
        self.code
    }

    fn id(self) -> u32 {
        self.id
    }
}

/// The sorted keys' ids in their memory: id `i` is written over the first half of key
/// `i / 2`, already read (one pass in order), then the allocation is cut to the ids
/// (glibc shrinks a large block in place). No second array of 4 bytes a primitive is needed
/// beside the keys.
fn order_in_place(mut keys: Vec<Key>) -> Vec<u32> {
    let n = keys.len();
    keys.shrink_to_fit();
    let mut words: Vec<u32> = bytemuck::allocation::cast_vec(keys);
    for i in 0..n {
        words[i] = words[2 * i];
    }
    words.truncate(n);
    words.shrink_to_fit();
    words
}

impl RadixKey for Key {
    /// The code's bytes only (level 0 the least significant).
    const LEVELS: usize = 4;

    #[inline]
    fn get_level(&self, level: usize) -> u8 {
        (self.code >> (8 * level)) as u8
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

/// Ranges of at least this many primitives order their halves' treelets in parallel.
const PARALLEL_TREELETS: usize = 1 << 15;

/// Orders every treelet within `keys` (the range starting at key `first`, `depth` binary
/// levels below the root) by its SAH tree, writing its splits into `gaps`
/// ([`treelet::order`]); ranges above the treelets split as the emitter will split them.
/// A treelet's references are gathered in key order (the mesh's reads hinted ahead, as
/// the leaves'), and their ids written back into the keys once ordered (the codes stay
/// where they are: only ranges above the treelets read them).
fn order_treelets<P: Prims>(
    (splits, prims): (&Splits, &P),
    keys: &mut [Key],
    gaps: &mut [u8],
    first: usize,
    depth: usize,
) {
    let Some(mid) = splits.split(keys, first) else {
        let id = |i: usize| keys.get(i).map(|k| k.id);
        let mut refs: Vec<PrimRef> = (0..keys.len())
            .map(|i| {
                super::prefetch::ahead(i..i + 1, id, |id, corners| prims.prefetch(id, corners));
                let id = keys[i].id;
                PrimRef::new(&prims.bounds(id), id, prims.quadric(id).is_some())
            })
            .collect();
        // The SAH levels leave room for the halvings below them within `MAX_DEPTH`; the
        // Morton splits above a treelet take at most `62 + 31 + 50` levels.
        let sah_levels = (MAX_DEPTH - treelet::HALVINGS).saturating_sub(depth);
        treelet::order(&mut refs, gaps, sah_levels);
        for (k, r) in keys.iter_mut().zip(&refs) {
            k.id = r.index();
        }
        return;
    };
    let n = keys.len();
    let (left, right) = keys.split_at_mut(mid - first);
    let (left_gaps, right_gaps) = gaps.split_at_mut(mid - first);
    let (mut l, mut r) = (
        move || order_treelets((splits, prims), left, left_gaps, first, depth + 1),
        move || order_treelets((splits, prims), right, right_gaps, mid, depth + 1),
    );
    if n >= PARALLEL_TREELETS {
        rayon::join(l, r);
    } else {
        l();
        r();
    }
}

/// How the ranges above the treelets split: by the groups, and within one by the codes.
struct Splits<'a> {
    /// The groups in key order, where their keys start (and, last, the end of all), and
    /// the codes of their centres.
    groups: &'a [Group],
    starts: Vec<usize>,
    codes: Vec<u32>,
}

impl Splits<'_> {
    /// Where the range of `keys` (not a leaf) that starts at key `first` splits; `None`
    /// for a treelet: at most [`treelet::TREELET`] primitives of one group.
    fn split(&self, keys: &[Key], first: usize) -> Option<usize> {
        // The groups the range touches: all of each when it touches several.
        let a = self.starts.partition_point(|&s| s <= first) - 1;
        let b = self.starts.partition_point(|&s| s < first + keys.len());
        match b - a {
            1 if keys.len() <= treelet::TREELET => None,
            1 => Some(first + split_sorted(keys, |k| k.code())),
            n if n <= SAH_GROUPS => Some(self.split_by_sah(a, b)),
            _ => Some(self.starts[a + split_sorted(&self.codes[a..b], |&c| c)]),
        }
    }

    /// Between groups `a..b` (2 to [`SAH_GROUPS`] of them): after the group `k` that
    /// minimizes `A(a..k)·N(a..k) + A(k..b)·N(k..b)`.
    fn split_by_sah(&self, a: usize, b: usize) -> usize {
        let mut right = [0.0f32; SAH_GROUPS];
        let mut bounds = Aabb::EMPTY;
        for k in (a + 1..b).rev() {
            bounds = bounds.union(self.groups[k].bounds);
            right[k - a] = area(&bounds) * (self.starts[b] - self.starts[k]) as f32;
        }
        let mut left = Aabb::EMPTY;
        let mut best = (f32::INFINITY, a + 1);
        for k in a + 1..b {
            left = left.union(self.groups[k - 1].bounds);
            let cost = area(&left) * (self.starts[k] - self.starts[a]) as f32 + right[k - a];
            if cost < best.0 {
                best = (cost, k);
            }
        }
        self.starts[best.1]
    }
}

struct Builder<'a, P> {
    keys: &'a [Key],
    /// The treelets' splits ([`treelet`]).
    gaps: &'a [u8],
    prims: &'a P,
    splits: Splits<'a>,
}

impl<P: Prims> Builder<'_, P> {
    fn id(&self, i: usize) -> u32 {
        self.keys[i].id()
    }

    /// Where `first..end` (not a leaf) splits.
    fn split(&self, first: usize, end: usize) -> usize {
        let split = self.splits.split(&self.keys[first..end], first);
        split.unwrap_or_else(|| first + treelet::split(&self.gaps[first..end]))
    }
}

/// Where `items` (at least two, sorted by `code`) split: before the first whose code has
/// the highest bit in which the codes differ set, or in the middle when they are equal.
fn split_sorted<T>(items: &[T], code: impl Fn(&T) -> u32) -> usize {
    let (a, b) = (code(&items[0]), code(&items[items.len() - 1]));
    if a == b {
        return items.len() / 2;
    }
    let bit = 1u32 << (31 - (a ^ b).leading_zeros());
    items.partition_point(|t| code(t) & bit == 0)
}

impl<P: Prims> Source for Builder<'_, P> {
    /// A range of the sorted keys (fewer than 2³² of them: `MAX_PRIMITIVES`).
    type Part = (u32, u32);
    type Leaf = P::Leaf;
    type Node = P::Node;
    const RANGES: bool = P::RANGES;

    fn range(&self, (first, end): (u32, u32)) -> (u32, u32) {
        (first, end - first)
    }

    /// At most [`MAX_LEAF`] triangles, or one primitive that needs a leaf of its own.
    fn is_leaf(&self, (first, end): (u32, u32)) -> bool {
        let (first, end) = (first as usize, end as usize);
        end - first == 1
            || end - first <= MAX_LEAF && (first..end).all(|i| self.prims.quadric(self.id(i)).is_none())
    }

    /// The range split, then its largest child that is no leaf, until there are eight or
    /// only leaves. In a range of more than [`FULL_LEAVES`], the children of at most that
    /// many come after every larger one, and the smallest first: each such child becomes
    /// one node of up to eight full leaves, and a lane left over goes to the child nearest
    /// to being leaves. Always opening the largest filled the eight lanes with ranges of 5
    /// to 8 triangles, each then a node of two leaves: 7.0 M of the 223 M dragons' 18.6 M
    /// nodes had two lanes, 3.2 leaves a node on average.
    fn kids(&self, range: (u32, u32)) -> ArrayVec<(u32, u32), WIDTH> {
        // Each child with its priority to be opened, 0 for a leaf (known once it is made).
        let whole = (range.1 - range.0) as usize <= FULL_LEAVES;
        let open = |r: (u32, u32)| -> u64 {
            let size = u64::from(r.1 - r.0);
            if self.is_leaf(r) {
                0
            } else if whole || size > FULL_LEAVES as u64 {
                (2 << 32) + size
            } else {
                (1 << 32) + FULL_LEAVES as u64 - size
            }
        };
        let mut kids: ArrayVec<((u32, u32), u64), WIDTH> = ArrayVec::new();
        kids.push((range, open(range)));
        while !kids.is_full() {
            let (k, &(_, priority)) = kids.iter().enumerate().max_by_key(|(_, &(_, p))| p).expect("a child");
            if priority == 0 {
                break;
            }
            let (a, b) = kids[k].0;
            let mid = self.split(a as usize, b as usize) as u32;
            kids[k] = ((a, mid), open((a, mid)));
            kids.insert(k + 1, ((mid, b), open((mid, b))));
        }
        kids.into_iter().map(|(range, _)| range).collect()
    }

    fn quadric(&self, (first, _): (u32, u32)) -> Option<(u32, Aabb)> {
        let id = self.id(first as usize);
        self.prims.quadric(id).map(|q| (q, self.prims.bounds(id)))
    }

    fn leaf(&self, (first, end): (u32, u32), leaf: &mut P::Leaf) -> Aabb {
        let (first, end) = (first as usize, end as usize);
        // Leaves are made in key order.
        let id = |i: usize| self.keys.get(i).map(|k| k.id());
        super::prefetch::ahead(first..end, id, |id, corners| self.prims.prefetch(id, corners));
        let mut ids = [0; MAX_LEAF];
        for (k, i) in (first..end).enumerate() {
            ids[k] = self.id(i);
        }
        self.prims.leaf(&ids[..end - first], leaf)
    }

    fn parallel(&self, (first, end): (u32, u32)) -> bool {
        (end - first) as usize >= PARALLEL_MIN
    }

    /// A child range by its end: it begins where its previous sibling ends (the first
    /// child, where its parent begins).
    fn record(&self, (_, end): (u32, u32)) -> u32 {
        end
    }

    fn start(&self, (first, _): (u32, u32)) -> u32 {
        first
    }

    fn restore(&self, previous: u32, end: u32) -> (u32, u32) {
        (previous, end)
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
