//! 8-wide nodes: the binary SAH tree collapsed so that each node holds up to eight
//! children, their boxes in structure-of-arrays form for one 8-lane slab test (the layout
//! of Embree's BVH8, one AVX register per plane). Collapsing repeatedly opens the child
//! with the largest surface area until a node has eight children or only leaves.
//!
//! Each node also stores, for each of the eight ray octants (the signs of the direction's
//! components), its children sorted front to back along that octant's diagonal: the
//! traversal reads the order instead of sorting the hit children per ray.

use super::build::{area, BuildNode};
use crate::geometry::Aabb;
use crate::math::Vec3;

/// Children per node.
pub const WIDTH: usize = 8;

/// A child reference: an interior node index, or (bit 31) a leaf, with bit 30 set when
/// the leaf holds a primitive that is not a triangle, and the leaf's index below.
pub const LEAF: u32 = 1 << 31;
pub const QUADRICS: u32 = 1 << 30;
pub const INDEX: u32 = QUADRICS - 1;
/// What an unused lane refers to (its box is empty, so no ray reaches it).
const UNUSED: u32 = u32::MAX;

/// Eight child boxes (lanes), their references and their per-octant order.
#[derive(Clone, Copy, Debug, PartialEq)]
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
    const EMPTY: Node = Node {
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

    fn set(&mut self, lane: usize, b: &Aabb, child: u32) {
        for k in 0..3 {
            self.planes[2 * k][lane] = b.min[k];
            self.planes[2 * k + 1][lane] = b.max[k];
        }
        self.child[lane] = child;
    }

    /// Child `lane`'s box.
    pub fn bounds(&self, lane: usize) -> Aabb {
        let p =
            |i: usize| Vec3::new(self.planes[i][lane], self.planes[i + 2][lane], self.planes[i + 4][lane]);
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
    fn sort_octants(&mut self) {
        let used = self.lanes();
        let centre: [Vec3; WIDTH] = std::array::from_fn(|l| self.bounds(l).min + self.bounds(l).max);
        let pack =
            |lanes: &[usize; WIDTH]| lanes.iter().enumerate().fold(0, |o, (j, &l)| o | (l as u32) << (3 * j));
        for octant in 0..4 {
            let s = Vec3::new(
                if octant & 1 != 0 { -1.0 } else { 1.0 },
                if octant & 2 != 0 { -1.0 } else { 1.0 },
                -1.0,
            );
            let mut lanes: [usize; WIDTH] = std::array::from_fn(|l| l);
            lanes[..used].sort_by(|&a, &b| s.dot(centre[a]).total_cmp(&s.dot(centre[b])));
            self.order[octant | 4] = pack(&lanes);
            lanes[..used].reverse();
            self.order[3 - octant] = pack(&lanes);
        }
    }
}

/// Collapses the binary tree (root at `build[0]`, `leaves` leaves) into 8-wide nodes,
/// root first; `leaf(first, count)` stores a leaf's primitives and returns its reference.
/// The root is always an interior node (a tree of one leaf gets a root with one lane).
/// Fails only when memory cannot be had.
pub fn collapse(
    build: &[BuildNode],
    leaves: usize,
    mut leaf: impl FnMut(u32, u32) -> Result<u32, String>,
) -> Result<Vec<Node>, String> {
    // Each wide node stands for at least one interior binary node, and a full binary tree
    // has one interior node fewer than it has leaves.
    let mut out = crate::memory::try_with_capacity(leaves.max(1), "the BVH's nodes")?;
    out.push(Node::EMPTY);
    let root = &build[0];
    if root.count > 0 {
        out[0].set(0, &root.bounds, leaf(root.first, root.count)?);
        out[0].sort_octants();
        return Ok(out);
    }
    // (binary interior node, the wide node it becomes)
    let mut stack = vec![(0usize, 0usize)];
    while let Some((b, o)) = stack.pop() {
        let [l, r] = build[b].children;
        let mut kids = [l as usize, r as usize, 0, 0, 0, 0, 0, 0];
        let mut len = 2;
        while len < WIDTH {
            let open = (0..len)
                .filter(|&i| build[kids[i]].count == 0)
                .max_by(|&x, &y| area(&build[kids[x]].bounds).total_cmp(&area(&build[kids[y]].bounds)));
            let Some(i) = open else { break };
            let [l, r] = build[kids[i]].children;
            kids[i] = l as usize;
            kids[len] = r as usize;
            len += 1;
        }
        // Siblings are consecutive in memory; the first interior child is collapsed next.
        let first_new = stack.len();
        for (lane, &k) in kids[..len].iter().enumerate() {
            let node = &build[k];
            let r = if node.count > 0 {
                leaf(node.first, node.count)?
            } else {
                out.push(Node::EMPTY);
                stack.push((k, out.len() - 1));
                (out.len() - 1) as u32
            };
            out[o].set(lane, &node.bounds, r);
        }
        stack[first_new..].reverse();
        out[o].sort_octants();
    }
    Ok(out)
}
