//! 8-wide nodes: each holds up to eight children, their boxes in structure-of-arrays form
//! for one 8-lane slab test (the layout of Embree's BVH8, one AVX register per plane). The
//! binary SAH tree is collapsed into them by [`open`]: repeatedly the child with the
//! largest surface area, until a node has eight children or only leaves.
//!
//! Each node also stores, for each of the eight ray octants (the signs of the direction's
//! components), its children sorted front to back along that octant's diagonal: the
//! traversal reads the order instead of sorting the hit children per ray.

use super::build::{area, BuildNode};
use crate::geometry::Aabb;
use arrayvec::ArrayVec;

/// Children per node.
pub const WIDTH: usize = 8;

/// No path from the root to a leaf is longer than this many nodes, with either builder:
/// the SAH build's binary tree is at most `MAX_SAH_DEPTH + 32` levels deep, and the
/// Morton build's `62 + 31` above its groups, `50` within one above its treelets and the
/// treelets' halvings below their SAH levels (see [`super::morton`]); a wide node spans at
/// least one binary level.
pub const MAX_DEPTH: usize = 160;
const _: () = assert!(
    super::build::MAX_SAH_DEPTH + 32 <= MAX_DEPTH && 62 + 31 + 50 + super::treelet::HALVINGS <= MAX_DEPTH
);

/// A child reference: an interior node index, or (bit 31) a leaf: the index of a leaf of
/// triangles, or (bit 30 set too) of a primitive that is not a triangle.
pub const LEAF: u32 = 1 << 31;
pub const QUADRICS: u32 = 1 << 30;
pub const INDEX: u32 = QUADRICS - 1;

/// What an unused lane refers to (its box is empty, so no ray reaches it).
const UNUSED: u32 = u32::MAX;

/// Eight child boxes (lanes), their references and their per-octant order.
#[derive(Clone, Copy, Debug, PartialEq, bytemuck::Zeroable, bytemuck::Pod)]
#[repr(C, align(64))]
pub struct Node {
    /// The child boxes' planes: `planes[2k]` the lower and `planes[2k + 1]` the upper
    /// bound on axis `k`, one lane per child. An unused lane holds the empty box
    /// (`+∞` lower, `−∞` upper), which every ray misses.
    pub planes: [[f32; WIDTH]; 6],
    pub child: [u32; WIDTH],
    /// For octant `o` (bit `k` set: the direction's component `k` is negative), the
    /// lanes front to back, 3 bits each, nearest in the lowest bits.
    pub order: [u32; 8],
}

const _: () = assert!(std::mem::size_of::<Node>() == 256);

impl Node {
    pub const EMPTY: Node = Node {
        planes: [
            [f32::INFINITY; WIDTH],
            [f32::NEG_INFINITY; WIDTH],
            [f32::INFINITY; WIDTH],
            [f32::NEG_INFINITY; WIDTH],
            [f32::INFINITY; WIDTH],
            [f32::NEG_INFINITY; WIDTH],
        ],
        child: [UNUSED; WIDTH],
        order: [0; 8],
    };

    pub fn set(&mut self, lane: usize, b: &Aabb, child: u32) {
        for k in 0..3 {
            self.planes[2 * k][lane] = b.min[k];
            self.planes[2 * k + 1][lane] = b.max[k];
        }
        self.child[lane] = child;
    }

    /// Child `lane`'s box.
    pub fn bounds(&self, lane: usize) -> Aabb {
        let p = |i: usize| {
            crate::math::Vec3::new(self.planes[i][lane], self.planes[i + 2][lane], self.planes[i + 4][lane])
        };
        Aabb::new(p(0), p(1))
    }

    /// The used lanes (they come first).
    pub fn lanes(&self) -> usize {
        self.child.iter().take_while(|&&c| c != UNUSED).count()
    }

    /// Fills `order`: for each octant, the used lanes by the position of their box centre
    /// along the octant's diagonal `s` (`sₖ = −1` where the octant's bit `k` is set),
    /// `s·(min + max)`, smallest first; unused lanes last. The opposite octant (`7 − o`,
    /// the diagonal negated) takes the same used lanes in reverse.
    pub fn sort_octants(&mut self) {
        let used = self.lanes();
        // Each axis's `min + max` per lane (SoA, as the planes are).
        let centre: [[f32; WIDTH]; 3] = std::array::from_fn(|k| {
            std::array::from_fn(|l| self.planes[2 * k][l] + self.planes[2 * k + 1][l])
        });
        for octant in 0..4 {
            let (sx, sy) =
                (if octant & 1 != 0 { -1.0 } else { 1.0 }, if octant & 2 != 0 { -1.0 } else { 1.0 });
            // `s·c` as an integer in `f32::total_cmp`'s order; unused lanes above every
            // used one (no used key is `i32::MAX`, a NaN's bits), so they sort last, by lane.
            let key: [i32; WIDTH] = std::array::from_fn(|l| {
                let k = (sx * centre[0][l] + sy * centre[1][l] - centre[2][l]).to_bits() as i32;
                if l < used {
                    k ^ (((k >> 31) as u32) >> 1) as i32
                } else {
                    i32::MAX
                }
            });
            // Each lane's place in the stable sort by key: the lanes before it by key, or
            // by lane among equal keys. Counted branch-free over all eight lanes (which
            // vectorizes), where a sort of eight mispredicts.
            let place: [u32; WIDTH] = std::array::from_fn(|a| {
                (0..WIDTH).map(|b| (key[b] < key[a] || key[b] == key[a] && b < a) as u32).sum()
            });
            // Unused lanes keep their own slots (`place[l] = l`), after the used ones.
            let (mut ascending, mut descending) = (0u32, 0u32);
            for (lane, &p) in place.iter().enumerate() {
                let reversed = if lane < used { used as u32 - 1 - p } else { p };
                ascending |= (lane as u32) << (3 * p);
                descending |= (lane as u32) << (3 * reversed);
            }
            self.order[octant | 4] = ascending;
            self.order[3 - octant] = descending;
        }
    }
}

/// The binary nodes that become the children of binary interior node `b`'s wide node,
/// each with how many levels below `b` it lies: its two children, then repeatedly the
/// interior one with the largest surface area replaced by its two, until there are eight
/// or only leaves. They stay in the binary tree's left-to-right order, which is the order
/// of their primitives: leaves are then made in the order of the primitive list.
pub fn open(build: &[BuildNode], b: usize) -> ArrayVec<(usize, u32), WIDTH> {
    let mut kids: ArrayVec<(usize, u32), WIDTH> =
        build[b].children().iter().map(|&k| (k as usize, 1)).collect();
    while !kids.is_full() {
        let open = (0..kids.len())
            .filter(|&i| build[kids[i].0].leaf_range().is_none())
            .max_by(|&x, &y| area(&build[kids[x].0].bounds).total_cmp(&area(&build[kids[y].0].bounds)));
        let Some(i) = open else { break };
        let (k, levels) = kids[i];
        let [l, r] = build[k].children();
        kids[i] = (l as usize, levels + 1);
        kids.insert(i + 1, (r as usize, levels + 1));
    }
    kids
}
