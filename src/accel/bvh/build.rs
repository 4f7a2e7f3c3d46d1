//! Binned SAH construction (Wald 2007): at each node the primitive centroids are binned
//! along each axis into up to 32 bins ([`bins`]), and the split with the lowest surface-area cost
//! `C = C_trav + (A_L·⌈N_L/4⌉ + A_R·⌈N_R/4⌉)/A` is taken (the constant `C_trav` and the
//! division by the node's area `A` do not change which split wins, so neither is computed).
//! Costs count blocks of four primitives, which leaves test at once: a leaf of up to four
//! costs one block, less than any split, so every subtree of at most [`MAX_LEAF`] = 4
//! triangles becomes one leaf and every larger one is split. Quadrics and instances get a
//! leaf each, so their own box is tested before them.
//!
//! Primitives travel as 32-byte references (bounds and index) that are partitioned in
//! place, so every pass over a node reads memory in order: one pass bins all three axes,
//! one pass partitions and gathers the children's centroid bounds; the children's boxes
//! come from the bins. The two halves of a large node are built in parallel
//! (rayon::join) into disjoint parts of one preallocated node array, smaller subtrees
//! node after node; [`super::emit`] then collapses the binary tree into 8-wide nodes
//! ([`super::wide::open`]).

use crate::geometry::Aabb;
use crate::math::{BVec4A, Vec3, Vec4};
use glam::IVec4;
use rayon::prelude::*;

/// The most bins per axis (see [`bins`]).
const BINS: usize = 32;
/// Leaves hold at most this many primitives (one SIMD block).
pub const MAX_LEAF: usize = 4;
/// Nodes with fewer primitives than this are built on the current thread.
const PARALLEL_MIN: usize = 4096;
/// Nodes with at least this many primitives (2 MB of references, beyond the caches) are
/// binned on all threads, and partitioned with swaps only where a reference moves.
const PARALLEL_BINNING: usize = 1 << 16;
/// Nodes at this depth or deeper are split in half instead of by SAH (as are nodes without
/// a useful SAH split), so the binary tree is never deeper than `MAX_SAH_DEPTH + 32`
/// (halving at most 2³² primitives takes 32 levels).
pub const MAX_SAH_DEPTH: usize = 64;

/// A binary node in 32 bytes: its box and either its two children's indices in the build
/// array or (bit 31 of the second word set) its first primitive and count. All zeros is a
/// slot not (yet) written.
#[derive(Clone, Copy, Debug, bytemuck::Zeroable)]
pub struct BuildNode {
    pub bounds: Aabb,
    a: u32,
    b: u32,
}

const _: () = assert!(std::mem::size_of::<BuildNode>() == 32);

/// Marks a leaf in [`BuildNode`]'s second word.
const LEAF_NODE: u32 = 1 << 31;

impl BuildNode {
    fn leaf(bounds: Aabb, first: u32, count: u32) -> BuildNode {
        BuildNode { bounds, a: first, b: LEAF_NODE | count }
    }

    /// A leaf's `(first, count)`; `None` for an interior node.
    pub fn leaf_range(&self) -> Option<(u32, u32)> {
        (self.b & LEAF_NODE != 0).then_some((self.a, self.b & !LEAF_NODE))
    }

    /// An interior node's children.
    pub fn children(&self) -> [u32; 2] {
        [self.a, self.b]
    }
}

/// A box in SIMD registers; the `w` lane carries no meaning.
#[derive(Clone, Copy, Debug)]
struct Box4 {
    min: Vec4,
    max: Vec4,
}

impl Box4 {
    const EMPTY: Box4 = Box4 { min: Vec4::INFINITY, max: Vec4::NEG_INFINITY };

    fn union(self, o: Box4) -> Box4 {
        Box4 { min: self.min.min(o.min), max: self.max.max(o.max) }
    }

    fn grow(self, p: Vec4) -> Box4 {
        Box4 { min: self.min.min(p), max: self.max.max(p) }
    }

    /// `a` in the lanes where `mask` holds, `b` in the others.
    fn select(mask: BVec4A, a: Box4, b: Box4) -> Box4 {
        Box4 { min: Vec4::select(mask, a.min, b.min), max: Vec4::select(mask, a.max, b.max) }
    }

    fn aabb(self) -> Aabb {
        Aabb::new(self.min.truncate(), self.max.truncate())
    }
}

/// A primitive while building: its bounds, with its index in the `w` lane of `min`.
#[derive(Clone, Copy, Debug, bytemuck::Zeroable, bytemuck::Pod)]
#[repr(C)]
pub struct PrimRef {
    min: Vec4,
    max: Vec4,
}

impl PrimRef {
    /// A triangle's reference, or with `alone` one of a primitive that needs a leaf of
    /// its own (a quadric or an instance: tested apart from the four-triangle blocks).
    pub fn new(b: &Aabb, index: u32, alone: bool) -> PrimRef {
        PrimRef { min: b.min.extend(f32::from_bits(index)), max: b.max.extend(if alone { 1.0 } else { 0.0 }) }
    }

    fn alone(&self) -> bool {
        self.max.w != 0.0
    }

    pub fn index(&self) -> u32 {
        self.min.w.to_bits()
    }

    /// `min` with the index bits in `w` cleared: read as a float they are a denormal
    /// (for indices below 2²³), and arithmetic on a denormal costs a microcode assist of
    /// some hundred cycles on Intel CPUs (the binning then ran several times slower).
    /// Clearing is a bitwise select, no arithmetic.
    fn min(&self) -> Vec4 {
        Vec4::select(glam::BVec4A::new(true, true, true, false), self.min, Vec4::ZERO)
    }

    /// Twice the centroid (the factor cancels in the binning).
    fn centre2(&self) -> Vec4 {
        self.min() + self.max
    }

    fn bounds(&self) -> Box4 {
        Box4 { min: self.min(), max: self.max }
    }
}

/// Half the surface area of `b`.
pub fn area(b: &Aabb) -> f32 {
    let d = (b.max - b.min).max(Vec3::ZERO);
    d.x * d.y + d.y * d.z + d.z * d.x
}

/// A node's extent: its bounds and the bounds of its (doubled) centroids.
#[derive(Clone, Copy)]
pub struct Extent {
    bounds: Box4,
    centres: Box4,
}

impl Extent {
    const EMPTY: Extent = Extent { bounds: Box4::EMPTY, centres: Box4::EMPTY };

    pub fn of(refs: &[PrimRef]) -> Extent {
        refs.iter().fold(Extent::EMPTY, |e, r| e.add(r))
    }

    /// [`Extent::of`] on all threads (for the root: a pass over every reference).
    fn of_all(refs: &[PrimRef]) -> Extent {
        refs.par_iter().fold(|| Extent::EMPTY, Extent::add).reduce(|| Extent::EMPTY, Extent::union)
    }

    fn add(self, r: &PrimRef) -> Extent {
        Extent { bounds: self.bounds.union(r.bounds()), centres: self.centres.grow(r.centre2()) }
    }

    fn union(self, o: Extent) -> Extent {
        Extent { bounds: self.bounds.union(o.bounds), centres: self.centres.union(o.centres) }
    }
}

/// A built binary tree.
pub struct Tree {
    /// The nodes, root first; unused slots stay empty.
    pub nodes: Vec<BuildNode>,
    /// The primitive order: leaf `first..first + count` indexes into it.
    pub order: Vec<u32>,
    /// The references, no longer needed: their memory, for the caller to use again.
    pub refs: Vec<PrimRef>,
}

/// Builds the binary tree over `refs` (at least one). Fails only when memory cannot be
/// had.
pub fn build(mut refs: Vec<PrimRef>) -> Result<Tree, String> {
    let n = refs.len();
    // A subtree over k primitives uses at most 2k − 1 nodes (leaves of up to four make it
    // about 2k/3 in practice). Zeroed memory needs no fill pass, and the pages of slots
    // never used are never touched (see `subtree`).
    let mut nodes = crate::memory::try_zeroed((2 * n).max(2) - 1, "the BVH's build nodes")?;
    let extent = Extent::of_all(&refs);
    subtree(&mut refs, extent, 0, &mut nodes, 0, 0);
    let mut order = crate::memory::try_with_capacity(n, "the BVH's order")?;
    order.par_extend(refs.par_iter().map(PrimRef::index));
    Ok(Tree { nodes, order, refs })
}

/// Builds the subtree over `refs` (whose first element is primitive position `offset`)
/// into `nodes[0]` and the following slots (at most `2·refs.len() − 1` of them); `base` is
/// `nodes[0]`'s index in the whole build array. Returns how many slots it used: a subtree
/// built on one thread takes its slots one after the other, so the slots reserved for it
/// but not needed (about two thirds: leaves hold some four primitives) stay untouched, and
/// their pages are never faulted in. Only the halves of a node built in parallel start at
/// a reserved place.
fn subtree(
    refs: &mut [PrimRef],
    extent: Extent,
    offset: u32,
    nodes: &mut [BuildNode],
    base: u32,
    depth: usize,
) -> u32 {
    let bounds = extent.bounds.aabb();
    let Some((mid, left_extent, right_extent)) = split_or_halve(refs, &extent, depth < MAX_SAH_DEPTH) else {
        nodes[0] = BuildNode::leaf(bounds, offset, refs.len() as u32);
        return 1;
    };
    let (left, right) = refs.split_at_mut(mid);
    let (head, rest) = nodes.split_at_mut(1);
    let right_offset = offset + mid as u32;
    let left_base = base + 1;
    let (left_slots, right_slots) = if left.len() + right.len() >= PARALLEL_MIN {
        let reserved = 2 * left.len() - 1;
        let (left_nodes, right_nodes) = rest.split_at_mut(reserved);
        let right_base = left_base + reserved as u32;
        let (_, right_slots) = rayon::join(
            || subtree(left, left_extent, offset, left_nodes, left_base, depth + 1),
            || subtree(right, right_extent, right_offset, right_nodes, right_base, depth + 1),
        );
        (reserved as u32, right_slots)
    } else {
        let left_slots = subtree(left, left_extent, offset, rest, left_base, depth + 1);
        let right_nodes = &mut rest[left_slots as usize..];
        let right_base = left_base + left_slots;
        (left_slots, subtree(right, right_extent, right_offset, right_nodes, right_base, depth + 1))
    };
    head[0] = BuildNode { bounds, a: left_base, b: left_base + left_slots };
    1 + left_slots + right_slots
}

/// The split of a node over `refs` (applied, as [`sah_split`]): by SAH when `sah` holds,
/// else (or without a useful SAH split) in the middle of the list; `None` for a leaf.
pub fn split_or_halve(refs: &mut [PrimRef], extent: &Extent, sah: bool) -> Option<(usize, Extent, Extent)> {
    let split = if sah { sah_split(refs, extent) } else { None };
    split.or_else(|| {
        (!is_leaf(refs)).then(|| {
            let mid = refs.len() / 2;
            (mid, Extent::of(&refs[..mid]), Extent::of(&refs[mid..]))
        })
    })
}

/// Whether `refs` make one leaf: at most [`MAX_LEAF`] triangles, or one primitive that
/// needs a leaf of its own.
fn is_leaf(refs: &[PrimRef]) -> bool {
    refs.len() == 1 || refs.len() <= MAX_LEAF && !refs.iter().any(PrimRef::alone)
}

/// The best binned-SAH split of `refs`, applied: returns where the right half starts and
/// both halves' extents; `None` for a leaf ([`is_leaf`]) or when the centroids coincide.
fn sah_split(refs: &mut [PrimRef], extent: &Extent) -> Option<(usize, Extent, Extent)> {
    if is_leaf(refs) {
        return None;
    }
    // Small nodes use few bins: arrays sized for them (their setup costs more than binning
    // a handful of references).
    match bins(refs.len()) {
        0..=8 => sah_split_in::<8>(refs, extent),
        9..=16 => sah_split_in::<16>(refs, extent),
        _ => sah_split_in::<BINS>(refs, extent),
    }
}

/// Per bin: how many references it holds on each axis (`counts[bin][axis]`) and their
/// bounds (`boxes[axis][bin]`).
struct Bins<const B: usize> {
    counts: [[i32; 4]; B],
    boxes: [[Box4; B]; 3],
}

impl<const B: usize> Bins<B> {
    const EMPTY: Bins<B> = Bins { counts: [[0; 4]; B], boxes: [[Box4::EMPTY; B]; 3] };

    /// Adds `refs`, each in its bin per axis, `bin(r)`.
    #[inline(always)]
    fn add_all(&mut self, refs: &[PrimRef], bin: impl Fn(&PrimRef) -> [usize; 4]) {
        for r in refs {
            let (b, bounds) = (bin(r), r.bounds());
            for (axis, &b) in b.iter().take(3).enumerate() {
                self.counts[b][axis] += 1;
                self.boxes[axis][b] = self.boxes[axis][b].union(bounds);
            }
        }
    }

    fn merge(mut self, o: Bins<B>) -> Bins<B> {
        for b in 0..B {
            for axis in 0..3 {
                self.counts[b][axis] += o.counts[b][axis];
                self.boxes[axis][b] = self.boxes[axis][b].union(o.boxes[axis][b]);
            }
        }
        self
    }
}

/// The lowest-cost split of `n` references binned into the first `bins` of `binned`'s `B`
/// bins per axis: its axis and the first bin of its right
/// side (`None` when every split leaves a side empty). Both sweeps over the bins take the
/// three axes at once, one per SIMD lane: right to left, each bin's right-side area `A_R`;
/// left to right, the whole cost and the best bin so far. The first lowest cost wins, on
/// the lowest axis.
fn best_split<const B: usize>(bins: usize, n: i32, binned: &Bins<B>) -> Option<(usize, usize)> {
    let Bins { counts, boxes } = binned;
    let grow = |acc: &mut [Box4; 3], b: usize| {
        for (axis, a) in acc.iter_mut().enumerate() {
            *a = a.union(boxes[axis][b]);
        }
    };
    let mut right = [Vec4::ZERO; B];
    let mut acc = [Box4::EMPTY; 3];
    for b in (1..bins).rev() {
        grow(&mut acc, b);
        right[b] = areas(&acc);
    }
    let (mut best, mut best_bin) = (Vec4::INFINITY, Vec4::ZERO);
    let (mut acc, mut in_left) = ([Box4::EMPTY; 3], IVec4::ZERO);
    for (b, right) in right.iter().enumerate().take(bins).skip(1) {
        grow(&mut acc, b - 1);
        in_left += IVec4::from_array(counts[b - 1]);
        let (left_blocks, right_blocks) = (blocks4(in_left), blocks4(IVec4::splat(n) - in_left));
        let cost = areas(&acc) * left_blocks + *right * right_blocks;
        let split = left_blocks.cmpgt(Vec4::ZERO) & right_blocks.cmpgt(Vec4::ZERO);
        let better = split & cost.cmplt(best);
        best = Vec4::select(better, cost, best);
        best_bin = Vec4::select(better, Vec4::splat(b as f32), best_bin);
    }
    let axis = (0..3).filter(|&a| best[a] < f32::INFINITY).min_by(|&x, &y| best[x].total_cmp(&best[y]))?;
    Some((axis, best_bin[axis] as usize))
}

/// The half areas of three boxes, one per lane (the `w` lane is 0): each
/// `d.x·d.y + d.y·d.z + d.z·d.x` of its extent `d`, as [`area`] computes it.
fn areas(b: &[Box4; 3]) -> Vec4 {
    let d = |k: usize| (b[k].max - b[k].min).max(Vec4::ZERO);
    let t = glam::Mat4::from_cols(d(0), d(1), d(2), Vec4::ZERO).transpose();
    let (x, y, z) = (t.x_axis, t.y_axis, t.z_axis);
    x * y + y * z + z * x
}

/// The blocks of [`MAX_LEAF`] that `n` primitives fill, `⌈n/4⌉`, per lane.
fn blocks4(n: IVec4) -> Vec4 {
    ((n + IVec4::splat(3)) >> 2i32).as_vec4()
}

/// How many bins a node of `n` references uses per axis: `min(32, 4 + ⌊n/20⌋)`, as
/// Embree's binned SAH (`BinMapping`). A small node's few references then decide among
/// few candidate planes: the sweeps over the bins, which cost as much as binning the
/// references when each has a bin of its own, shrink with them, and the trees come out
/// no worse (surface-area cost of the dragon 5.910 with one bin per reference up to 32,
/// 5.904 with these; BENCHMARKS.md).
fn bins(n: usize) -> usize {
    (4 + n / 20).min(BINS)
}

/// [`sah_split`] with arrays of `B ≥ bins(n)` bins.
fn sah_split_in<const B: usize>(refs: &mut [PrimRef], extent: &Extent) -> Option<(usize, Extent, Extent)> {
    let n = refs.len();
    let bins = bins(n);
    let lo = extent.centres.min;
    let size = extent.centres.max - lo;
    let scale = Vec4::select(size.cmpgt(Vec4::ZERO), Vec4::splat(bins as f32 * 0.9999) / size, Vec4::ZERO);
    // The bin of a centroid per axis, `x = (c − lo)·scale ∈ [0, 0.9999·bins]` rounded down:
    // `x − ½` (clamped to the bins) rounded to nearest by adding 1.5·2²³ (where floats are
    // spaced 1 apart), which leaves the integer in the low 22 mantissa bits: four lanes at
    // once, without saturating float-to-int conversions.
    let (last, round) = (Vec4::splat(bins as f32 - 1.0), Vec4::splat((3 << 22) as f32));
    let half = Vec4::splat(0.5);
    let rounded = |c: Vec4| ((c - lo) * scale - half).max(Vec4::ZERO).min(last) + round;
    let bin = |r: &PrimRef| -> [usize; 4] {
        bytemuck::cast::<Vec4, [u32; 4]>(rounded(r.centre2())).map(|x| (x & 0x3f_ffff) as usize)
    };
    // Large nodes (those near the root, where few subtrees are built side by side) are
    // binned on all threads, in chunks whose bins are then merged.
    let mut binned = Bins::<B>::EMPTY;
    if n >= PARALLEL_BINNING {
        let chunk = |refs: &[PrimRef]| {
            let mut binned = Bins::EMPTY;
            binned.add_all(refs, bin);
            binned
        };
        binned = refs.par_chunks(PARALLEL_BINNING / 4).map(chunk).reduce(|| Bins::EMPTY, Bins::merge);
    } else {
        binned.add_all(refs, bin);
    }
    let (axis, boundary) = best_split(bins, n as i32, &binned)?;
    let side = |range: std::ops::Range<usize>| range.fold(Box4::EMPTY, |a, b| a.union(binned.boxes[axis][b]));
    let (left_box, right_box) = (side(0..boundary), side(boundary..bins));
    // Partition (a Lomuto partition; within the caches without branches: its swap always
    // happens, and with `i` not advanced it swaps two references of the right side),
    // gathering each side's centroid bounds on the way. The bins as `bin` computes them,
    // as floats (removing the rounding constant is exact), compared with the boundary on
    // all lanes at once.
    let boundary4 = Vec4::splat(boundary as f32);
    let (mut i, mut left_centres, mut right_centres) = (0, Box4::EMPTY, Box4::EMPTY);
    for j in 0..n {
        let r = refs[j];
        let c = r.centre2();
        let k = rounded(c) - round;
        let left = (k.cmplt(boundary4).bitmask() >> axis) & 1 != 0;
        let grown = (left_centres.grow(c), right_centres.grow(c));
        let mask = BVec4A::splat(left);
        left_centres = Box4::select(mask, grown.0, left_centres);
        right_centres = Box4::select(mask, right_centres, grown.1);
        if n >= PARALLEL_BINNING {
            // Beyond the caches, writing only what moves saves memory traffic.
            if left {
                refs.swap(i, j);
                i += 1;
            }
        } else {
            refs[j] = refs[i];
            refs[i] = r;
            i += left as usize;
        }
    }
    Some((
        i,
        Extent { bounds: left_box, centres: left_centres },
        Extent { bounds: right_box, centres: right_centres },
    ))
}
